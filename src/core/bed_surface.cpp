#include "core/bed_surface.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "core/contacts.h"

namespace saltation {

namespace {

// Resting: frozen, or touching something (touching[i] > 0) and slower than the rest speed.
std::vector<std::uint8_t> rest_of(const Model& model, const Grains& g,
                                  std::vector<std::uint8_t> touching) {
  const double v2 = model.rest_speed * model.rest_speed;
  for (std::size_t i = 0; i < g.size(); ++i) {
    touching[i] = g.is_fixed(i) || (touching[i] > 0 && g.vx[i] * g.vx[i] + g.vy[i] * g.vy[i] < v2);
  }
  return touching;
}

}  // namespace

std::vector<std::uint8_t> resting_grains(const Model& model, const NeighborList& pairs,
                                         const Grains& g) {
  std::vector<std::uint8_t> touching;
  count_contacts(model, pairs, g, touching);
  return rest_of(model, g, std::move(touching));
}

std::vector<std::uint8_t> resting_grains(const Model& model, const Grains& g,
                                         std::vector<std::uint8_t> touching) {
  mark_wall_contacts(model, g, touching.data());
  return rest_of(model, g, std::move(touching));
}

double bed_height(const Grains& g, const std::vector<std::uint8_t>& resting) {
  double h0 = 0;
  for (std::size_t i = 0; i < g.size(); ++i)
    if (resting[i]) h0 = std::max(h0, g.y[i]);
  return h0;
}

std::vector<std::size_t> surface_grains(const Grains& g, const std::vector<std::uint8_t>& resting,
                                        double width) {
  std::vector<std::size_t> out;
  if (g.size() == 0) return out;
  // Columns as wide as the largest grain: an x-overlapping grain is in the same or next column.
  const double d_max = *std::max_element(g.d.begin(), g.d.end());
  const int ncol = std::max(1, static_cast<int>(width / d_max));
  std::vector<std::vector<std::size_t>> cols(ncol);
  auto col_of = [&](double x) {
    return std::clamp(static_cast<int>(x / width * ncol), 0, ncol - 1);
  };
  for (std::size_t i = 0; i < g.size(); ++i)
    if (resting[i]) cols[col_of(g.x[i])].push_back(i);
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    if (!resting[i]) continue;
    const int c = col_of(g.x[i]);
    bool covered = false;
    for (int o = -1; o <= 1 && !covered; ++o) {
      if (ncol < 3 && o != 0) continue;
      for (std::size_t j : cols[(c + o + ncol) % ncol]) {
        if (j == i || g.y[j] <= g.y[i]) continue;
        if (std::abs(periodic_dx(g.x[j] - g.x[i], width)) < 0.5 * (g.d[i] + g.d[j])) {
          covered = true;
          break;
        }
      }
    }
    if (!covered) out.push_back(i);
  }
  return out;
}

}  // namespace saltation
