#version 300 es
// Instanced free segments in chart coordinates (teaching overlays, the ideal boundary): every
// instance is one segment A–B of a panel, already placed.
precision highp float;
precision highp int;
#pragma module panel

layout(location = 4) in vec4 a_ends;    // A.x, A.y, B.x, B.y (chart points of the panel)
layout(location = 5) in vec4 a_info;    // panel, width multiplier, unused, unused
layout(location = 6) in vec4 a_color;

uniform float u_lineWidth;

out vec4 v_color;
out float v_across;
out float v_halfWidth;
flat out vec4 v_rect;

void main() {
  int corner = gl_VertexID;
  int panel = int(a_info.x + 0.5);
  v_rect = u_rect[panel];
  vec4 qa = panelProject(panel, vec4(a_ends.xy, 1.0, 0.0));
  vec4 qb = panelProject(panel, vec4(a_ends.zw, 1.0, 0.0));
  vec2 pa = clipToPixels(qa.xy);
  vec2 pb = clipToPixels(qb.xy);
  vec2 d = pb - pa;
  float len = length(d);
  if (!panelVisible(panel, qa) || !panelVisible(panel, qb) || len > 2.0 * max(u_resolution.x, u_resolution.y)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  vec2 dir = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 nrm = vec2(-dir.y, dir.x);
  float hw = 0.5 * u_lineWidth * a_info.y + 1.0;
  bool atB = corner == 1 || corner == 2 || corner == 4;
  float side = (corner == 2 || corner == 4 || corner == 5) ? 1.0 : -1.0;
  vec2 base = atB ? pb + dir * (hw - 1.0) : pa - dir * (hw - 1.0);
  vec2 px = base + nrm * side * hw;
  gl_Position = vec4(px / u_resolution * 2.0 - 1.0, 0.0, 1.0);
  v_across = side;
  v_halfWidth = hw;
  v_color = a_color;
}
