#version 330 core
// Signed distance to the rim gives the pixel's coverage: 1 inside, 0 outside, a one-pixel ramp
// across the edge, so pixels whose centre is within the true radius are at least half covered.
// The distance comes from the pixel's own centre, whether a point or a quad drew it.
flat in vec2 disk_center;  // px, y down
flat in float disk_radius;
flat in vec4 disk_color;

uniform vec2 viewport;  // px
uniform float rim;      // px of darker rim (0: none), so pale colours stand out on white

out vec4 frag_color;

void main() {
  vec2 pixel = vec2(gl_FragCoord.x, viewport.y - gl_FragCoord.y);  // y down, like the centre
  float inside = disk_radius - length(pixel - disk_center);
  float coverage = clamp(inside + 0.5, 0.0, 1.0);
  if (coverage <= 0.0) discard;
  float edge = rim > 0.0 ? clamp(rim - inside + 0.5, 0.0, 1.0) : 0.0;
  frag_color = vec4(mix(disk_color.rgb, 0.55 * disk_color.rgb, edge), disk_color.a * coverage);
}
