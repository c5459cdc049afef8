#version 300 es
// Smooth-edged lines and dots, clipped to their panel.
precision highp float;

flat in vec4 v_color;
in float v_across;                      // −1 … 1 across
in float v_along;                       // −1 … 1 along a dot, 0 on a line
flat in vec3 v_shape;                   // half width, half length (px), 1 for a round dot
flat in vec4 v_rect;

out vec4 o_color;

void main() {
  // panels are side by side: only x can leave the panel
  if (gl_FragCoord.x < v_rect.x || gl_FragCoord.x > v_rect.z) {
    discard;
  }
  // pixels inside the nearest edge (a line's ends are not smoothed: v_along = 0 there)
  vec2 e = (1.0 - abs(vec2(v_across, v_along))) * v_shape.xy;
  float dist = v_shape.z > 0.5 ? v_shape.x * (1.0 - length(vec2(v_across, v_along))) : min(e.x, e.y);
  o_color = vec4(v_color.rgb, v_color.a * clamp(dist, 0.0, 1.0));
}
