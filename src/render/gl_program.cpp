#include "render/gl_program.h"

#include <stdexcept>
#include <string>

namespace saltation::render {
namespace {

std::string info_log(GLuint object, bool is_program) {
  GLint length = 0;
  if (is_program)
    glGetProgramiv(object, GL_INFO_LOG_LENGTH, &length);
  else
    glGetShaderiv(object, GL_INFO_LOG_LENGTH, &length);
  std::string log(static_cast<std::size_t>(length > 0 ? length : 1), '\0');
  if (is_program)
    glGetProgramInfoLog(object, length, nullptr, log.data());
  else
    glGetShaderInfoLog(object, length, nullptr, log.data());
  return log;
}

GLuint compile(GLenum stage, std::string_view source, std::string_view name) {
  GLuint shader = glCreateShader(stage);
  const char* text = source.data();
  const auto length = static_cast<GLint>(source.size());
  glShaderSource(shader, 1, &text, &length);
  glCompileShader(shader);
  GLint ok = GL_FALSE;
  glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string log = info_log(shader, false);
    glDeleteShader(shader);
    throw std::runtime_error("shader " + std::string(name) +
                             (stage == GL_VERTEX_SHADER ? ".vert" : ".frag") +
                             " does not compile: " + log);
  }
  return shader;
}

}  // namespace

GlProgram::GlProgram(std::string_view vertex_source, std::string_view fragment_source,
                     std::string_view name)
    : name_(name) {
  GLuint vertex = compile(GL_VERTEX_SHADER, vertex_source, name);
  GLuint fragment = compile(GL_FRAGMENT_SHADER, fragment_source, name);
  id_ = glCreateProgram();
  glAttachShader(id_, vertex);
  glAttachShader(id_, fragment);
  glLinkProgram(id_);
  glDeleteShader(vertex);
  glDeleteShader(fragment);
  GLint ok = GL_FALSE;
  glGetProgramiv(id_, GL_LINK_STATUS, &ok);
  if (ok != GL_TRUE) {
    std::string log = info_log(id_, true);
    glDeleteProgram(id_);
    throw std::runtime_error("shader program " + std::string(name) + " does not link: " + log);
  }
}

GlProgram::~GlProgram() {
  glDeleteProgram(id_);
}

GLint GlProgram::uniform(const char* name) const {
  GLint location = glGetUniformLocation(id_, name);
  if (location < 0)
    throw std::runtime_error("shader program " + std::string(name_) + " has no uniform " + name);
  return location;
}

GlVertexStream::GlVertexStream() {
  glGenVertexArrays(1, &vao_);
  glGenBuffers(1, &vbo_);
}

GlVertexStream::~GlVertexStream() {
  glDeleteBuffers(1, &vbo_);
  glDeleteVertexArrays(1, &vao_);
}

void GlVertexStream::bind() const {
  glBindVertexArray(vao_);
  glBindBuffer(GL_ARRAY_BUFFER, vbo_);
}

void GlVertexStream::upload(const void* data, std::size_t bytes) {
  bind();
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_STREAM_DRAW);
  glBufferData(GL_ARRAY_BUFFER, static_cast<GLsizeiptr>(bytes), data, GL_STREAM_DRAW);
}

}  // namespace saltation::render
