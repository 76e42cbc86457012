#include "render/overlay_pass.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <utility>

#include "core/text.h"
#include "render/gl.h"
#include "render/ticks.h"

namespace saltation::render {
namespace {

// The text size follows the frame height, 17 px in a 576 px frame, and narrow frames: the
// status line must fit across. Never below 8 px.
int text_size(int width, int height) {
  return std::max(8, static_cast<int>(std::lround(std::min(0.03 * height, width / 70.0))));
}

const std::string kWindName = "wind u [m/s]";
const std::string kConcentrationName = "solid fraction";
const std::string kMomentumName = "momentum [N/m\u00b3]";

std::string number_text(const char* pattern, double value) {
  return with_minus_sign(format(pattern, value));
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

/// Centre of the pixel row or column at p, so one-pixel strokes cover exactly one pixel.
double snap(double p) {
  return std::floor(p) + 0.5;
}

}  // namespace

void ProfileAverage::add(double t, const std::vector<float>& values) {
  const bool restart = average_.size() != values.size() || t < last_t_ || t - last_t_ > 10 * tau_;
  const double w = restart ? 1.0 : 1.0 - std::exp(-(t - last_t_) / tau_);
  if (restart) average_.assign(values.size(), std::numeric_limits<float>::quiet_NaN());
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(values[k])) continue;
    const double a = restart || !std::isfinite(average_[k]) ? values[k] : average_[k];
    average_[k] = static_cast<float>(a + w * (values[k] - a));
  }
  last_t_ = t;
}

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

OverlayPass::OverlayPass(const RenderSection& render)
    : width_(render.width),
      height_(render.height),
      overlays_(Overlays::parse(render.overlays)),
      title_(render.title),
      // Enough decimals to tell consecutive frames apart: 2 at 30 frames/s, 3 at 1000.
      time_decimals_(std::clamp(static_cast<int>(std::ceil(std::log10(render.fps) - 1e-9)), 1, 6)),
      slow_motion_(render.fps / render.playback_fps),
      text_(text_size(render.width, render.height)),
      band_(render.width, render.height),
      curves_(render.width, render.height),
      batch_(render.width, render.height),
      header_(render.width, render.height) {
  const int size = text_size(width_, height_);
  margin_ = std::max(3.0, std::round(0.6 * size));
  bar_height_ = std::max(4.0, std::round(0.6 * size));
  line_width_ = std::max(2.0, size / 8.0);
}

