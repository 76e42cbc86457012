// The wind profile: the regular log law, the grain-stress feedback, its relaxation and the
// 0.1 u* bed rule (physics.md, "Wind").
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/model.h"
#include "core/scene.h"
#include "core/wind.h"

using namespace saltation;

namespace {

Model wind_model(double theta = 0.1) {
  Scene s = parse_scene("[wind]\nshields = " + std::to_string(theta) + "\n", "wind.toml");
  return resolve_model(s);
}

/// The model's profile with the given grid (m), feedback and T_w (s).
WindProfile profile(Model m, double grid, bool feedback, double relaxation) {
  m.wind_grid = grid;
  m.effects.feedback = feedback;
  m.relaxation = relaxation;
  return WindProfile(m);
}

double log_law(const Model& m, double u_star, double h0, double y) {
  return y <= h0 ? 0.0 : u_star / m.kappa * std::log(1.0 + (y - h0) / m.y0);
}

}  // namespace

TEST(WindProfile, WithoutGrainsEqualsTheLogProfile) {
  const Model m = wind_model();
  for (bool feedback : {false, true}) {
    WindProfile w = profile(m, 0.25 * m.d_mean, feedback, 1e-3);
    const double h0 = 3.3 * m.d_mean;  // mid-cell: the first cell starts at h0, not at a node
    w.set_bed(h0);
    for (int k = 0; k < 5; ++k) {
      w.end_step();
      w.rebuild(1e-5);
    }
    EXPECT_DOUBLE_EQ(w.h0(), h0);
    for (double y = 0; y < m.height; y += 0.173 * m.d_mean) {
      const double expect = log_law(m, m.u_star, h0, y);
      EXPECT_NEAR(w.u(y), expect, 1e-9 * std::max(1.0, expect)) << "y = " << y;
      if (y > h0) EXPECT_NEAR(w.dudy(y), m.u_star / (m.kappa * (y - h0 + m.y0)), 1e-9 * w.dudy(y));
    }
  }
}

TEST(WindProfile, IsZeroAtAndBelowTheBed) {
  const Model m = wind_model();
  WindProfile w = profile(m, 0.25 * m.d_mean, true, 1e-3);
  w.set_bed(4e-4);
  w.rebuild(0);
  EXPECT_EQ(w.u(4e-4), 0.0);
  EXPECT_EQ(w.u(1e-4), 0.0);
  EXPECT_EQ(w.dudy(1e-4), 0.0);
  EXPECT_GT(w.u(4e-4 + 1e-9), 0.0);
  EXPECT_NEAR(w.u(4e-4 + 1e-9), m.u_star / m.kappa * 1e-9 / m.y0,
              1e-6);  // u' = u*/(kappa y0) at h0
}

TEST(WindProfile, GrainStressWeakensTheWindNearTheBedAndLeavesItParallelAbove) {
  const Model m = wind_model();
  const double grid = 0.25 * m.d_mean, h0 = 2 * m.d_mean;
  WindProfile w = profile(m, grid, true, 1e-3);
  w.set_bed(h0);
  // Grains carrying 40% of rho_a u*^2 spread over the 10 D above the bed.
  const double full = m.rho_a * m.u_star * m.u_star;
  const int layer_cells = 40;
  for (int step = 0; step < 2000; ++step) {
    for (int c = 0; c < layer_cells; ++c)
      w.add_stress(h0 + (c + 0.5) * grid, 0.4 * full * m.area / layer_cells);
    w.end_step();
    if (step % 10 == 9) w.rebuild(1e-4);  // 20 ms in all: 20 T_w, so fully relaxed
  }
  EXPECT_NEAR(w.stress_at_node(static_cast<int>(h0 / grid) + 1), 0.4 * full, 0.02 * full);
  // Near the bed: weaker than the log law, and the local shear velocity is u* sqrt(1 - 0.4).
  const double y_low = h0 + 2 * m.d_mean;
  EXPECT_LT(w.u(y_low), log_law(m, m.u_star, h0, y_low));
  // Cell 10 lies between nodes 10 and 11, which carry the drag of 38 and 37 of the 40 loaded cells.
  EXPECT_NEAR(w.u_tau(h0 + 0.5 * m.d_mean), m.u_star * std::sqrt(1 - 0.4 * 37.5 / 40),
              1e-6 * m.u_star);
  // Above the layer: u_tau = u*, so the profile is the log profile shifted down (parallel).
  const double y1 = h0 + 20 * m.d_mean, y2 = h0 + 60 * m.d_mean;
  EXPECT_NEAR(w.u_tau(y1), m.u_star, 1e-12);
  const double gap1 = log_law(m, m.u_star, h0, y1) - w.u(y1);
  const double gap2 = log_law(m, m.u_star, h0, y2) - w.u(y2);
  EXPECT_GT(gap1, 0.05 * w.u(y1));
  EXPECT_NEAR(gap1, gap2, 1e-9 * w.u(y2));
}

