// A linked GLSL program made from embedded sources, and RAII owners of GL objects.
#pragma once

#include <string_view>

#include "render/gl.h"

namespace saltation::render {

class GlProgram {
 public:
  /// Compiles and links; throws std::runtime_error with the GL info log on failure.
  GlProgram(std::string_view vertex_source, std::string_view fragment_source,
            std::string_view name);
  ~GlProgram();
  GlProgram(const GlProgram&) = delete;
  GlProgram& operator=(const GlProgram&) = delete;

  void use() const { glUseProgram(id_); }
  /// Location of a uniform; throws when the program has none of that name.
  GLint uniform(const char* name) const;

 private:
  GLuint id_ = 0;
  std::string_view name_;
};

/// A vertex array with one streaming vertex buffer: the shape every pass needs.
class GlVertexStream {
 public:
  GlVertexStream();
  ~GlVertexStream();
  GlVertexStream(const GlVertexStream&) = delete;
  GlVertexStream& operator=(const GlVertexStream&) = delete;

  /// Binds the vertex array and buffer (attributes are set up by the pass while bound).
  void bind() const;
  /// Replaces the buffer's contents (orphaning the old storage, so the GPU need not wait).
  void upload(const void* data, std::size_t bytes);

 private:
  GLuint vao_ = 0, vbo_ = 0;
};

}  // namespace saltation::render
