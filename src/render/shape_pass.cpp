#include "render/shape_pass.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <utility>

#include "render/embedded_shaders.h"

namespace saltation::render {

std::vector<bool> simplified(const std::vector<Point>& points, double tolerance) {
  std::vector<bool> keep(points.size(), points.size() < 3);
  if (points.size() < 3) return keep;
  keep.front() = keep.back() = true;
  std::vector<std::pair<std::size_t, std::size_t>> spans = {{0, points.size() - 1}};
  while (!spans.empty()) {
    const auto [first, last] = spans.back();
    spans.pop_back();
    const Point a = points[first], b = points[last];
    const double dx = b.x - a.x, dy = b.y - a.y, length = std::hypot(dx, dy);
    double farthest = -1;
    std::size_t split = first;
    for (std::size_t k = first + 1; k < last; ++k) {
      const double ex = points[k].x - a.x, ey = points[k].y - a.y;
      const double distance =
          length > 0 ? std::abs(ex * dy - ey * dx) / length : std::hypot(ex, ey);
      if (distance > farthest) farthest = distance, split = k;
    }
    if (farthest > tolerance) {
      keep[split] = true;
      spans.push_back({first, split});
      spans.push_back({split, last});
    }
  }
  return keep;
}

namespace {

/// The fractions [u0, u1] of the segment from a to b that lie inside `box` (Liang-Barsky);
/// false when none of it does.
bool clip(Point a, Point b, const Box& box, double& u0, double& u1) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double p[4] = {-dx, dx, -dy, dy};
  const double q[4] = {a.x - box.left, box.right - a.x, a.y - box.top, box.bottom - a.y};
  u0 = 0, u1 = 1;
  for (int k = 0; k < 4; ++k) {
    if (p[k] == 0) {
      if (q[k] < 0) return false;  // parallel to this edge and outside it
      continue;
    }
    const double r = q[k] / p[k];
    if (p[k] < 0)
      u0 = std::max(u0, r);
    else
      u1 = std::min(u1, r);
  }
  return u0 < u1;
}

bool inside(Point p, const Box& box) {
  return p.x >= box.left && p.x <= box.right && p.y >= box.top && p.y <= box.bottom;
}

Point clamped(Point p, const Box& box) {
  return {std::clamp(p.x, box.left, box.right), std::clamp(p.y, box.top, box.bottom)};
}

}  // namespace

ShapeBatch::ShapeBatch(int width, int height)
    : dash_bounds_{-double(width), -double(height), 2.0 * width, 2.0 * height} {}

void ShapeBatch::line(Point a, Point b, double width, Rgba8 color) {
  line(a, b, width, color, color);
}

void ShapeBatch::line(Point a, Point b, double width, Rgba8 color_a, Rgba8 color_b) {
  const double dx = b.x - a.x, dy = b.y - a.y;
  const double length = std::hypot(dx, dy);
  if (!(length > 0)) return;
  const double half = 0.5 * width;
  // The quad reaches one pixel past the stroke's edge, where the shader ramps coverage to 0.
  const double reach = half + 1;
  const double ux = dx / length, uy = dy / length;  // along
  const double nx = -uy * reach, ny = ux * reach;   // across
  const double ax = a.x - ux * half, ay = a.y - uy * half;
  const double bx = b.x + ux * half, by = b.y + uy * half;
  auto vertex = [&](double x, double y, double across, Rgba8 color) {
    vertices_.push_back({static_cast<float>(x), static_cast<float>(y), static_cast<float>(across),
                         static_cast<float>(half), color});
  };
  vertex(ax + nx, ay + ny, reach, color_a);
  vertex(ax - nx, ay - ny, -reach, color_a);
  vertex(bx + nx, by + ny, reach, color_b);
  vertex(bx + nx, by + ny, reach, color_b);
  vertex(ax - nx, ay - ny, -reach, color_a);
  vertex(bx - nx, by - ny, -reach, color_b);
}

