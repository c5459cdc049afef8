#version 300 es
// Thick outlines of bodies and of the tiles of the fundamental domain, by vertex pulling: vertex
// 4q…4q+3 is a corner of the quad of item q (tables.glsl), one segment of its instance's
// outline (the segment's index in u_segments). Body segments are in metric units of the body frame (times the instance's scale),
// mapped to the chart by tan_κ(r/2) in the shown κ; tile segments are chart points already, and
// the pieces of one glued side are mitred together (line.glsl). A "dot" segment (a bullet a few
// pixels across) is one square quad instead of its four-segment outline: A and B are the
// midpoints of two opposite sides of the bullet's diamond, and the square covers the diamond and
// its outline's width, smooth on all four edges.
precision highp float;
precision highp int;
#pragma module tables
#pragma module line

uniform highp sampler2D u_segments;     // 2 texels per segment: (A, B), (rgb, flags)

flat out vec4 v_color;
out float v_across;                     // −1 … 1 across the line
out float v_along;                      // −1 … 1 along a dot (0 for a line: no falloff)
flat out vec3 v_shape;                  // half width, half length (pixels), 1 for a round dot
flat out vec4 v_rect;

const int SEG_TEX_WIDTH = 256;
const int SEG_TEX_SHIFT = 8;
const int SEG_METRIC = 1;
const int SEG_JOIN_PREV = 2;
const int SEG_JOIN_NEXT = 4;
const int SEG_DOT = 8;
const int SEG_ROUND = 16;

vec4 segTexel(int i) { return texelFetch(u_segments, ivec2(i & (SEG_TEX_WIDTH - 1), i >> SEG_TEX_SHIFT), 0); }

// A point of the instance's shape, placed and projected into its panel (clip space; .z den, .w X₀).
vec4 place(vec4 pose, vec4 misc, int panel, float k, bool metric, vec2 p) {
  vec2 z = metric ? metricToChart(k, p * misc.y) : p;
  return panelProject(panel, mobiusH(k, pose.xy, pose.zw, misc.x, z));
}

void main() {
  int corner = gl_VertexID & 3;
  ivec2 item = fetchItem(gl_VertexID >> 2);
  vec4 pose = instanceTexel(item.x, 0);
  vec4 misc = instanceTexel(item.x, 1);
  int panel = int(misc.z + 0.5);
  v_rect = u_rect[panel];
  int s = item.y;
  vec4 ab = segTexel(2 * s);
  vec4 cf = segTexel(2 * s + 1);
  int flags = int(cf.w + 0.5);
  bool metric = (flags & SEG_METRIC) != 0;
  float k = u_kappa[panel];
  vec4 qa = place(pose, misc, panel, k, metric, ab.xy);
  vec4 qb = place(pose, misc, panel, k, metric, ab.zw);
  vec2 pa = clipToPixels(qa.xy);
  vec2 pb = clipToPixels(qb.xy);
  float maxLen = 2.0 * max(u_resolution.x, u_resolution.y);
  if (!panelVisible(panel, qa) || !panelVisible(panel, qb) || length(pb - pa) > maxLen) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // past the far plane: culled
    return;
  }
  bool atB = cornerAtB(corner);
  float side = cornerSide(corner);
  float hw = 0.5 * u_lineWidth * misc.w + 1.0; // + 1 px for the smooth edge
  vec4 color = instanceTexel(item.x, 2);
  v_color = vec4(cf.rgb * color.rgb, color.a);
  if ((flags & SEG_DOT) != 0) {
    vec2 c = 0.5 * (pa + pb);
    // a square: half the side-midpoint distance plus the line's half width; a disc: the radius
    float h = 0.5 * length(pb - pa) + hw;
    vec2 u = dirOf(pa, pb);
    u = dot(u, u) == 0.0 ? vec2(1.0, 0.0) : u;
    float along = atB ? 1.0 : -1.0;
    gl_Position = vec4((c + u * (along * h) + perp(u) * (side * h)) / u_resolution * 2.0 - 1.0, 0.0, 1.0);
    v_across = side;
    v_along = along;
    v_shape = vec3(h, h, (flags & SEG_ROUND) != 0 ? 1.0 : 0.0);
    return;
  }
  bool joined = (flags & (atB ? SEG_JOIN_NEXT : SEG_JOIN_PREV)) != 0;
  vec2 other = vec2(0.0);
  if (joined) {
    vec4 nb = segTexel(2 * (atB ? s + 1 : s - 1));
    vec4 qo = place(pose, misc, panel, k, metric, atB ? nb.zw : nb.xy);
    other = clipToPixels(qo.xy);
    joined = panelVisible(panel, qo) && length(other - (atB ? pb : pa)) <= maxLen;
  }
  vec2 px = lineCorner(pa, pb, atB, joined, other, side, hw);
  gl_Position = vec4(px / u_resolution * 2.0 - 1.0, 0.0, 1.0);
  v_across = side;
  v_along = 0.0;
  v_shape = vec3(hw, 1e4, 0.0);
}
