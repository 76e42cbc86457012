// Fluid forces: drag and lift against values computed by hand, and each effect switched off
// removing exactly its own contribution.
#include <gtest/gtest.h>

#include <cmath>

#include "core/bed.h"
#include "core/drag.h"
#include "core/exposure.h"
#include "core/fluid.h"
#include "core/world.h"

using namespace saltation;

namespace {

// One grain of 200 um at height y (in D) with velocity (vx, vy), in a log wind with no feedback.
Scene one_grain_scene(double y_in_d, double vx, double vy, const std::string& wind_extra) {
  const double D = 200e-6;
  return parse_scene(
      "[grains]\ncount = 0\n[trigger]\ncount = 0\n[wind]\nshields = 0.1\n"
      "feedback = false\n" +
          wind_extra + "\n[[grain]]\nx = 0.01\ny = " + std::to_string(y_in_d * D) +
          "\nvx = " + std::to_string(vx) + "\nvy = " + std::to_string(vy) + "\n",
      "one.toml");
}

}  // namespace

TEST(Fluid, DragAndLiftOnAGrainInShearMatchTheHandComputation) {
  for (double vx : {0.0, 1.0, 6.0}) {  // slower than the wind, and faster (6 m/s) at this height
    Scene sc = one_grain_scene(20, vx, 0.2, "lift = 0.425");
    Model m = resolve_model(sc);
    World w(m, make_bed(sc, m, ""));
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
    EXPECT_EQ(a.lift_y > 0, vx < u)
        << "lift pushes up a grain slower than the wind, down a faster one";
  }
}

TEST(Fluid, DragIsExactlyZeroAtZeroRelativeVelocity) {
  // Resting on the wall (slightly pressed into it): it is the bed, h0 is its centre, u(h0) = 0.
  Scene sc = one_grain_scene(0.49, 0.0, 0.0, "lift = 0.425");
  Model m = resolve_model(sc);
  World w(m, make_bed(sc, m, ""));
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
  Scene no_wind = parse_scene(
      "[grains]\ncount = 0\n[trigger]\ncount = 0\n[[grain]]\nx = 0.01\n"
      "y = 0.003\nvx = 0.5\nvy = -0.3\n",
      "nowind.toml");
  auto accel = [](const Scene& sc, bool gravity, bool fluid) {
    Model m = resolve_model(sc);
    World w(m, make_bed(sc, m, ""));
    w.forces_only(gravity, true, true, fluid);
    const Grains& g = w.grains();
    return std::pair{g.ax.back(), g.ay.back()};
  };
  Model m = resolve_model(with_lift);
  World w(m, make_bed(with_lift, m, ""));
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
    World w(m, make_bed(sc, m, ""));
    return std::pair{w.effects(), w.fluid() != nullptr};
  };
  const std::string base = "[grains]\ncount = 0\n[trigger]\ncount = 0\n";
  auto [none, fluid_none] = effects(base);
  EXPECT_FALSE(fluid_none);
  EXPECT_EQ(none, (std::vector<std::string>{"gravity", "contacts", "walls"}));
  auto [all, fluid_all] =
      effects(base + "[wind]\nlift = 0.425\n[perturbation]\nprobability = 0.2\n");
  EXPECT_TRUE(fluid_all);
  EXPECT_EQ(all, (std::vector<std::string>{"gravity", "contacts", "walls", "drag_cheng", "lift",
                                           "wind_feedback", "wind_profile", "perturbation"}));
  auto [nofb, fluid_nofb] = effects(base + "[wind]\nfeedback = false\ndrag = \"durst\"\n");
  EXPECT_EQ(nofb, (std::vector<std::string>{"gravity", "contacts", "walls", "drag_durst",
                                            "wind_profile"}));
  auto [exposed, fluid_exposed] = effects(base + "[wind]\nexposure = true\nlift = 0.425\n");
  EXPECT_EQ(exposed, (std::vector<std::string>{"gravity", "contacts", "walls", "drag_cheng", "lift",
                                               "exposure", "wind_feedback", "wind_profile"}));
  auto [nodrag, fluid_nodrag] = effects(base + "[wind]\ndrag = \"none\"\n");
  EXPECT_FALSE(fluid_nodrag);
  EXPECT_EQ(nodrag, (std::vector<std::string>{"gravity", "contacts", "walls", "wind_profile"}));
}

