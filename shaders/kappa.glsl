// @module kappa
// The κ geometry of the conformal chart (shared/GEOMETRY.md §1, §3, §4), for every real κ.
// Complex numbers are vec2 (re, im). Points may be carried homogeneously as N/D (vec4: N.xy, D.xy)
// so that the point at infinity of κ > 0 stays finite.

vec2 cmul(vec2 a, vec2 b) { return vec2(a.x * b.x - a.y * b.y, a.x * b.y + a.y * b.x); }
vec2 cconj(vec2 a) { return vec2(a.x, -a.y); }
// a·b̄
vec2 cmulConj(vec2 a, vec2 b) { return vec2(a.x * b.x + a.y * b.y, a.y * b.x - a.x * b.y); }

// tan_κ x: tan(√κ x)/√κ, x, tanh(√−κ x)/√−κ; the series near κx² = 0 (no 0/0 as κ → 0).
float tanK(float k, float x) {
  float u = k * x * x;
  if (abs(u) < 1e-3) {
    return x * (1.0 + u * (1.0 / 3.0 + u * (2.0 / 15.0)));
  }
  if (k > 0.0) {
    float r = sqrt(k);
    return tan(clamp(r * x, -1.5707, 1.5707)) / r;
  }
  float r = sqrt(-k);
  return tanh(clamp(r * x, -12.0, 12.0)) / r;
}

// A body point given in metric units (direction and distance from the body's centre) as a chart
// point of the body frame: radius tan_κ(r/2) along the same direction. Bodies are small (r ≤ ½
// here, |κ| ≤ 1): the series x(1 + u/3 + 2u²/15 + 17u³/315), u = κx², x = r/2, is exact to
// 1e-6 relative and costs no tan/tanh and no branch.
vec2 metricToChart(float k, vec2 m) {
  float u = 0.25 * k * dot(m, m);
  return 0.5 * m * (1.0 + u * (1.0 / 3.0 + u * (2.0 / 15.0 + u * (17.0 / 315.0))));
}

// The isometry (α, β, ε) applied to z homogeneously: w = z or z̄ by parity,
// N = αw + β, D = −κβ̄w + ᾱ, so that the image is N/D (§3).
vec4 mobiusH(float k, vec2 alpha, vec2 beta, float parity, vec2 z) {
  vec2 w = parity > 0.5 ? cconj(z) : z;
  vec2 n = cmul(alpha, w) + beta;
  vec2 d = -k * cmul(cconj(beta), w) + cconj(alpha);
  return vec4(n, d);
}

// The one-parameter projection of the model point X = (X₀, X₁ + iX₂) of N/D:
//   p = (X₁ + iX₂) / (2(u + (1 − u)X₀)),
// u = 0 Klein / gnomonic, u = 1/2 the conformal chart itself (Poincaré / stereographic: p = z),
// u = 1 Gans / orthographic (the hemisphere for κ > 0). Every u has derivative 1 at the origin.
// Returns (p.x, p.y, den, X₀); den ≤ 0 means "behind the projection centre" (not drawable).
vec4 projectH(float k, float u, vec4 nd) {
  vec2 n = nd.xy;
  vec2 d = nd.zw;
  float n2 = dot(n, n);
  float d2 = dot(d, d);
  float w = d2 + k * n2;
  float x0 = (d2 - k * n2) / w;
  vec2 y = 2.0 * cmulConj(n, d) / w;
  float den = u + (1.0 - u) * x0;
  return vec4(y / (2.0 * max(den, 1e-6)), den, x0);
}
