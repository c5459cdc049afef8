#version 300 es
// Tile fills by vertex pulling: vertex 3t…3t+2 is a corner of the fill triangle of item t
// (tables.glsl), chart points in u_triangles, placed by the item's tile. The colour is flat per
// tile (an interpolated constant rounds differently from triangle to triangle of the fan: the
// radial streaks). No discard here: the renderer scissors each panel's fills (a discard costs
// SwiftShader ~40 % of a large fill).
precision highp float;
precision highp int;
#pragma module tables

uniform highp sampler2D u_triangles;    // 1 texel per vertex: (x, y, 0, 0)
uniform vec4 u_fillColor;               // the home tile's shade; others darker by the instance's shade
uniform vec3 u_clear;                   // the clear colour
uniform float u_additive;               // 1 while two domains cross-fade (κ between integers)

flat out vec4 v_color;

const int TRI_TEX_WIDTH = 256;
const int TRI_TEX_SHIFT = 8;

void main() {
  int t = gl_VertexID / 3;
  int corner = gl_VertexID - 3 * t;
  ivec2 item = fetchItem(t);
  vec4 pose = instanceTexel(item.x, 0);
  vec4 misc = instanceTexel(item.x, 1);
  vec4 shade = instanceTexel(item.x, 3);
  int panel = int(misc.z + 0.5);
  vec3 c = u_fillColor.rgb * shade.x;
  // cross-fading domains add (fill − clear)·weight; a fading tiled copy is mixed towards the clear colour
  v_color = u_additive > 0.5 ? vec4((c - u_clear) * shade.y, 1.0) : vec4(u_clear + (c - u_clear) * shade.y, 1.0);
  int i = 3 * item.y + corner;
  vec2 z = texelFetch(u_triangles, ivec2(i & (TRI_TEX_WIDTH - 1), i >> TRI_TEX_SHIFT), 0).xy;
  float k = u_kappa[panel];
  vec4 q = panelProject(panel, mobiusH(k, pose.xy, pose.zw, misc.x, z));
  if (!panelVisible(panel, q)) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  gl_Position = vec4(q.xy, 0.0, 1.0);
}