TEST(Fluid, HalfExposedRestingGrainFeelsHalfTheLawAtItsCapsMeanWind) {
  // The grain of DragIsExactlyZeroAtZeroRelativeVelocity: at rest on the wall, so h0 is its
  // centre and, without the option, the wind does not touch it. With it, the upper half of its
  // disc is in the wind: f = 1/2 of the drag and lift of the law, evaluated with the cap's mean
  // wind and shear (exposure_of, checked against the profile in test_exposure.cpp).
  for (const char* law : {"cheng", "durst"}) {
    SCOPED_TRACE(law);
    Scene sc = one_grain_scene(
        0.49, 0.0, 0.0, std::string("lift = 0.425\nexposure = true\ndrag = \"") + law + "\"");
    Model m = resolve_model(sc);
    World w(m, make_bed(sc, m, ""));
    const Grains& g = w.grains();
    const std::size_t i = g.size() - 1;
    ASSERT_EQ(w.h0(), g.y[i]);
    Exposure e;
    ASSERT_TRUE(exposure_of(g.y[i], 0.5 * g.d[i], *w.wind(), e));
    ASSERT_EQ(e.fraction, 0.5);
    ASSERT_GT(e.u, 1.0);  // m/s: about 1.8 u*/kappa for a half disc at y0 = D/30

    // The law itself (drag.h): a_d = -(3 rho_a / (4 rho_s d)) C_d|v_r| v_r with v_r = (-u_eff, 0),
    // and a_l = (3 rho_a c_l / (2 rho_s)) C_d|v_r| u'_eff (u_eff - v_x)/|v_r|, where the last
    // factor is 1 for a grain at rest.
    const double cdv = drag_cd_v(sc.wind.drag, m.rho_a, m.mu, m.d_mean, e.u);
    const double drag = 0.5 * (3 * m.rho_a / (4 * m.rho_s * g.d[i])) * cdv * e.u;
    const double lift = 0.5 * (3 * m.rho_a * 0.425 / (2 * m.rho_s)) * cdv * e.dudy;

    const FluidAccel a = w.fluid()->accel(g, *w.wind(), i);
    EXPECT_DOUBLE_EQ(a.drag_x, drag);
    EXPECT_EQ(a.drag_y, 0.0);
    EXPECT_DOUBLE_EQ(a.lift_y, lift);
    // The step's own pass (forces only, fluid alone) gives the same.
    w.forces_only(false, false, false, true);
    EXPECT_DOUBLE_EQ(g.ax[i], drag);
    EXPECT_DOUBLE_EQ(g.ay[i], lift);
  }
}

TEST(Fluid, ExposedCapIsIntegratedByTheStepAndTalliedAtItsCentroid) {
  // At rest on the wall at its equilibrium overlap g/k (so that it stays put vertically), no lift.
  const double D = 200e-6;
  Scene sc = parse_scene(
      "[grains]\ncount = 0\n[trigger]\ncount = 0\n[wind]\nshields = 0.1\nexposure = true\n"
      "[[grain]]\nx = 0.01\ny = 1e-4\n",
      "one.toml");
  Model m = resolve_model(sc);
  Grains bed = make_bed(sc, m, "");
  bed.y.back() = 0.5 * D - m.gravity / m.bottom.k;
  World w(m, std::move(bed));
  const Grains& g = w.grains();
  const std::size_t i = g.size() - 1;
  ASSERT_EQ(w.h0(), g.y[i]);
  const double drag = w.fluid()->accel(g, *w.wind(), i).drag_x;
  ASSERT_GT(drag, 0.0);
  Exposure e;
  ASSERT_TRUE(exposure_of(g.y[i], 0.5 * D, *w.wind(), e));

  w.step();
  EXPECT_NEAR(g.vx[i], m.dt * drag, 1e-4 * m.dt * drag);  // the exponential step: h ~ 1e-5
  for (int n = 1; n < w.wind_interval(); ++n) w.step();   // to the first rebuild of the profile

  // Cell k spans [k, k + 1) x 0.25 D: the centre (just below D/2) is in cell 1, the half disc's
  // centroid (D/2 + 4 r/(3 pi) = 0.71 D) in cell 2. Node k holds the stress of cells k and above.
  const WindProfile& wind = *w.wind();
  ASSERT_EQ(static_cast<int>(e.centroid / wind.grid()), 2);
  const double alpha = -std::expm1(-w.wind_interval() * m.dt / sc.wind.relaxation);
  const double tau = alpha * g.m[i] * drag / m.area;  // Pa, the drag relaxed for one rebuild
  EXPECT_NEAR(wind.stress_at_node(2), tau, 1e-3 * tau);
  EXPECT_EQ(wind.stress_at_node(1), wind.stress_at_node(2));
  EXPECT_EQ(wind.stress_at_node(3), 0.0) << "tallied above the cap";
}
