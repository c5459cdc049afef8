// @module panel
// @requires kappa
// Up to three panels (the split view) drawn by one call: each instance names its panel, and the
// panel's κ, projection and screen transform come from these arrays.

uniform float u_kappa[3];      // the κ the panel is shown in
uniform float u_proj[3];       // projection parameter u (0 Klein, 0.5 conformal, 1 Gans)
uniform vec4 u_xform[3];       // projected p → clip: (scale.x, scale.y, offset.x, offset.y)
uniform vec4 u_rect[3];        // the panel in framebuffer pixels: (x0, y0, x1, y1)
uniform vec2 u_resolution;     // framebuffer size, pixels

// A chart point (homogeneous) of panel `panel` to clip space; .z = den, .w = X₀ (see projectH).
vec4 panelProject(int panel, vec4 nd) {
  vec4 p = projectH(u_kappa[panel], u_proj[panel], nd);
  vec4 xf = u_xform[panel];
  return vec4(p.xy * xf.xy + xf.zw, p.z, p.w);
}

// Whether a projected point may be drawn: in front of the projection centre, and for κ > 0 on
// the near hemisphere when the projection looks at the sphere from outside (u > 1/2).
bool panelVisible(int panel, vec4 q) {
  if (q.z <= 0.02) {
    return false;
  }
  return !(u_kappa[panel] > 0.0 && u_proj[panel] > 0.5 && q.w < -0.05);
}

vec2 clipToPixels(vec2 c) { return (c * 0.5 + 0.5) * u_resolution; }
