#include "render/canvas.h"

#include <cmath>
#include <map>
#include <stdexcept>
#include <utility>

#include "render/gl.h"
#include "render/gl_context.h"
#include "render/png_io.h"
#include "render/shape_pass.h"
#include "render/text_pass.h"

namespace saltation::render {
namespace {

constexpr Rgba8 kWhite{255, 255, 255, 255};

/// The outline of a marker `size` px across, about its centre.
std::vector<Point> outline(Marker shape, Point c, double size) {
  const double r = 0.5 * size;
  auto regular = [&](int corners, double radius, double turn) {
    std::vector<Point> points;
    for (int k = 0; k < corners; ++k) {
      const double a = turn + 2 * M_PI * k / corners;
      points.push_back({c.x + radius * std::cos(a), c.y + radius * std::sin(a)});
    }
    return points;
  };
  switch (shape) {
    case Marker::kCircle:
    case Marker::kRing:
      return regular(24, r, 0);
    case Marker::kSquare: {
      const double s = 0.88 * r;
      return {{c.x - s, c.y - s}, {c.x + s, c.y - s}, {c.x + s, c.y + s}, {c.x - s, c.y + s}};
    }
    case Marker::kTriangle:
      return {{c.x, c.y - 1.15 * r},
              {c.x + 1.05 * r, c.y + 0.75 * r},
              {c.x - 1.05 * r, c.y + 0.75 * r}};
    case Marker::kTriangleDown:
      return {{c.x, c.y + 1.15 * r},
              {c.x - 1.05 * r, c.y - 0.75 * r},
              {c.x + 1.05 * r, c.y - 0.75 * r}};
    case Marker::kDiamond:
      return {
          {c.x, c.y - 1.2 * r}, {c.x + 0.9 * r, c.y}, {c.x, c.y + 1.2 * r}, {c.x - 0.9 * r, c.y}};
    case Marker::kHexagon:
      return regular(6, 1.05 * r, -M_PI / 2);
    case Marker::kStar: {
      std::vector<Point> points;
      for (int k = 0; k < 10; ++k) {
        const double a = -M_PI / 2 + M_PI * k / 5, radius = (k % 2 ? 0.5 : 1.25) * r;
        points.push_back({c.x + radius * std::cos(a), c.y + radius * std::sin(a)});
      }
      return points;
    }
  }
  return {};
}

}  // namespace

// The GL side: the context, the passes made in it, and what is queued but not yet drawn. Shapes
// and text are drawn in the order given: queued shapes are drawn before text that follows them,
// and the other way round.
class Canvas::Passes {
 public:
  Passes(int width, int height, std::uint8_t* target, Rgba8 background)
      : width_(width),
        height_(height),
        target_(target),
        context_(make_gl_context(width, height, target)),
        shapes_(std::make_unique<ShapePass>()),
        batch_(width, height) {
    glViewport(0, 0, width, height);
    glClearColor(background.r / 255.0f, background.g / 255.0f, background.b / 255.0f,
                 background.a / 255.0f);
    glClear(GL_COLOR_BUFFER_BIT);
    glEnable(GL_BLEND);
    glBlendFuncSeparate(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA, GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
  }
  ~Passes() {
    // The passes free GL objects: in their own context.
    context_->bind(target_);
    fonts_.clear();
    shapes_.reset();
  }

  /// The batch to add shapes to, after any text queued before them.
  ShapeBatch& shapes() {
    if (text_queued_) draw_text();
    return batch_;
  }
  /// The font of `size` px to add text to, after any shapes queued before it.
  TextPass& text(int size) {
    if (!batch_.vertices().empty()) draw_shapes();
    text_queued_ = true;
    return font(size);
  }
  TextPass& font(int size) {
    auto& pass = fonts_[size];
    if (!pass) {
      context_->bind(target_);
      pass = std::make_unique<TextPass>(size);
    }
    return *pass;
  }
  void finish() {
    draw_shapes();
    draw_text();
    context_->finish();
    if (const GLenum error = glGetError(); error != GL_NO_ERROR)
      throw std::runtime_error("canvas: GL error " + std::to_string(error));
  }

 private:
  void draw_shapes() {
    context_->bind(target_);
    shapes_->draw(batch_, width_, height_);
    batch_.clear();
  }
  void draw_text() {
    context_->bind(target_);
    for (auto& [size, pass] : fonts_) pass->draw(width_, height_);
    text_queued_ = false;
  }

  int width_, height_;
  std::uint8_t* target_;
  std::unique_ptr<GlContext> context_;
  std::unique_ptr<ShapePass> shapes_;
  std::map<int, std::unique_ptr<TextPass>> fonts_;  // by pixel size
  ShapeBatch batch_;
  bool text_queued_ = false;
};

Canvas::Canvas(int width, int height, Rgba8 background)
    : width_(width),
      height_(height),
      pixels_(static_cast<std::size_t>(width) * height * 4, 0),
      passes_(std::make_unique<Passes>(width, height, pixels_.data(), background)) {}

Canvas::~Canvas() = default;

void Canvas::line(Point a, Point b, double width, Rgba8 color) {
  passes_->shapes().line(a, b, width, color);
}

void Canvas::polyline(const std::vector<Point>& points, double width, Rgba8 color, double dash) {
  passes_->shapes().polyline(points, width, color, dash);
}

void Canvas::rect(Point a, Point b, Rgba8 color) {
  passes_->shapes().rect(a, b, color);
}

void Canvas::marker(Marker shape, Point at, double size, Rgba8 color, bool hollow) {
  ShapeBatch& batch = passes_->shapes();
  std::vector<Point> points = outline(shape, at, size);
  const bool ring = shape == Marker::kRing;
  // Every marker is star-shaped about its centre: a fan from there fills it.
  auto fill = [&](const std::vector<Point>& around, Rgba8 c) {
    for (std::size_t k = 0; k < around.size(); ++k)
      batch.triangle(at, around[k], around[(k + 1) % around.size()], c);
  };
  if (hollow && !ring)
    fill(outline(shape, at, size - 2), kWhite);
  else if (!ring)
    fill(points, color);
  points.push_back(points.front());
  batch.polyline(points, hollow || ring ? 2.0 : 1.2, color);
}

void Canvas::text(std::string_view utf8, Point at, int size, Rgba8 color, Align align) {
  passes_->text(size).add(utf8, at.x, at.y, color, align);
}

double Canvas::measure(std::string_view utf8, int size) {
  return passes_->font(size).measure(utf8);
}

TextMetrics Canvas::metrics(int size) {
  const TextPass& font = passes_->font(size);
  return {font.ascent(), font.descent(), font.line_height()};
}

Box Canvas::text_box(std::string_view utf8, Point at, int size, Align align) {
  const TextPass& font = passes_->font(size);
  const double width = font.measure(utf8);
  // As TextPass::add places the glyphs.
  const double left =
      std::round(align == Align::kLeft ? at.x : at.x - width * (align == Align::kCenter ? 0.5 : 1));
  const double baseline = std::round(at.y);
  return {left, baseline - font.ascent(), left + width, baseline + font.descent()};
}

const std::vector<std::uint8_t>& Canvas::pixels() {
  passes_->finish();
  return pixels_;
}

void Canvas::write_png(const std::string& path) {
  render::write_png(path, pixels(), width_, height_);
}

}  // namespace saltation::render
