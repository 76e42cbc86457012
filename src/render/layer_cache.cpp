#include "render/layer_cache.h"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "render/embedded_shaders.h"

namespace saltation::render {

LayerCache::LayerCache(int width, int height)
    : width_(width),
      height_(height),
      program_(shaders::layer_vert, shaders::layer_frag, "layer"),
      viewport_(program_.uniform("viewport")),
      rows_(program_.uniform("rows")) {
  glGenTextures(1, &texture_);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, width, height, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glGenFramebuffers(1, &framebuffer_);
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
  const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (status != GL_FRAMEBUFFER_COMPLETE)
    throw std::runtime_error("renderer: the header layer's framebuffer is incomplete (status " +
                             std::to_string(status) + ")");
  glGenVertexArrays(1, &empty_vao_);  // the core profile draws nothing without one bound
  program_.use();
  glUniform1i(program_.uniform("layer"), 0);
}

LayerCache::~LayerCache() {
  glDeleteVertexArrays(1, &empty_vao_);
  glDeleteFramebuffers(1, &framebuffer_);
  glDeleteTextures(1, &texture_);
}

bool LayerCache::stale(std::initializer_list<std::span<const std::byte>> parts) {
  // Compared where they lie; copied only when they differ (seldom).
  std::size_t at = 0;
  bool same = drawn_;
  for (const auto part : parts) {
    same = same && at + part.size() <= key_.size() &&
           std::equal(part.begin(), part.end(), key_.begin() + static_cast<std::ptrdiff_t>(at));
    at += part.size();
  }
  if (same && at == key_.size()) return false;
  key_.clear();
  for (const auto part : parts) key_.insert(key_.end(), part.begin(), part.end());
  drawn_ = true;
  return true;
}

void LayerCache::begin(int rows) {
  glBindFramebuffer(GL_FRAMEBUFFER, framebuffer_);
  GLfloat clear[4];
  glGetFloatv(GL_COLOR_CLEAR_VALUE, clear);
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, height_ - rows, width_, rows);
  glClearColor(0, 0, 0, 0);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_SCISSOR_TEST);
  glClearColor(clear[0], clear[1], clear[2], clear[3]);
}

void LayerCache::end() {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void LayerCache::draw(int rows) {
  if (rows <= 0) return;
  GLint blend[4];
  glGetIntegerv(GL_BLEND_SRC_RGB, &blend[0]);
  glGetIntegerv(GL_BLEND_DST_RGB, &blend[1]);
  glGetIntegerv(GL_BLEND_SRC_ALPHA, &blend[2]);
  glGetIntegerv(GL_BLEND_DST_ALPHA, &blend[3]);
  glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  program_.use();
  glUniform2f(viewport_, static_cast<float>(width_), static_cast<float>(height_));
  glUniform1f(rows_, static_cast<float>(std::min(rows, height_)));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, texture_);
  glBindVertexArray(empty_vao_);
  glDrawArrays(GL_TRIANGLE_STRIP, 0, 4);
  glBlendFuncSeparate(static_cast<GLenum>(blend[0]), static_cast<GLenum>(blend[1]),
                      static_cast<GLenum>(blend[2]), static_cast<GLenum>(blend[3]));
}

}  // namespace saltation::render
