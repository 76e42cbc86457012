// The undamped gas of the energy tests (test_contacts.cpp, test_hard_cases.cpp): equal grains of
// the default 200 um in a 40 x 40 D box, e = 1 between grains and at both walls (gamma = 0), on a
// loose lattice with speeds uniform in a range and random directions.
#pragma once

#include <cmath>
#include <random>
#include <string>

#include "core/grains.h"
#include "core/model.h"
#include "core/scene.h"

namespace saltation::testing {

/// The scene: its [run] table is `run_keys` (e.g. "gravity = 0\n").
inline Scene undamped_gas_scene(const std::string& run_keys) {
  return parse_scene(
      "[run]\n" + run_keys +
          "[domain]\nwidth = 40\nheight = 40\n"
          "[grains]\ncount = 0\nd_sigma = 0\nfloor = \"flat\"\n[trigger]\ncount = 0\n"
          "[contact]\nrestitution = 1\nwall_restitution = 1\n",
      "undamped_gas.toml");
}

/// columns x rows grains at the centres of cells of pitch_x x pitch_y grain diameters, speeds
/// uniform in [v_min, v_max] m/s in random directions (seed 2011).
inline Grains undamped_gas(const Model& model, int columns, int rows, double pitch_x,
                           double pitch_y, double v_min, double v_max) {
  const double d = model.d_mean;
  Grains grains;
  std::mt19937_64 rng(2011);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI), speed(v_min, v_max);
  for (int i = 0; i < columns; ++i) {
    for (int j = 0; j < rows; ++j) {
      const double a = angle(rng), s = speed(rng);
      grains.add((i + 0.5) * pitch_x * d, (j + 0.5) * pitch_y * d, s * std::cos(a), s * std::sin(a),
                 d, model.rho_s, false);
    }
  }
  return grains;
}

}  // namespace saltation::testing
