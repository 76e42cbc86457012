#version 330 core
// The cached layer's texel under this pixel: it has the frame's size, so no filtering.
uniform sampler2D layer;

out vec4 frag_color;

void main() {
  frag_color = texelFetch(layer, ivec2(gl_FragCoord.xy), 0);
}
