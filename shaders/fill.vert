#version 300 es
// Instanced fills: every instance is one tile of the fundamental domain and names a range of
// triangles (chart points) in u_triangles.
precision highp float;
precision highp int;
#pragma module panel

layout(location = 0) in vec4 a_pose;
layout(location = 1) in vec4 a_misc;    // parity, scale, panel, unused
layout(location = 2) in vec4 a_shape;   // outline first, count, fill first triangle, count
layout(location = 3) in vec4 a_color;

uniform highp sampler2D u_triangles;    // 1 texel per vertex: (x, y, 0, 0)
uniform vec4 u_fillColor;               // the home tile's shade; others darker by the instance's alpha

out vec4 v_color;
flat out vec4 v_rect;

const int TRI_TEX_WIDTH = 256;

void main() {
  int tri = gl_VertexID / 3;
  int panel = int(a_misc.z + 0.5);
  v_rect = u_rect[panel];
  v_color = vec4(u_fillColor.rgb * (0.45 + 0.55 * a_color.a), u_fillColor.a);
  if (tri >= int(a_shape.w + 0.5)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  int i = 3 * int(a_shape.z + 0.5) + gl_VertexID;
  vec2 z = texelFetch(u_triangles, ivec2(i % TRI_TEX_WIDTH, i / TRI_TEX_WIDTH), 0).xy;
  float k = u_kappa[panel];
  vec4 q = panelProject(panel, mobiusH(k, a_pose.xy, a_pose.zw, a_misc.x, z));
  if (!panelVisible(panel, q)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  gl_Position = vec4(q.xy, 0.0, 1.0);
}
