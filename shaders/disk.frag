#version 330 core
// Signed distance to the rim gives the pixel's coverage: 1 inside, 0 outside, a one-pixel ramp
// across the edge, so pixels whose centre is within the true radius are at least half covered.
// The distance comes from the pixel's own centre, whether a point or a quad drew it.
flat in vec2 disk_center;  // px, y down
flat in float disk_radius;
flat in vec4 disk_color;

uniform vec2 viewport;  // px

out vec4 frag_color;

void main() {
  vec2 pixel = vec2(gl_FragCoord.x, viewport.y - gl_FragCoord.y);  // y down, like the centre
  float coverage = clamp(disk_radius - length(pixel - disk_center) + 0.5, 0.0, 1.0);
  if (coverage <= 0.0) discard;
  frag_color = vec4(disk_color.rgb, disk_color.a * coverage);
}
