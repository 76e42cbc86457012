#include "render/overlay_pass.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace saltation::render {
namespace {

// The text size follows the frame height: 17 px in a 576 px frame, never below 8 px.
int text_size(int height) {
  return std::max(8, static_cast<int>(std::lround(0.03 * height)));
}

std::string format(const char* pattern, double value) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, pattern, value);
  std::string text = buffer;
  // A typographic minus sign, as in print.
  if (!text.empty() && text[0] == '-') text.replace(0, 1, "\u2212");
  return text;
}

/// The smallest 1, 2, 2.5 or 5 times a power of ten at or above v: axis ends that stay put
/// while the maximum wobbles from frame to frame.
double nice_ceil(double v) {
  if (!(v > 0)) return 0;
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  for (double step : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (step * decade >= v * (1 - 1e-9)) return step * decade;
  return 10 * decade;
}

double max_abs(const std::vector<float>& values) {
  double largest = 0;
  for (float v : values)
    if (std::isfinite(v)) largest = std::max(largest, std::abs(double{v}));
  return largest;
}

/// The profile's value at height y (m), linear between nodes and held beyond the ends.
double interpolate(const std::vector<float>& heights, const std::vector<float>& values, double y) {
  if (heights.empty() || values.size() != heights.size()) return 0;
  if (y <= heights.front()) return values.front();
  for (std::size_t k = 1; k < heights.size(); ++k)
    if (y <= heights[k]) {
      const double w = (y - heights[k - 1]) / (heights[k] - heights[k - 1]);
      return values[k - 1] + w * (values[k] - values[k - 1]);
    }
  return values.back();
}

/// "10⁻⁴", "1", "10", "10²": the labels of a logarithmic axis.
std::string power_of_ten(int exponent) {
  if (exponent == 0) return "1";
  if (exponent == 1) return "10";
  static const char* const digits[] = {"\u2070", "\u00b9", "\u00b2", "\u00b3", "\u2074",
                                       "\u2075", "\u2076", "\u2077", "\u2078", "\u2079"};
  std::string text = exponent < 0 ? "10\u207b" : "10";
  for (char c : std::to_string(std::abs(exponent))) text += digits[c - '0'];
  return text;
}

/// Three significant digits, as printed: "0.35", "1.2×10⁴" rather than "1.2e+04".
std::string number(double value) {
  const double magnitude = std::abs(value);
  if (magnitude == 0 || (magnitude >= 1e-3 && magnitude < 1e3)) return format("%.3g", value);
  if (magnitude >= 1e3 && magnitude < 1e4) return format("%.0f", value);  // %.3g: "1e+03"
  // printf rounds the mantissa and carries into the exponent; then drop the trailing zeros.
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.2e", magnitude);
  std::string mantissa(buffer, std::strchr(buffer, 'e'));
  const int exponent = std::atoi(std::strchr(buffer, 'e') + 1);
  while (mantissa.back() == '0') mantissa.pop_back();
  if (mantissa.back() == '.') mantissa.pop_back();
  const std::string sign = value < 0 ? "\u2212" : "";
  if (mantissa == "1") return sign + power_of_ten(exponent);
  return sign + mantissa + "\u00d7" + power_of_ten(exponent);
}

/// Centre of the pixel row or column at p, so one-pixel strokes cover exactly one pixel.
double snap(double p) {
  return std::floor(p) + 0.5;
}

}  // namespace

Overlays Overlays::parse(const std::vector<std::string>& names) {
  Overlays overlays;
  for (const std::string& name : names) {
    if (name == "wind")
      overlays.wind = true;
    else if (name == "concentration")
      overlays.concentration = true;
    else if (name == "momentum")
      overlays.momentum = true;
    else if (name == "h0")
      overlays.h0 = true;
    else
      throw std::runtime_error("render.overlays: unknown '" + name +
                               "' (wind, concentration, momentum, h0)");
  }
  return overlays;
}

OverlayPass::OverlayPass(int width, int height, const Overlays& overlays)
    : width_(width), height_(height), overlays_(overlays), text_(text_size(height)) {
  const int size = text_size(height);
  margin_ = std::max(3.0, std::round(0.6 * size));
  bar_height_ = std::max(4.0, std::round(0.6 * size));
  line_width_ = std::max(1.5, size / 8.0);
}

