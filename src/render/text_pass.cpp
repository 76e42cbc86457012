#include "render/text_pass.h"

#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <stdexcept>
#include <string>

#include "render/embedded_font.h"
#include "render/embedded_shaders.h"

namespace saltation::render {
namespace {

// Printable ASCII and Latin-1, plus theta, the combining tilde of q~, subscript 0 of h0, the
// minus sign and the superscripts of powers of ten (Latin-1 has only 1, 2 and 3).
std::vector<char32_t> character_set() {
  std::vector<char32_t> codes;
  for (char32_t c = 0x20; c < 0x7f; ++c) codes.push_back(c);
  for (char32_t c = 0xa0; c <= 0xff; ++c) codes.push_back(c);
  for (char32_t c : {0x03b8, 0x0303, 0x2080, 0x2212, 0x2070, 0x207b}) codes.push_back(c);
  for (char32_t c = 0x2074; c <= 0x2079; ++c) codes.push_back(c);
  return codes;
}

/// Next code point of UTF-8 text (U+FFFD for a malformed sequence).
char32_t next_code_point(std::string_view& text) {
  const auto lead = static_cast<unsigned char>(text[0]);
  const int length = lead < 0x80           ? 1
                     : (lead >> 5) == 0x6  ? 2
                     : (lead >> 4) == 0xe  ? 3
                     : (lead >> 3) == 0x1e ? 4
                                           : 0;
  if (length == 0 || text.size() < static_cast<std::size_t>(length)) {
    text.remove_prefix(1);
    return 0xfffd;
  }
  char32_t code = length == 1 ? lead : lead & (0x7f >> length);
  for (int i = 1; i < length; ++i)
    code = (code << 6) | (static_cast<unsigned char>(text[static_cast<std::size_t>(i)]) & 0x3f);
  text.remove_prefix(static_cast<std::size_t>(length));
  return code;
}

struct FreeType {
  FT_Library library = nullptr;
  FT_Face face = nullptr;
  ~FreeType() {
    if (face) FT_Done_Face(face);
    if (library) FT_Done_FreeType(library);
  }
};

}  // namespace

TextPass::TextPass(int pixel_size)
    : program_(shaders::text_vert, shaders::text_frag, "text"),
      viewport_(program_.uniform("viewport")) {
  FreeType ft;
  if (FT_Init_FreeType(&ft.library) ||
      FT_New_Memory_Face(ft.library, fonts::DejaVuSans_ttf,
                         static_cast<FT_Long>(sizeof(fonts::DejaVuSans_ttf)), 0, &ft.face) ||
      FT_Set_Pixel_Sizes(ft.face, 0, static_cast<FT_UInt>(pixel_size)))
    throw std::runtime_error("text: FreeType cannot load the embedded DejaVu Sans at " +
                             std::to_string(pixel_size) + " px");
  ascent_ = static_cast<int>(ft.face->size->metrics.ascender >> 6);
  descent_ = static_cast<int>(-ft.face->size->metrics.descender >> 6);
  line_height_ = static_cast<int>(ft.face->size->metrics.height >> 6);

  // Shelf packing: glyphs left to right in rows as tall as the line, one texel apart.
  struct Bitmap {
    char32_t code;
    Glyph glyph;
    int x, y;
    std::vector<std::uint8_t> pixels;
  };
  std::vector<Bitmap> bitmaps;
  constexpr int kAtlasWidth = 1024;
  int pen_x = 1, pen_y = 1, row_height = 0;
  for (char32_t code : character_set()) {
    if (FT_Load_Char(ft.face, code, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot slot = ft.face->glyph;
    const FT_Bitmap& bitmap = slot->bitmap;
    Bitmap b{code, {}, 0, 0, {}};
    b.glyph.width = static_cast<int>(bitmap.width);
    b.glyph.height = static_cast<int>(bitmap.rows);
    b.glyph.left = slot->bitmap_left;
    b.glyph.top = slot->bitmap_top;
    b.glyph.advance = static_cast<int>(slot->advance.x >> 6);
    if (pen_x + b.glyph.width + 1 > kAtlasWidth) {
      pen_x = 1;
      pen_y += row_height + 1;
      row_height = 0;
    }
    b.x = pen_x;
    b.y = pen_y;
    pen_x += b.glyph.width + 1;
    row_height = std::max(row_height, b.glyph.height);
    for (unsigned row = 0; row < bitmap.rows; ++row) {
      const unsigned char* line = bitmap.buffer + static_cast<std::ptrdiff_t>(row) * bitmap.pitch;
      b.pixels.insert(b.pixels.end(), line, line + bitmap.width);
    }
    bitmaps.push_back(std::move(b));
  }
  const int atlas_height = pen_y + row_height + 1;

  std::vector<std::uint8_t> atlas(static_cast<std::size_t>(kAtlasWidth * atlas_height), 0);
  for (Bitmap& b : bitmaps) {
    for (int row = 0; row < b.glyph.height; ++row)
      std::copy_n(b.pixels.begin() + row * b.glyph.width, b.glyph.width,
                  atlas.begin() + (b.y + row) * kAtlasWidth + b.x);
    b.glyph.u0 = static_cast<float>(b.x) / kAtlasWidth;
    b.glyph.v0 = static_cast<float>(b.y) / static_cast<float>(atlas_height);
    b.glyph.u1 = static_cast<float>(b.x + b.glyph.width) / kAtlasWidth;
    b.glyph.v1 = static_cast<float>(b.y + b.glyph.height) / static_cast<float>(atlas_height);
    glyphs_[b.code] = b.glyph;
  }

  glGenTextures(1, &atlas_);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_R8, kAtlasWidth, atlas_height, 0, GL_RED, GL_UNSIGNED_BYTE,
               atlas.data());
  // Glyphs are drawn at whole-pixel positions and their own size: nearest texel is exact.
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
  glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);

  program_.use();
  glUniform1i(program_.uniform("atlas"), 0);
  stream_.bind();
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, x)));
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, u)));
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, color)));
  for (GLuint attribute = 0; attribute < 3; ++attribute) glEnableVertexAttribArray(attribute);
}

