#version 330 core
// The same disks as instanced quads, for grains too big for the largest point sprite: the
// quad's four corners come from gl_VertexID (a triangle strip).
layout(location = 0) in vec2 center;  // px, y down
layout(location = 1) in float radius; // px
layout(location = 2) in vec4 color;

uniform vec2 viewport;  // px

flat out vec2 disk_center;
flat out float disk_radius;
flat out vec4 disk_color;

void main() {
  vec2 corner = vec2(float(gl_VertexID & 1), float(gl_VertexID >> 1)) * 2.0 - 1.0;
  vec2 p = center + corner * (radius + 1.0);
  gl_Position = vec4(p.x / viewport.x * 2.0 - 1.0, 1.0 - p.y / viewport.y * 2.0, 0.0, 1.0);
  disk_center = center;
  disk_radius = radius;
  disk_color = color;
}