FrameLayout OverlayPass::draw(const Snapshot& snapshot, const View& view, const ColorScale& scale) {
  batch_.clear();
  FrameLayout layout;
  const bool has_profiles = !snapshot.profile_y.empty();

  // Curves first, so the axes and labels drawn after them stay legible on top.
  if (overlays_.wind && has_profiles) {
    double full = interpolate(snapshot.profile_y, snapshot.wind_u_log, view.top());
    if (!(full > 0)) full = max_abs(snapshot.wind_u);
    if (full > 0) {
      layout.wind = {margin_, 1, full, 0.4 * width_};
      // The wind is nil inside the bed: start the curves at the node just below h0.
      profile(snapshot, view, snapshot.wind_u_log, layout.wind, 0.75 * line_width_, kInk,
              4 * line_width_, snapshot.h0);
      profile(snapshot, view, snapshot.wind_u, layout.wind, line_width_, kInk, 0, snapshot.h0);
    }
  }
  if (overlays_.concentration && has_profiles) {
    // Logarithmic: the solid fraction falls by decades from the bed up through the
    // saltation layer, which a linear axis would squash against zero.
    const double largest = max_abs(snapshot.concentration);
    if (largest > 0) {
      const double full = std::pow(10.0, std::ceil(std::log10(largest) - 1e-9));
      layout.concentration = {width_ - margin_, -1, full, 0.15 * width_, 4};
      profile(snapshot, view, snapshot.concentration, layout.concentration, line_width_,
              kConcentrationInk);
    }
  }
  if (overlays_.momentum && has_profiles) {
    const double full = nice_ceil(max_abs(snapshot.momentum));
    if (full > 0) {
      layout.momentum = {width_ - margin_, -1, full, 0.15 * width_};
      profile(snapshot, view, snapshot.momentum, layout.momentum, line_width_, kMomentumInk);
    }
  }
  if (overlays_.h0) {
    const double y = view.py(snapshot.h0);
    batch_.polyline({{0, y}, {double(width_), y}}, line_width_, kBedInk, 3 * line_width_);
    // Labelled left of where the right-hand profiles can reach, clear of the wind's foot.
    label("h\u2080", 0.8 * width_ - margin_, y - 0.4 * text_.line_height(), kBedInk, Align::kRight);
  }

  // The axes, each in its profile's colour: the wind's under the status line on the left, level
  // with the colour bar; the others stacked under the colour bar's labels on the right.
  const double row = text_.line_height();
  if (layout.wind.full_scale > 0)
    axis(layout.wind, margin_ + row + 0.5 * bar_height_, kInk, "wind u [m/s]   (dashed: log law)");
  double right_axis = margin_ + 2.5 * row + bar_height_;
  if (layout.concentration.full_scale > 0) {
    axis(layout.concentration, right_axis, kConcentrationInk, "concentration");
    right_axis += 2 * row;
  }
  if (layout.momentum.full_scale > 0)
    axis(layout.momentum, right_axis, kMomentumInk, "momentum transfer [N/m\u00b3]");
  color_bar(scale);
  status_line(snapshot);
  shapes_.draw(batch_, width_, height_);
  text_.draw(width_, height_);
  if (!snapshot.caption.empty()) {
    // Its own batch, drawn last: the backing must cover the labels' text as well as their shapes.
    caption(snapshot.caption);
    shapes_.draw(caption_batch_, width_, height_);
    caption_text_->draw(width_, height_);
  }
  return layout;
}

void OverlayPass::caption(const std::string& text) {
  // 26 px in a 576 px frame: reads as a title over the 17 px labels, never below 10 px.
  const int size = std::max(10, static_cast<int>(std::lround(0.045 * height_)));
  if (!caption_text_) caption_text_ = std::make_unique<TextPass>(size);
  const TextPass& t = *caption_text_;
  // Under the frame's own labels (status line, wind axis, colour bar: ~0.1 of the height),
  // above the air where the grains hop, clear of the bed; as the live session's captions.
  const double pad = 0.4 * size;
  const double baseline = std::round(0.13 * height_ + pad + t.ascent());
  const double width = t.measure(text);
  const double left = std::round(0.5 * (width_ - width));
  caption_batch_.clear();
  caption_batch_.rect({left - 0.5 * size, std::round(baseline - t.ascent() - pad)},
                      {left + width + 0.5 * size, std::round(baseline + t.descent() + pad)},
                      {255, 255, 255, 200});
  caption_text_->add(text, left, baseline, kInk);
}

void OverlayPass::label(std::string_view text, double x, double baseline, Rgba8 color,
                        Align align) {
  // A translucent white backing keeps labels legible over grains and curves.
  constexpr Rgba8 kHalo{255, 255, 255, 170};
  const double width = text_.measure(text);
  const double left = align == Align::kLeft ? x : x - width * (align == Align::kCenter ? 0.5 : 1);
  batch_.rect({std::round(left) - 2, std::round(baseline) - text_.ascent() - 1},
              {std::round(left + width) + 2, std::round(baseline) + text_.descent() + 1}, kHalo);
  text_.add(text, x, baseline, color, align);
}

void OverlayPass::status_line(const Snapshot& snapshot) {
  const std::string line = "t = " + format("%.3f", snapshot.t) +
                           " s    \u03b8 = " + format("%.3f", snapshot.theta) +
                           "    u* = " + format("%.3f", snapshot.u_star) +
                           " m/s    q\u0303 = " + number(snapshot.q_tilde);
  label(line, margin_, margin_ + text_.ascent(), kInk);
}