FrameLayout OverlayPass::draw(const Snapshot& snapshot, const View& view, const ColorScale& scale) {
  if (!snapshot.profile_y.empty()) fix_scales(snapshot, view);

  // The header: the left column (status, wind axis, legend) and the right one (colour bar, the
  // right-hand axes) side by side when both fit, else the right one under the left one. In a
  // frame too small for all of it (more than 40 % of the height), the legend goes first.
  for (const bool with_legend : {true, false}) {
    batch_.clear();
    layout_.text.clear();
    text_.clear();
    if (caption_text_) caption_text_->clear();
    const double gap = 2 * text_.line_height();
    const double right_width = right_column_width();
    const bool side_by_side =
        2 * margin_ + left_column_min_width(snapshot) + gap + right_width <= width_;
    const double room = width_ - 2 * margin_ - (side_by_side ? right_width + gap : 0);
    const double left_bottom = left_column(snapshot, view, margin_, room, with_legend);
    const double right_bottom = right_column(scale, side_by_side ? margin_ : left_bottom);
    double bottom = std::max(left_bottom, right_bottom);
    if (!snapshot.caption.empty()) bottom = caption(snapshot.caption, bottom);
    layout_.plot_top = std::round(bottom + 0.5 * margin_);
    if (layout_.plot_top <= 0.4 * height_) break;
  }
  // The band under the text: grains beneath it fade, the text on it stays legible.
  band_.clear();
  curves_.clear();
  band_.rect({0, 0}, {double(width_), layout_.plot_top}, {255, 255, 255, 215});

  // The curves, under the header and clipped to the plot below it.
  if (overlays_.wind && layout_.wind.full_scale > 0) {
    // The wind is nil inside the bed: start the curves at the node just below h0.
    profile(snapshot, view, snapshot.wind_u_log, layout_.wind, 0.75 * line_width_, kWindInk,
            4 * line_width_, snapshot.h0);
    profile(snapshot, view, snapshot.wind_u, layout_.wind, line_width_, kWindInk, 0, snapshot.h0);
  }
  if (overlays_.concentration && layout_.concentration.full_scale > 0)
    profile(snapshot, view, concentration_.values(), layout_.concentration, line_width_,
            kConcentrationInk);
  if (overlays_.momentum && layout_.momentum.full_scale > 0)
    profile(snapshot, view, momentum_.values(), layout_.momentum, line_width_, kMomentumInk);
  if (overlays_.h0) {
    // Two pixels on an even row pair: 4:2:0 movies keep its colour.
    const double y = 2 * std::floor(view.py(snapshot.h0) / 2) + 1;
    curves_.polyline({{0, y}, {double(width_), y}}, 2, kBedInk, 3 * line_width_);
  }
  // The box's edges, where the view shows periodic copies beside it.
  if (snapshot.width > 0 && view.right() - view.left() > snapshot.width * (1 + 1e-9)) {
    const Copies edges = periodic_copies(0, 0, view.left(), view.right(), snapshot.width);
    for (long k = edges.first; k <= edges.last; ++k) {
      const double x = snap(view.px(static_cast<double>(k) * snapshot.width));
      curves_.polyline({{x, 0}, {x, double(height_)}}, 1, kInk, line_width_);
    }
  }

  const int header_rows = static_cast<int>(layout_.plot_top);
  glEnable(GL_SCISSOR_TEST);
  glScissor(0, 0, width_, std::max(0, height_ - header_rows));
  shapes_.draw(curves_, width_, height_);
  glDisable(GL_SCISSOR_TEST);

  // The header but its status line changes only with the axes, the legend or the caption: it is
  // drawn again only then, and otherwise comes from the cache.
  const std::span<const std::byte> no_caption;
  if (header_.stale({band_.bytes(), batch_.bytes(), text_.queued(),
                     caption_text_ ? caption_text_->queued() : no_caption})) {
    header_.begin(header_rows);
    shapes_.draw(band_, width_, height_);
    shapes_.draw(batch_, width_, height_);
    text_.draw(width_, height_);
    if (caption_text_) caption_text_->draw(width_, height_);
    header_.end();
  }
  text_.clear();
  if (caption_text_) caption_text_->clear();
  header_.draw(header_rows);
  // The status line, new every frame, over the cached header (no other text is under it).
  batch_.clear();
  queue_label(status_, batch_);
  shapes_.draw(batch_, width_, height_);
  text_.draw(width_, height_);
  return layout_;
}

void OverlayPass::fix_scales(const Snapshot& snapshot, const View& view) {
  if (!scales_fixed_) {
    scales_fixed_ = true;
    // The log law is proportional to u*: at the run's largest u* it reaches its largest at the
    // top of the view.
    double full = interpolate(snapshot.profile_y, snapshot.wind_u_log, view.top());
    if (snapshot.u_star > 0 && snapshot.u_star_max > snapshot.u_star)
      full *= snapshot.u_star_max / snapshot.u_star;
    if (!(full > 0)) full = max_abs(snapshot.wind_u);
    wind_full_ = round_up(full);
  }
  // The momentum transfer has no scale known beforehand, and a ratchet would stay pinned by the
  // trigger grains' first pull: the axis follows the averaged profile, in round steps.
  concentration_.add(snapshot.t, snapshot.concentration);
  momentum_.add(snapshot.t, snapshot.momentum);
  const double momentum_full = round_up(max_abs(momentum_.values()));
  if (overlays_.wind && wind_full_ > 0) layout_.wind = {margin_, 1, wind_full_, 0.4 * width_};
  if (overlays_.concentration)
    layout_.concentration = {width_ - margin_, -1, 1.0, 0.15 * width_, 4};
  if (overlays_.momentum && momentum_full > 0)
    layout_.momentum = {width_ - margin_, -1, momentum_full, 0.15 * width_};
}