TEST(WindProfile, StressRelaxesExponentiallyWithTimeConstantTw) {
  const Model m = wind_model();
  const double grid = 0.25 * m.d_mean, tw = 1e-3, dt = 1e-5;
  WindProfile w = profile(m, grid, true, tw);
  w.set_bed(0);
  const double f = 0.3 * m.rho_a * m.u_star * m.u_star * m.area;  // a constant drag in cell 10
  for (int k = 1; k <= 100; ++k) {
    w.add_stress(10.5 * grid, f);
    w.end_step();
    w.rebuild(dt);
    // tau(t) = tau_inf (1 - exp(-t/T_w)), exactly, whatever the rebuild interval.
    EXPECT_NEAR(w.stress_at_node(0), f / m.area * -std::expm1(-k * dt / tw), 1e-12 * f / m.area);
  }
}

TEST(WindProfile, CellsWhereGrainsCarryNearlyAllStressCountAsBed) {
  const Model m = wind_model();
  const double grid = 0.25 * m.d_mean;
  WindProfile w =
      profile(m, grid, true, 1e-6);  // T_w << rebuild interval: the profile sees the new stress
  w.set_bed(1.1 * grid);             // cell 1
  const double full = m.rho_a * m.u_star * m.u_star;
  // 1.2 rho_a u*^2 carried by grains in cell 4: nodes 1..4 carry it all, node 5 none. Cells 1..3
  // (tau from their two nodes: 1.2) have u_tau = 0 -> bed; cell 4 (tau 0.6) has u_tau = 0.63 u*.
  w.add_stress(4.5 * grid, 1.2 * full * m.area);
  w.end_step();
  w.rebuild(1e-3);
  EXPECT_DOUBLE_EQ(w.h0(), 4 * grid);
  EXPECT_DOUBLE_EQ(w.h0_bed(), 1.1 * grid);
  EXPECT_EQ(w.u(3.9 * grid), 0.0);
  EXPECT_NEAR(w.u_tau(4.5 * grid), m.u_star * std::sqrt(1 - 0.6), 1e-12);
  EXPECT_GT(w.u(4.5 * grid), 0.0);
}

TEST(WindProfile, NewShearVelocityScalesTheProfile) {
  const Model m = wind_model(0.1);
  WindProfile w = profile(m, 0.25 * m.d_mean, false, 1e-3);
  const double y = 20 * m.d_mean, u1 = w.u(y);
  w.set_shear(2 * m.u_star);
  w.rebuild(1e-5);
  EXPECT_NEAR(w.u(y), 2 * u1, 1e-12 * u1);
}

// The fluid pass's sweeps: sample() and add_stresses() give exactly what u(), dudy() and
// add_stress() give grain by grain (the same arithmetic, in sweeps that vectorize).
TEST(WindProfile, SweepsOverGrainsEqualTheGrainByGrainLookupsExactly) {
  const Model m = wind_model();
  const double grid = 0.25 * m.d_mean, h0 = 3.3 * m.d_mean;
  WindProfile one = profile(m, grid, true, 1e-3), sweep = profile(m, grid, true, 1e-3);
  one.set_bed(h0);
  sweep.set_bed(h0);
  // Heights below, at and above h0, and outside the domain (clamped to the end cells); grains
  // [0, 3) are outside the range swept.
  std::vector<double> y, vx, mass, accel;
  for (int i = 0; i < 200; ++i) {
    y.push_back((i % 7 == 0 ? h0 : (i * 0.37 - 2.0) * m.d_mean) + (i == 199 ? m.height : 0.0));
    vx.push_back(0.01 * (i % 13) - 0.05);
    mass.push_back(1e-8 * (1 + i % 5));
    accel.push_back(0.3 * (i % 11) - 1.0);
  }
  for (int step = 0; step < 30; ++step) {
    for (std::size_t i = 3; i < y.size(); ++i) one.add_stress(y[i], mass[i] * accel[i]);
    sweep.add_stresses(y.data(), mass.data(), accel.data(), 3, y.size());
    one.end_step();
    sweep.end_step();
    if (step % 10 == 9) {
      one.rebuild(1e-4);
      sweep.rebuild(1e-4);
    }
  }
  for (int k = 0; k <= one.cells(); ++k)
    EXPECT_EQ(one.stress_at_node(k), sweep.stress_at_node(k)) << "node " << k;
  EXPECT_GT(one.stress_at_node(one.cells() / 4), 0.0);  // the tally did reach the profile
  std::vector<double> rx(y.size(), -7.0), dudy(y.size(), -7.0), rx_only(y.size(), -7.0);
  sweep.sample(y.data(), vx.data(), 3, y.size(), rx.data(), dudy.data());
  sweep.sample(y.data(), vx.data(), 3, y.size(), rx_only.data(), nullptr);
  for (std::size_t i = 0; i < y.size(); ++i) {
    SCOPED_TRACE("grain " + std::to_string(i));
    if (i < 3) {
      EXPECT_EQ(rx[i], -7.0);  // outside [n0, n): untouched
      EXPECT_EQ(dudy[i], -7.0);
      continue;
    }
    EXPECT_EQ(rx[i], vx[i] - one.u(y[i]));
    EXPECT_EQ(dudy[i], one.dudy(y[i]));
    EXPECT_EQ(rx_only[i], rx[i]);
  }
}