void OverlayPass::color_bar(const ColorScale& scale) {
  // Top right: title, the bar one pixel column per colour, then min, middle and max below.
  const double length = std::round(std::max(48.0, 0.2 * width_));
  const double x0 = width_ - margin_ - length, x1 = width_ - margin_;
  const double y0 = std::round(margin_ + text_.line_height()), y1 = y0 + bar_height_;
  label(scale.label(), 0.5 * (x0 + x1), margin_ + text_.ascent(), kInk, Align::kCenter);
  for (double x = x0; x < x1; ++x) {
    const double t = (x + 0.5 - x0) / length;
    batch_.rect({x, y0}, {x + 1, y1}, scale.map().at(t));
  }
  // A one-pixel frame on the pixels just outside the bar.
  const double left = x0 - 0.5, right = x1 + 0.5, top = y0 - 0.5, bottom = y1 + 0.5;
  batch_.line({left, top}, {right, top}, 1, kInk);
  batch_.line({left, bottom}, {right, bottom}, 1, kInk);
  batch_.line({left, top}, {left, bottom}, 1, kInk);
  batch_.line({right, top}, {right, bottom}, 1, kInk);
  const double labels_y = y1 + 2 + text_.ascent();
  const std::string low = number(scale.min()), high = number(scale.max());
  // + 0.0 turns the -0 of a symmetric range into 0.
  const std::string middle = number(0.5 * (scale.min() + scale.max()) + 0.0);
  label(low, x0, labels_y, kInk, Align::kLeft);
  label(high, x1, labels_y, kInk, Align::kRight);
  // The middle value only where it cannot run into the end values.
  const double half_room = 0.5 * length - std::max(text_.measure(low), text_.measure(high));
  if (0.5 * text_.measure(middle) + text_.line_height() < half_room)
    label(middle, 0.5 * (x0 + x1), labels_y, kInk, Align::kCenter);
}

void OverlayPass::axis(const ProfileAxis& a, double y, Rgba8 color, const std::string& name) {
  // A thin line from value 0 to full scale, end ticks, their values below, the name beyond.
  const double y_line = snap(y);
  const double x_zero = snap(a.anchor), x_full = snap(a.x(a.full_scale));
  const double tick = 0.5 * bar_height_;
  batch_.line({x_zero, y_line}, {x_full, y_line}, 1, color);
  batch_.line({x_zero, y_line - tick}, {x_zero, y_line + tick}, 1, color);
  batch_.line({x_full, y_line - tick}, {x_full, y_line + tick}, 1, color);
  const double labels_y = y_line + tick + 1 + text_.ascent();
  const bool from_left = a.direction > 0;
  std::string zero_label = "0", full_label = number(a.full_scale);
  if (a.decades > 0) {
    const int top = static_cast<int>(std::lround(std::log10(a.full_scale)));
    zero_label = power_of_ten(top - a.decades);
    full_label = power_of_ten(top);
    for (int k = 1; k < a.decades; ++k) {  // a small tick at each decade between
      const double x = snap(a.anchor + a.direction * k * a.length / a.decades);
      batch_.line({x, y_line - 0.5 * tick}, {x, y_line}, 1, color);
    }
  }
  label(zero_label, x_zero, labels_y, color, from_left ? Align::kLeft : Align::kRight);
  label(full_label, x_full, labels_y, color, Align::kCenter);
  if (from_left) {
    // The long wind axis has room for its name between the end labels; in a small frame only
    // for the part before the first double space.
    const double room = std::abs(x_full - x_zero) - text_.measure(zero_label) -
                        text_.measure(full_label) - 2 * text_.line_height();
    std::string shown = name;
    if (text_.measure(shown) > room) shown = name.substr(0, name.find("  "));
    if (text_.measure(shown) <= room)
      label(shown, 0.5 * (x_zero + x_full), labels_y, color, Align::kCenter);
  } else {
    const double gap = 0.6 * text_.line_height();
    label(name, x_full - gap, y_line + 0.35 * text_.ascent(), color, Align::kRight);
  }
}

void OverlayPass::profile(const Snapshot& snapshot, const View& view,
                          const std::vector<float>& values, const ProfileAxis& a, double width,
                          Rgba8 color, double dash, double from_height) {
  if (values.size() != snapshot.profile_y.size()) return;
  const auto& heights = snapshot.profile_y;
  std::size_t first = 0;
  while (first + 1 < heights.size() && heights[first + 1] <= from_height) ++first;
  std::vector<Point> points;
  auto flush = [&] {
    batch_.polyline(points, width, color, dash);
    points.clear();
  };
  for (std::size_t k = first; k < values.size(); ++k) {
    if (!std::isfinite(values[k]) || !std::isfinite(heights[k])) {
      flush();  // a gap in the data is a gap in the curve
      continue;
    }
    points.push_back({a.x(values[k]), view.py(heights[k])});
  }
  flush();
}

}  // namespace saltation::render