std::string OverlayPass::status(const Snapshot& snapshot) const {
  const std::string t = "%." + std::to_string(time_decimals_) + "f";
  std::string line = "t = " + number_text(t.c_str(), snapshot.t) +
                     " s    \u03b8 = " + number_text("%.3f", snapshot.theta) +
                     "    u* = " + number_text("%.3f", snapshot.u_star) +
                     " m/s    q\u0303 = " + format_number(snapshot.q_tilde);
  if (slow_motion_ > 1.05) line += "    slow motion " + format_number(slow_motion_) + "\u00d7";
  return line;
}

double OverlayPass::left_column_min_width(const Snapshot& snapshot) const {
  double width = std::max(text_.measure(title_),
                          text_.measure(status(snapshot)) + text_.measure("00000"));  // digits vary
  if (overlays_.wind)
    width = std::max(width, 0.4 * width_ + text_.line_height() + text_.measure("000" + kWindName));
  return width;
}

double OverlayPass::left_column(const Snapshot& snapshot, const View& view, double y, double room,
                                bool with_legend) {
  const double row = row_height();
  if (!title_.empty()) {
    label(title_, margin_, y + text_.ascent());
    y += row;
  }
  // Queued after the header is drawn: it changes every frame, the rest of the header seldom.
  status_ = place_label(status(snapshot), margin_, y + text_.ascent(), Align::kLeft);
  layout_.text.push_back(status_.box);
  y += row;
  if (layout_.wind.full_scale > 0) y = axis(layout_.wind, y + axis_drop(), kWindInk, kWindName);
  return with_legend ? legend(snapshot, view, margin_, y + 0.25 * row, room) : y;
}

double OverlayPass::right_column_width() const {
  const double gap = 0.6 * text_.line_height();
  double width = std::round(std::max(48.0, 0.2 * width_));
  if (overlays_.concentration)
    width = std::max(width, 0.15 * width_ + gap + text_.measure("000" + kConcentrationName));
  if (overlays_.momentum)
    width = std::max(width, 0.15 * width_ + gap + text_.measure("000" + kMomentumName));
  return width;
}

double OverlayPass::right_column(const ColorScale& scale, double y) {
  color_bar(scale, y);
  y = layout_.color_bar.bottom + 2 + row_height();
  if (layout_.concentration.full_scale > 0)
    y = axis(layout_.concentration, y + axis_drop(), kConcentrationInk, kConcentrationName);
  if (layout_.momentum.full_scale > 0)
    y = axis(layout_.momentum, y + axis_drop(), kMomentumInk, kMomentumName);
  return y;
}

