#version 330 core
// One point sprite per grain: for llvmpipe a point is one primitive where a quad is two
// triangles, which halves the cost of a frame of many grains. Only the centre and radius in
// pixels and the colour are per grain.
layout(location = 0) in vec2 center;  // px, y down
layout(location = 1) in float radius; // px
layout(location = 2) in vec4 color;

uniform vec2 viewport;  // px

flat out vec2 disk_center;
flat out float disk_radius;
flat out vec4 disk_color;

void main() {
  // One pixel beyond the rim, so the antialiased edge is not cut off.
  gl_PointSize = 2.0 * (radius + 1.0);
  gl_Position = vec4(center.x / viewport.x * 2.0 - 1.0, 1.0 - center.y / viewport.y * 2.0,
                     0.0, 1.0);
  disk_center = center;
  disk_radius = radius;
  disk_color = color;
}
