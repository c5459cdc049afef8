// @module line
// @requires panel
// Thick anti-aliased lines as quads (4 vertices, triangles 0 1 2 / 0 2 3): corner 0 (A, −),
// 1 (B, −), 2 (B, +), 3 (A, +). A free end is capped (extended by the line's half width, so that
// the corners of a polygon close); an end joined to the next piece of the same polyline is
// mitred: both pieces compute the very same corner from the same three points, so that joined
// pieces of a translucent line neither overlap (the "dotted" look of overlapping caps) nor leave
// a gap.

uniform float u_lineWidth; // pixels

// Unit direction a → b in pixels, or 0 for a piece shorter than a thousandth of a pixel.
vec2 dirOf(vec2 a, vec2 b) {
  vec2 d = b - a;
  float l = length(d);
  return l > 1e-3 ? d / l : vec2(0.0);
}

vec2 perp(vec2 u) { return vec2(-u.y, u.x); }

// Whether the mitre at a joint arriving along uIn and leaving along uOut is usable (turn ≤ 120°).
bool mitreOk(vec2 uIn, vec2 uOut) {
  if (dot(uIn, uIn) == 0.0 || dot(uOut, uOut) == 0.0) {
    return true;
  }
  vec2 m = perp(uIn) + perp(uOut);
  float ml = length(m);
  return ml > 1e-4 && dot(m / ml, perp(uOut)) >= 0.5;
}

// The mitred corner on `side` (±1) at `at`, half width hw, between uIn and uOut (either may be 0).
vec2 mitreCorner(vec2 at, vec2 uIn, vec2 uOut, float side, float hw) {
  vec2 a = dot(uIn, uIn) == 0.0 ? uOut : uIn;
  vec2 b = dot(uOut, uOut) == 0.0 ? uIn : uOut;
  if (dot(a, a) == 0.0) {
    a = vec2(1.0, 0.0);
    b = a;
  }
  vec2 m = normalize(perp(a) + perp(b));
  return at + m * (side * hw / dot(m, perp(b)));
}

// The capped corner on `side` at the end `at` of a piece of direction `dir` (0: degenerate),
// pushed out along it by `outward` (−1 at A, +1 at B) times the half width less the 1-px fringe.
vec2 capCorner(vec2 at, vec2 dir, float outward, float side, float hw) {
  vec2 u = dot(dir, dir) == 0.0 ? vec2(1.0, 0.0) : dir;
  return at + u * (outward * (hw - 1.0)) + perp(u) * (side * hw);
}

// The pixel position of a quad corner: end B (else A) of the piece pa → pb, on `side`, half width
// hw; `joined`: the end continues into a neighbour piece whose far point is `other`.
vec2 lineCorner(vec2 pa, vec2 pb, bool atB, bool joined, vec2 other, float side, float hw) {
  vec2 dir = dirOf(pa, pb);
  if (joined) {
    vec2 uIn = atB ? dir : dirOf(other, pa);
    vec2 uOut = atB ? dirOf(pb, other) : dir;
    if (mitreOk(uIn, uOut)) {
      return mitreCorner(atB ? pb : pa, uIn, uOut, side, hw);
    }
  }
  return capCorner(atB ? pb : pa, dir, atB ? 1.0 : -1.0, side, hw);
}

// Corner number (0…3) → end B?, side.
bool cornerAtB(int corner) { return corner == 1 || corner == 2; }
float cornerSide(int corner) { return corner >= 2 ? 1.0 : -1.0; }