double OverlayPass::legend(const Snapshot& snapshot, const View& view, double x0, double y,
                           double room) {
  struct Entry {
    Rgba8 color;
    double dash;  // 0: solid; < 0: a scale bar
    std::string name;
  };
  std::vector<Entry> entries;
  if (layout_.wind.full_scale > 0) {
    entries.push_back({kWindInk, 0, "wind slowed by the grains"});
    entries.push_back({kWindInk, 4 * line_width_, "log law without grains"});
  }
  if (overlays_.h0) entries.push_back({kBedInk, 3 * line_width_, "h\u2080 bed height"});
  if (layout_.concentration.full_scale > 0)
    entries.push_back({kConcentrationInk, 0, "concentration (0.05 s mean)"});
  if (layout_.momentum.full_scale > 0)
    entries.push_back({kMomentumInk, 0, "momentum transfer (0.05 s mean)"});
  // A scale bar: the round number of grain diameters closest to 3 line heights.
  const double per_d = snapshot.d_mean * view.scale();
  double diameters = 0;
  if (per_d > 0) {
    for (double n : {1.0, 2.0, 5.0, 10.0, 20.0, 50.0, 100.0, 200.0})
      if (n * per_d <= 4 * text_.line_height()) diameters = n;
    if (diameters > 0)
      entries.push_back({kInk, -diameters * per_d,
                         format_number(diameters) +
                             " D = " + format_number(diameters * snapshot.d_mean * 1e3) + " mm"});
  }
  const double row = row_height(), sample = 2 * text_.line_height(), gap = text_.line_height();
  double x = x0;
  for (const Entry& e : entries) {
    const double stroke = e.dash < 0 ? -e.dash : sample;
    const double width = stroke + 0.4 * row + text_.measure(e.name);
    if (x > x0 && x + width > x0 + room) {  // wrap
      x = x0;
      y += row;
    }
    const double mid = std::round(y + 0.5 * row) + 0.5;
    if (e.dash < 0) {
      const double tick = 0.3 * row;
      batch_.line({x, mid}, {x + stroke, mid}, 1.5, e.color);
      batch_.line({x, mid - tick}, {x, mid + tick}, 1.5, e.color);
      batch_.line({x + stroke, mid - tick}, {x + stroke, mid + tick}, 1.5, e.color);
    } else {
      batch_.polyline({{x, mid}, {x + stroke, mid}}, line_width_, e.color, e.dash);
    }
    label(e.name, x + stroke + 0.4 * row, y + text_.ascent());
    x += width + gap;
  }
  return entries.empty() ? y : y + row;
}

double OverlayPass::caption(const std::string& text, double y) {
  // Larger than the labels (26 px in a 576 px frame), centred under the header.
  const int size =
      std::max(10, static_cast<int>(std::lround(std::min(0.045 * height_, 0.025 * width_))));
  if (!caption_text_) caption_text_ = std::make_unique<TextPass>(size);
  const TextPass& t = *caption_text_;
  const double pad = 0.3 * size;
  const double baseline = std::round(y + pad + t.ascent());
  const double width = t.measure(text);
  const double left = std::round(0.5 * (width_ - width));
  layout_.text.push_back({left, baseline - t.ascent(), left + width, baseline + t.descent()});
  caption_text_->add(text, left, baseline, kInk);
  return baseline + t.descent() + pad;
}

OverlayPass::Label OverlayPass::place_label(std::string text, double x, double baseline,
                                            Align align) const {
  const double width = text_.measure(text);
  const double left = align == Align::kLeft ? x : x - width * (align == Align::kCenter ? 0.5 : 1);
  const Box box{std::round(left), std::round(baseline) - text_.ascent(), std::round(left + width),
                std::round(baseline) + text_.descent()};
  return {std::move(text), x, baseline, align, box};
}

void OverlayPass::queue_label(const Label& label, ShapeBatch& halos) {
  // A translucent white backing keeps labels legible over grains.
  constexpr Rgba8 kHalo{255, 255, 255, 170};
  const Box& box = label.box;
  halos.rect({box.left - 2, box.top - 1}, {box.right + 2, box.bottom + 1}, kHalo);
  text_.add(label.text, label.x, label.baseline, kInk, label.align);
}

void OverlayPass::label(std::string_view text, double x, double baseline, Align align) {
  const Label placed = place_label(std::string(text), x, baseline, align);
  layout_.text.push_back(placed.box);
  queue_label(placed, batch_);
}

