#include "render/colormap.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "render/embedded_colormaps.h"

namespace saltation::render {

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

ColorScale::ColorScale(const RenderSection& render, const Snapshot& snapshot)
    : quantity_(parse(render.color_by)) {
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

  if (render.color_max >= render.color_min) {
    min_ = render.color_min;
    max_ = render.color_max;
  } else {
    // Automatic: from the grains that move; the floor would only pin the range at 0.
    double largest = 0;
    for (std::size_t i = 0; i < snapshot.x.size(); ++i) {
      if (i < snapshot.fixed.size() && snapshot.fixed[i]) continue;
      const double v = value(snapshot, i);
      largest = std::max(largest, diverging ? std::abs(v) : v);
    }
    min_ = diverging ? -largest : 0.0;
    max_ = largest;
  }
  // A degenerate range (every grain at rest, or min == max given) is widened by one unit.
  if (!(max_ > min_)) {
    if (diverging) min_ -= 1;
    max_ = min_ + (diverging ? 2 : 1);
  }
}

double ColorScale::value(const Snapshot& snapshot, std::size_t i) const {
  switch (quantity_) {
    case Quantity::kSpeed:
      return std::hypot(double{snapshot.vx[i]}, double{snapshot.vy[i]});
    case Quantity::kVx:
      return snapshot.vx[i];
    case Quantity::kVy:
      return snapshot.vy[i];
    case Quantity::kHeight:
      return snapshot.y[i] - snapshot.h0;
  }
  return 0;
}

}  // namespace saltation::render
