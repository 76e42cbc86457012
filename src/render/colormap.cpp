#include "render/colormap.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "render/embedded_colormaps.h"

namespace saltation::render {
namespace {

double value_of(ColorScale::Quantity quantity, const Snapshot& snapshot, std::size_t i) {
  switch (quantity) {
    case ColorScale::Quantity::kSpeed:
      return std::hypot(double{snapshot.vx[i]}, double{snapshot.vy[i]});
    case ColorScale::Quantity::kVx:
      return snapshot.vx[i];
    case ColorScale::Quantity::kVy:
      return snapshot.vy[i];
    case ColorScale::Quantity::kHeight:
      return snapshot.y[i] - snapshot.h0;
  }
  return 0;
}

}  // namespace

Colormap::Colormap(std::string_view name, std::string_view csv) : name_(name) {
  std::size_t count = 0;
  while (!csv.empty()) {
    const std::size_t end = std::min(csv.find('\n'), csv.size());
    const std::string line(csv.substr(0, end));
    csv.remove_prefix(std::min(end + 1, csv.size()));
    if (line.empty() || line[0] == '#') continue;
    float rgb[3];
    char* cursor = const_cast<char*>(line.c_str());
    for (float& channel : rgb) {
      char* next = nullptr;
      channel = std::strtof(cursor, &next);
      if (next == cursor || channel < 0 || channel > 1)
        throw std::runtime_error("colour map " + std::string(name) + ": bad entry '" + line + "'");
      cursor = *next == ',' ? next + 1 : next;
    }
    if (count == table_.size())
      throw std::runtime_error("colour map " + std::string(name) + ": more than 256 entries");
    auto to_byte = [](float c) { return static_cast<std::uint8_t>(std::lround(c * 255.0f)); };
    table_[count++] = {to_byte(rgb[0]), to_byte(rgb[1]), to_byte(rgb[2]), 255};
  }
  if (count != table_.size())
    throw std::runtime_error("colour map " + std::string(name) + ": " + std::to_string(count) +
                             " entries, 256 expected");
}

const Colormap& Colormap::viridis() {
  static const Colormap map("viridis", colormaps::viridis_csv);
  return map;
}

const Colormap& Colormap::coolwarm() {
  static const Colormap map("coolwarm", colormaps::coolwarm_csv);
  return map;
}

Rgba8 Colormap::at(double t) const {
  if (!(t > 0)) return table_.front();
  return table_[static_cast<std::size_t>(std::min(255.0, std::floor(t * 256.0)))];
}

ColorScale::Quantity ColorScale::parse(const std::string& color_by) {
  if (color_by == "speed") return Quantity::kSpeed;
  if (color_by == "vx") return Quantity::kVx;
  if (color_by == "vy") return Quantity::kVy;
  if (color_by == "height") return Quantity::kHeight;
  throw std::runtime_error("render.color_by: unknown '" + color_by + "' (speed, vx, vy or height)");
}

ColorScale::ColorScale(const std::string& color_by, ColorRange range)
    : quantity_(parse(color_by)), min_(range.min), max_(range.max) {
  const bool diverging = quantity_ == Quantity::kVx || quantity_ == Quantity::kVy;
  map_ = diverging ? &Colormap::coolwarm() : &Colormap::viridis();
  switch (quantity_) {
    case Quantity::kSpeed:
      label_ = "speed [m/s]";
      break;
    case Quantity::kVx:
      label_ = "vx [m/s]";
      break;
    case Quantity::kVy:
      label_ = "vy [m/s]";
      break;
    case Quantity::kHeight:
      label_ = "height above h\u2080 [m]";
      break;
  }
  // A degenerate range (every grain at rest, or min == max given) is widened by one unit.
  if (!(max_ > min_)) {
    if (diverging) min_ -= 1;
    max_ = min_ + (diverging ? 2 : 1);
  }
}

ColorRange ColorScale::frame_range(Quantity quantity, const Snapshot& snapshot) {
  const bool diverging = quantity == Quantity::kVx || quantity == Quantity::kVy;
  // From the grains that move; the floor would only pin the range at 0.
  double largest = 0;
  for (std::size_t i = 0; i < snapshot.x.size(); ++i) {
    if (i < snapshot.fixed.size() && snapshot.fixed[i]) continue;
    const double v = value_of(quantity, snapshot, i);
    largest = std::max(largest, diverging ? std::abs(v) : v);
  }
  return {diverging ? -largest : 0.0, largest};
}

ColorRange ColorScale::run_range(const RenderSection& render, const Snapshot& first) {
  if (render.color_max >= render.color_min) return {render.color_min, render.color_max};
  const Quantity quantity = parse(render.color_by);
  const double u = first.u_star_max > 0 ? first.u_star_max : first.u_star;
  double end = 0;
  switch (quantity) {
    case Quantity::kSpeed:
    case Quantity::kVx:
      end = round_up(4 * u);
      break;
    case Quantity::kVy:
      end = round_up(2 * u);
      break;
    case Quantity::kHeight:
      end = round_up(first.height - first.h0);
      break;
  }
  if (!(end > 0)) end = round_up(frame_range(quantity, first).max);
  if (!(end > 0)) end = 1;
  const bool diverging = quantity == Quantity::kVx || quantity == Quantity::kVy;
  return {diverging ? -end : 0.0, end};
}

std::vector<double> ColorScale::ticks(int count) const {
  return round_ticks(min_, max_, count);
}

double round_up(double v) {
  if (!(v > 0)) return 0;
  const double decade = std::pow(10.0, std::floor(std::log10(v)));
  for (double step : {1.0, 1.5, 2.0, 2.5, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0})
    if (step * decade >= v * (1 - 1e-9)) return step * decade;
  return 10 * decade;
}

double ColorScale::value(const Snapshot& snapshot, std::size_t i) const {
  return value_of(quantity_, snapshot, i);
}

}  // namespace saltation::render