TextPass::~TextPass() {
  glDeleteTextures(1, &atlas_);
}

const TextPass::Glyph& TextPass::glyph(char32_t code) const {
  auto found = glyphs_.find(code);
  if (found == glyphs_.end()) found = glyphs_.find(U'?');
  return found->second;
}

double TextPass::measure(std::string_view utf8) const {
  int width = 0;
  while (!utf8.empty()) width += glyph(next_code_point(utf8)).advance;
  return width;
}

void TextPass::add(std::string_view utf8, double x, double y, Rgba8 color, Align align) {
  if (align != Align::kLeft) x -= measure(utf8) * (align == Align::kCenter ? 0.5 : 1.0);
  auto pen_x = static_cast<int>(std::lround(x));
  const auto baseline = static_cast<int>(std::lround(y));
  while (!utf8.empty()) {
    const Glyph& g = glyph(next_code_point(utf8));
    if (g.width > 0 && g.height > 0) {
      const auto x0 = static_cast<float>(pen_x + g.left), x1 = x0 + static_cast<float>(g.width);
      const auto y0 = static_cast<float>(baseline - g.top), y1 = y0 + static_cast<float>(g.height);
      const Vertex quad[6] = {{x0, y0, g.u0, g.v0, color}, {x1, y0, g.u1, g.v0, color},
                              {x0, y1, g.u0, g.v1, color}, {x0, y1, g.u0, g.v1, color},
                              {x1, y0, g.u1, g.v0, color}, {x1, y1, g.u1, g.v1, color}};
      vertices_.insert(vertices_.end(), std::begin(quad), std::end(quad));
    }
    // Combining marks (the tilde of q~) have no advance: they sit on the glyph before them.
    pen_x += g.advance;
  }
}

void TextPass::draw(int width, int height) {
  if (vertices_.empty()) return;
  program_.use();
  glUniform2f(viewport_, static_cast<float>(width), static_cast<float>(height));
  glActiveTexture(GL_TEXTURE0);
  glBindTexture(GL_TEXTURE_2D, atlas_);
  stream_.upload(vertices_.data(), vertices_.size() * sizeof(Vertex));
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices_.size()));
  vertices_.clear();
}

}  // namespace saltation::render