void OverlayPass::color_bar(const ColorScale& scale, double y) {
  // Right-aligned: title, the bar one pixel column per colour, round ticks and their values.
  const double length = std::round(std::max(48.0, 0.2 * width_));
  const double x0 = width_ - margin_ - length, x1 = width_ - margin_;
  label(scale.label(), 0.5 * (x0 + x1), y + text_.ascent(), Align::kCenter);
  const double y0 = std::round(y + row_height()), y1 = y0 + bar_height_;
  for (double x = x0; x < x1; ++x) {
    const double t = (x + 0.5 - x0) / length;
    batch_.rect({x, y0}, {x + 1, y1}, scale.map().at(t));
  }
  layout_.color_bar = {x0, y0, x1, y1};
  // A one-pixel frame on the pixels just outside the bar.
  const double left = x0 - 0.5, right = x1 + 0.5, top = y0 - 0.5, bottom = y1 + 0.5;
  batch_.line({left, top}, {right, top}, 1, kInk);
  batch_.line({left, bottom}, {right, bottom}, 1, kInk);
  batch_.line({left, top}, {left, bottom}, 1, kInk);
  batch_.line({right, top}, {right, bottom}, 1, kInk);
  // As many round ticks as their values have room for.
  const double labels_y = y1 + 2 + text_.ascent();
  for (int count = 7; count >= 2; --count) {
    const std::vector<double> ticks = scale.ticks(count);
    double needed = 0;
    for (double v : ticks) needed += text_.measure(format_number(v)) + text_.line_height();
    if (needed > length && count > 2) continue;
    for (double v : ticks) {
      const double x = snap(x0 + (v - scale.min()) / (scale.max() - scale.min()) * length);
      batch_.line({x, y1}, {x, y1 + 0.4 * bar_height_}, 1, kInk);
      // The end values stay inside the bar's span.
      const Align align = x - x0 < 1 ? Align::kLeft : x1 - x < 1 ? Align::kRight : Align::kCenter;
      label(format_number(v), x, labels_y, align);
    }
    break;
  }
}

double OverlayPass::axis(const ProfileAxis& a, double y, Rgba8 color, const std::string& name) {
  // A thin line from value 0 to full scale, round ticks with their values below, the name
  // beside the line on the far side from the anchor.
  const double y_line = snap(y);
  const double x_zero = snap(a.anchor), x_full = snap(a.x(a.full_scale));
  const double tick = 0.5 * bar_height_;
  batch_.line({x_zero, y_line}, {x_full, y_line}, 1, color);
  const double labels_y = y_line + tick + 1 + text_.ascent();
  std::vector<std::pair<double, std::string>> ticks;  // px, label
  if (a.decades > 0) {
    const int top = static_cast<int>(std::lround(std::log10(a.full_scale)));
    for (int k = 0; k <= a.decades; k += 2)
      ticks.push_back(
          {a.anchor + a.direction * k * a.length / a.decades, power_of_ten(top - a.decades + k)});
    for (int k = 1; k < a.decades; k += 2) {  // a small tick at the other decades
      const double x = snap(a.anchor + a.direction * k * a.length / a.decades);
      batch_.line({x, y_line - 0.5 * tick}, {x, y_line}, 1, color);
    }
  } else {
    for (double v : round_ticks(0, a.full_scale, 6)) ticks.push_back({a.x(v), format_number(v)});
  }
  double free_from = -1e9;  // labels left to right, none over the previous one
  const std::string full_label = ticks.empty() ? "" : ticks.back().second;
  if (a.direction < 0) std::reverse(ticks.begin(), ticks.end());
  for (const auto& [x_tick, text] : ticks) {
    const double x = snap(x_tick);
    batch_.line({x, y_line - tick}, {x, y_line + tick}, 1, color);
    const double w = text_.measure(text);
    const Align align = std::abs(x - x_zero) < 1 ? (a.direction > 0 ? Align::kLeft : Align::kRight)
                                                 : Align::kCenter;
    const double left = align == Align::kLeft ? x : align == Align::kRight ? x - w : x - 0.5 * w;
    if (left < free_from) continue;
    label(text, x, labels_y, align);
    free_from = left + w + 0.5 * text_.line_height();
  }
  // Clear of the full-scale value centred under the line's end.
  const double gap = 0.6 * text_.line_height() + 0.5 * text_.measure(full_label);
  const double name_y = y_line + 0.35 * text_.ascent();
  if (a.direction > 0)
    label(name, x_full + gap, name_y);
  else
    label(name, x_full - gap, name_y, Align::kRight);
  return labels_y + text_.descent();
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
    curves_.polyline(points, width, color, dash);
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
