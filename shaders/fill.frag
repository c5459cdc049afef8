#version 300 es
precision highp float;

in vec4 v_color;
flat in vec4 v_rect;

out vec4 o_color;

void main() {
  vec2 f = gl_FragCoord.xy;
  if (f.x < v_rect.x || f.y < v_rect.y || f.x > v_rect.z || f.y > v_rect.w) {
    discard;
  }
  o_color = v_color;
}
