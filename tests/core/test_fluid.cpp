// Fluid forces: drag and lift against values computed by hand, and each effect switched off
// removing exactly its own contribution.
#include "core/fluid.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/bed.h"
#include "core/world.h"

using namespace saltation;

namespace {

// One grain of 200 um at height y (in D) with velocity (vx, vy), in a log wind with no feedback.
Scene one_grain_scene(double y_in_d, double vx, double vy, const std::string& wind_extra) {
  const double D = 200e-6;
  return parse_scene("[grains]\ncount = 0\n[trigger]\ncount = 0\n[wind]\nshields = 0.1\n"
                     "feedback = false\n" + wind_extra +
                     "\n[[grain]]\nx = 0.01\ny = " + std::to_string(y_in_d * D) +
                     "\nvx = " + std::to_string(vx) + "\nvy = " + std::to_string(vy) + "\n",
                     "one.toml");
}

}  // namespace

TEST(Fluid, DragAndLiftOnAGrainInShearMatchTheHandComputation) {
  for (double vx : {0.0, 1.0, 6.0}) {  // slower than the wind, and faster (6 m/s) at this height
    Scene sc = one_grain_scene(20, vx, 0.2, "lift = 0.425");
    Model m = resolve_model(sc);
    World w(sc, m, make_bed(sc, m, ""));
    const Grains& g = w.grains();
    const std::size_t i = g.size() - 1;
    const double D = g.d[i], y = g.y[i], h0 = w.h0();
    ASSERT_EQ(h0, 0.0);  // no resting grain: the bed is the wall

    // By hand (physics.md): u = (u*/kappa) ln(1 + (y - h0)/y0), u' = u*/(kappa (y - h0 + y0)).
    const double u = m.u_star / m.kappa * std::log(1 + (y - h0) / m.y0);
    const double du = m.u_star / (m.kappa * (y - h0 + m.y0));
    const double rx = vx - u, ry = 0.2, vr = std::hypot(rx, ry);
    const double re = m.rho_a * vr * m.d_mean / m.mu;
    const double cd = std::pow(std::pow(32 / re, 2.0 / 3) + 1, 1.5);
    const double mass = m.rho_s * M_PI * D * D * D / 6;
    const double fd = M_PI * D * D / 8 * m.rho_a * cd * vr;  // |F_d| / |v_r|
    const double lift = M_PI * D * D * D / 4 * m.rho_a * 0.425 * cd * (u - vx) * du;

    const FluidAccel a = w.fluid()->accel(g, *w.wind(), i);
    EXPECT_NEAR(a.drag_x, -fd * rx / mass, 1e-9 * std::abs(fd * rx / mass));
    EXPECT_NEAR(a.drag_y, -fd * ry / mass, 1e-9 * std::abs(fd * ry / mass));
    EXPECT_NEAR(a.lift_y, lift / mass, 1e-9 * std::abs(lift / mass));
    EXPECT_EQ(a.lift_y > 0, vx < u) << "lift pushes up a grain slower than the wind, down a faster one";
  }
}

TEST(Fluid, DragIsExactlyZeroAtZeroRelativeVelocity) {
  // Resting on the wall (slightly pressed into it): it is the bed, h0 is its centre, u(h0) = 0.
  Scene sc = one_grain_scene(0.49, 0.0, 0.0, "lift = 0.425");
  Model m = resolve_model(sc);
  World w(sc, m, make_bed(sc, m, ""));
  ASSERT_EQ(w.h0(), w.grains().y.back());
  const FluidAccel a = w.fluid()->accel(w.grains(), *w.wind(), w.grains().size() - 1);
  EXPECT_EQ(a.drag_x, 0.0);
  EXPECT_EQ(a.drag_y, 0.0);
  EXPECT_EQ(a.lift_y, 0.0);
  EXPECT_FALSE(std::isnan(a.drag_x + a.drag_y + a.lift_y));
}

TEST(Fluid, EachEffectSwitchedOffRemovesExactlyItsContribution) {
  // A grain in the air with the wind on, lift on: total = gravity + drag + lift.
  Scene with_lift = one_grain_scene(15, 0.5, -0.3, "lift = 0.425");
  Scene no_lift = one_grain_scene(15, 0.5, -0.3, "lift = 0");
  Scene no_wind = parse_scene("[grains]\ncount = 0\n[trigger]\ncount = 0\n[[grain]]\nx = 0.01\n"
                              "y = 0.003\nvx = 0.5\nvy = -0.3\n", "nowind.toml");
  auto accel = [](const Scene& sc, bool gravity, bool fluid) {
    Model m = resolve_model(sc);
    World w(sc, m, make_bed(sc, m, ""));
    w.forces_only(gravity, true, true, fluid);
    const Grains& g = w.grains();
    return std::pair{g.ax.back(), g.ay.back()};
  };
  Model m = resolve_model(with_lift);
  World w(with_lift, m, make_bed(with_lift, m, ""));
  const FluidAccel parts = w.fluid()->accel(w.grains(), *w.wind(), w.grains().size() - 1);
  ASSERT_NE(parts.lift_y, 0.0);

  const auto [ax_all, ay_all] = accel(with_lift, true, true);
  const auto [ax_nolift, ay_nolift] = accel(no_lift, true, true);
  const auto [ax_nowind, ay_nowind] = accel(no_wind, true, true);
  const auto [ax_gravity_off, ay_gravity_off] = accel(with_lift, false, true);
  // Term by term: gravity, drag and lift are what the totals differ by, bit for bit.
  EXPECT_EQ(ax_all, parts.drag_x);
  EXPECT_EQ(ay_all, -m.gravity + (parts.drag_y + parts.lift_y));
  EXPECT_EQ(ax_nolift, parts.drag_x);
  EXPECT_EQ(ay_nolift, -m.gravity + parts.drag_y);
  EXPECT_EQ(ax_nowind, 0.0);
  EXPECT_EQ(ay_nowind, -m.gravity);
  EXPECT_EQ(ay_gravity_off, parts.drag_y + parts.lift_y);
}

TEST(Fluid, EffectsNotCalledForAreNotBuilt) {
  auto effects = [](const std::string& text) {
    Scene sc = parse_scene(text, "e.toml");
    Model m = resolve_model(sc);
    World w(sc, m, make_bed(sc, m, ""));
    return std::pair{w.effects(), w.fluid() != nullptr};
  };
  const std::string base = "[grains]\ncount = 0\n[trigger]\ncount = 0\n";
  auto [none, fluid_none] = effects(base);
  EXPECT_FALSE(fluid_none);
  EXPECT_EQ(none, (std::vector<std::string>{"gravity", "contacts", "walls"}));
  auto [all, fluid_all] = effects(base + "[wind]\nlift = 0.425\n[perturbation]\nprobability = 0.2\n");
  EXPECT_TRUE(fluid_all);
  EXPECT_EQ(all, (std::vector<std::string>{"gravity", "contacts", "walls", "drag_cheng", "lift",
                                           "wind_feedback", "wind_profile", "perturbation"}));
  auto [nofb, fluid_nofb] = effects(base + "[wind]\nfeedback = false\ndrag = \"durst\"\n");
  EXPECT_EQ(nofb, (std::vector<std::string>{"gravity", "contacts", "walls", "drag_durst", "wind_profile"}));
  auto [nodrag, fluid_nodrag] = effects(base + "[wind]\ndrag = \"none\"\n");
  EXPECT_FALSE(fluid_nodrag);
  EXPECT_EQ(nodrag, (std::vector<std::string>{"gravity", "contacts", "walls", "wind_profile"}));
}
