#version 330 core
// Coverage falls from 1 to 0 over the pixel at the line's edge: antialiased lines of any width.
// Rectangles pass a huge half width, so they are filled flat.
in vec2 line_edge;
in vec4 line_color;

out vec4 frag_color;

void main() {
  float coverage = clamp(line_edge.y + 0.5 - abs(line_edge.x), 0.0, 1.0);
  frag_color = vec4(line_color.rgb, line_color.a * coverage);
}
