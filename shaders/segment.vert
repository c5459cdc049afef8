#version 300 es
// Free segments in chart coordinates (the ideal boundary, teaching overlays), by vertex pulling:
// vertex 4s…4s+3 is a corner of segment s of u_free, already placed. Consecutive pieces of one
// polyline are mitred (line.glsl); a closed loop names its far neighbour by offset.
precision highp float;
precision highp int;
#pragma module panel
#pragma module line

uniform highp sampler2D u_free;         // 3 texels per segment: (A, B), (panel, width, prev, next), rgba

flat out vec4 v_color;
out float v_across;
out float v_along;
flat out vec3 v_shape;
flat out vec4 v_rect;

const int FREE_TEX_WIDTH = 1024;
const int FREE_TEX_SHIFT = 10;

vec4 freeTexel(int i) { return texelFetch(u_free, ivec2(i & (FREE_TEX_WIDTH - 1), i >> FREE_TEX_SHIFT), 0); }

void main() {
  int corner = gl_VertexID & 3;
  int s = gl_VertexID >> 2;
  vec4 ends = freeTexel(3 * s);
  vec4 info = freeTexel(3 * s + 1);
  int panel = int(info.x + 0.5);
  v_rect = u_rect[panel];
  vec4 qa = panelProject(panel, vec4(ends.xy, 1.0, 0.0));
  vec4 qb = panelProject(panel, vec4(ends.zw, 1.0, 0.0));
  vec2 pa = clipToPixels(qa.xy);
  vec2 pb = clipToPixels(qb.xy);
  float maxLen = 2.0 * max(u_resolution.x, u_resolution.y);
  if (!panelVisible(panel, qa) || !panelVisible(panel, qb) || length(pb - pa) > maxLen) {
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  bool atB = cornerAtB(corner);
  float side = cornerSide(corner);
  int delta = int(atB ? info.w : info.z);
  bool joined = delta != 0;
  vec2 other = vec2(0.0);
  if (joined) {
    vec4 nb = freeTexel(3 * (s + delta));
    vec4 qo = panelProject(panel, vec4(atB ? nb.zw : nb.xy, 1.0, 0.0));
    other = clipToPixels(qo.xy);
    joined = panelVisible(panel, qo) && length(other - (atB ? pb : pa)) <= maxLen;
  }
  float hw = 0.5 * u_lineWidth * info.y + 1.0;
  vec2 px = lineCorner(pa, pb, atB, joined, other, side, hw);
  gl_Position = vec4(px / u_resolution * 2.0 - 1.0, 0.0, 1.0);
  v_across = side;
  v_along = 0.0;
  v_shape = vec3(hw, 1e4, 0.0);
  v_color = freeTexel(3 * s + 2);
}
