#version 330 core
// The atlas holds FreeType's antialiased coverage in its red channel.
in vec2 glyph_uv;
in vec4 glyph_color;

uniform sampler2D atlas;

out vec4 frag_color;

void main() {
  frag_color = vec4(glyph_color.rgb, glyph_color.a * texture(atlas, glyph_uv).r);
}
