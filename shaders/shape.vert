#version 330 core
// Lines and rectangles built on the CPU as triangles in pixel coordinates. `across` is the
// distance from a line's centre line (interpolated across the quad), `half_width` its half width.
layout(location = 0) in vec2 position;   // px, y down
layout(location = 1) in vec2 edge;       // (across, half_width) px
layout(location = 2) in vec4 color;

uniform vec2 viewport;  // px

out vec2 line_edge;
out vec4 line_color;

void main() {
  gl_Position = vec4(position.x / viewport.x * 2.0 - 1.0, 1.0 - position.y / viewport.y * 2.0,
                     0.0, 1.0);
  line_edge = edge;
  line_color = color;
}
