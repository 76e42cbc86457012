#version 330 core
// Glyph quads in pixel coordinates with texture coordinates into the glyph atlas.
layout(location = 0) in vec2 position;  // px, y down
layout(location = 1) in vec2 uv;        // atlas texels, normalised
layout(location = 2) in vec4 color;

uniform vec2 viewport;  // px

out vec2 glyph_uv;
out vec4 glyph_color;

void main() {
  gl_Position = vec4(position.x / viewport.x * 2.0 - 1.0, 1.0 - position.y / viewport.y * 2.0,
                     0.0, 1.0);
  glyph_uv = uv;
  glyph_color = color;
}
