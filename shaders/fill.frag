#version 300 es
// Opaque tile fills (clipped to their panel by the scissor test, not here).
precision highp float;

flat in vec4 v_color;

out vec4 o_color;

void main() {
  o_color = v_color;
}
