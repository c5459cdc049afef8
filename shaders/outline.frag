#version 300 es
// Smooth-edged lines, clipped to their panel.
precision highp float;

in vec4 v_color;
in float v_across;
in float v_halfWidth;
flat in vec4 v_rect;

out vec4 o_color;

void main() {
  vec2 f = gl_FragCoord.xy;
  if (f.x < v_rect.x || f.y < v_rect.y || f.x > v_rect.z || f.y > v_rect.w) {
    discard;
  }
  float dist = (1.0 - abs(v_across)) * v_halfWidth; // pixels from the edge
  float coverage = clamp(dist, 0.0, 1.0);
  o_color = vec4(v_color.rgb, v_color.a * coverage);
}
