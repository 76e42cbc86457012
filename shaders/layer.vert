#version 330 core
// A quad over the frame's top `rows` pixels, made from the vertex index alone (no buffer).
uniform vec2 viewport;  // px
uniform float rows;     // px from the top

void main() {
  const vec2 corners[4] = vec2[4](vec2(0, 0), vec2(1, 0), vec2(0, 1), vec2(1, 1));
  vec2 c = corners[gl_VertexID];
  gl_Position = vec4(c.x * 2.0 - 1.0, 1.0 - c.y * rows / viewport.y * 2.0, 0.0, 1.0);
}