void ShapeBatch::polyline(const std::vector<Point>& all_points, double width, Rgba8 color,
                          double dash) {
  const std::vector<bool> keep = simplified(all_points, 0.2);
  std::vector<Point> points;
  for (std::size_t k = 0; k < all_points.size(); ++k)
    if (keep[k]) points.push_back(all_points[k]);
  if (dash <= 0) {
    for (std::size_t i = 1; i < points.size(); ++i) line(points[i - 1], points[i], width, color);
    return;
  }
  // Walk the polyline by arc length, so the dashes run on across its corners.
  double phase = 0;  // arc length into the current dash + gap period
  for (std::size_t i = 1; i < points.size(); ++i) {
    Point a = points[i - 1], b = points[i];
    const double full_length = std::hypot(b.x - a.x, b.y - a.y);
    if (!std::isfinite(full_length)) continue;  // a point at infinity: nothing that could show
    double length = full_length;
    const double phase_at_a = phase;
    // A segment that leaves the bounds is walked over its part inside them only, from the phase
    // the walk would have reached there, so the dashes that show keep their places.
    const bool clipped = !inside(a, dash_bounds_) || !inside(b, dash_bounds_);
    if (clipped) {
      double u0 = 0, u1 = 0;
      if (!clip(a, b, dash_bounds_, u0, u1)) {
        phase = std::fmod(phase_at_a + full_length, 2 * dash);
        continue;
      }
      const Point from = {a.x + (b.x - a.x) * u0, a.y + (b.y - a.y) * u0};
      const Point to = {a.x + (b.x - a.x) * u1, a.y + (b.y - a.y) * u1};
      phase = std::fmod(phase_at_a + u0 * full_length, 2 * dash);
      // Clamped: far out, the ends are computed from huge numbers and only roughly inside.
      a = clamped(from, dash_bounds_), b = clamped(to, dash_bounds_);
      length = std::hypot(b.x - a.x, b.y - a.y);
    }
    double s = 0;
    while (s < length) {
      const bool on = phase < dash;
      const double step = std::min(length - s, (on ? dash : 2 * dash) - phase);
      if (on) {
        auto at = [&](double u) { return Point{a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u}; };
        // Squared-off ends would lengthen each dash by a width: pull them back in.
        const double inset = std::min(0.5 * width, 0.5 * step);
        line(at((s + inset) / length), at((s + step - inset) / length), width, color);
      }
      s += step;
      phase = std::fmod(phase + step, 2 * dash);
    }
    if (clipped) phase = std::fmod(phase_at_a + full_length, 2 * dash);
  }
}

void ShapeBatch::rect(Point a, Point b, Rgba8 color) {
  triangle(a, {b.x, a.y}, {a.x, b.y}, color);
  triangle({a.x, b.y}, {b.x, a.y}, b, color);
}

void ShapeBatch::triangle(Point a, Point b, Point c, Rgba8 color) {
  constexpr float kSolid = 1e6f;  // half width no pixel can be outside of: flat coverage 1
  for (const Point& p : {a, b, c})
    vertices_.push_back({static_cast<float>(p.x), static_cast<float>(p.y), 0.0f, kSolid, color});
}

ShapePass::ShapePass()
    : program_(shaders::shape_vert, shaders::shape_frag, "shape"),
      viewport_(program_.uniform("viewport")) {
  using Vertex = ShapeBatch::Vertex;
  stream_.bind();
  const auto stride = static_cast<GLsizei>(sizeof(Vertex));
  glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, x)));
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, across)));
  glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, stride,
                        reinterpret_cast<void*>(offsetof(Vertex, color)));
  for (GLuint attribute = 0; attribute < 3; ++attribute) glEnableVertexAttribArray(attribute);
}

void ShapePass::draw(const ShapeBatch& batch, int width, int height) {
  const auto& vertices = batch.vertices();
  if (vertices.empty()) return;
  program_.use();
  glUniform2f(viewport_, static_cast<float>(width), static_cast<float>(height));
  stream_.upload(vertices.data(), vertices.size() * sizeof(ShapeBatch::Vertex));
  glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(vertices.size()));
}

}  // namespace saltation::render
