#version 300 es
// Instanced thick outlines: every instance is one body (or one tile of the fundamental domain)
// and names a range of segments in u_segments; vertex 6s…6s+5 of the instance is the quad of its
// segment s. Body segments are in metric units of the body frame (times the instance's scale),
// mapped to the chart by tan_κ(r/2) in the shown κ; tile segments are chart points already.
precision highp float;
precision highp int;
#pragma module panel

layout(location = 0) in vec4 a_pose;    // α.re, α.im, β.re, β.im (normalised for the panel's κ)
layout(location = 1) in vec4 a_misc;    // parity, scale, panel, width multiplier
layout(location = 2) in vec4 a_shape;   // outline first segment, count, fill first triangle, count
layout(location = 3) in vec4 a_color;   // rgba (unsigned bytes, normalised)

uniform highp sampler2D u_segments;     // 2 texels per segment: (A, B), (rgb, flags)
uniform float u_lineWidth;              // pixels

out vec4 v_color;
out float v_across;                     // −1 … 1 across the line
out float v_halfWidth;                  // pixels
flat out vec4 v_rect;

const int SEG_TEX_WIDTH = 256;

vec4 fetchTexel(int i) { return texelFetch(u_segments, ivec2(i % SEG_TEX_WIDTH, i / SEG_TEX_WIDTH), 0); }

void main() {
  int seg = gl_VertexID / 6;
  int corner = gl_VertexID - 6 * seg;
  int panel = int(a_misc.z + 0.5);
  v_rect = u_rect[panel];
  if (seg >= int(a_shape.y + 0.5)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0); // past the far plane: culled
    return;
  }
  int s = int(a_shape.x + 0.5) + seg;
  vec4 ab = fetchTexel(2 * s);
  vec4 cf = fetchTexel(2 * s + 1);
  float k = u_kappa[panel];
  vec2 a = ab.xy;
  vec2 b = ab.zw;
  if (cf.w > 0.5) { // metric body model
    a = metricToChart(k, a * a_misc.y);
    b = metricToChart(k, b * a_misc.y);
  }
  vec4 qa = panelProject(panel, mobiusH(k, a_pose.xy, a_pose.zw, a_misc.x, a));
  vec4 qb = panelProject(panel, mobiusH(k, a_pose.xy, a_pose.zw, a_misc.x, b));
  vec2 pa = clipToPixels(qa.xy);
  vec2 pb = clipToPixels(qb.xy);
  vec2 d = pb - pa;
  float len = length(d);
  float maxLen = 2.0 * max(u_resolution.x, u_resolution.y);
  if (!panelVisible(panel, qa) || !panelVisible(panel, qb) || len > maxLen) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 nrm = vec2(-dir.y, dir.x);
  float hw = 0.5 * u_lineWidth * a_misc.w + 1.0; // + 1 px for the smooth edge
  // corners: 0 (A,−) 1 (B,−) 2 (B,+) 3 (A,−) 4 (B,+) 5 (A,+)
  bool atB = corner == 1 || corner == 2 || corner == 4;
  float side = (corner == 2 || corner == 4 || corner == 5) ? 1.0 : -1.0;
  vec2 base = atB ? pb + dir * (hw - 1.0) : pa - dir * (hw - 1.0);
  vec2 px = base + nrm * side * hw;
  gl_Position = vec4(px / u_resolution * 2.0 - 1.0, 0.0, 1.0);
  v_across = side;
  v_halfWidth = hw;
  v_color = vec4(cf.rgb * a_color.rgb, a_color.a);
}
