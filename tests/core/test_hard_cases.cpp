// Hard cases: scenes at the edges of the model where a simulation goes bad if anything is off —
// fine dust whose drag relaxes faster than the time step, very strong and no wind, grains created
// overlapping, wide polydispersity, grains exactly at the bed height and at zero relative
// velocity, fast grains across the periodic boundary and into the top wall, a large bed, a long
// undamped run, a saturated and a suddenly loaded wind feedback, and the literal flat floor.
//
// Every case runs to its end with finite positions and velocities, every grain inside the domain
// (World::check() passes at every check point and at the end; whole runs end with status "ok"),
// speeds below a bound that follows from the case (kinetic energy bounded), and the right answer
// where one is known. Sizes are reduced so that the suite takes well under two minutes on one
// core; the full-size versions (20 000 grains, long runs) belong to the study command.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "core/bed.h"
#include "core/contacts.h"
#include "core/drag.h"
#include "core/fluid.h"
#include "core/model.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/world.h"
#include "scratch.h"
#include "undamped_gas.h"

namespace saltation {
namespace {

namespace fs = std::filesystem;
using saltation::testing::fresh_dir;
using saltation::testing::read_text;

constexpr double kD = 200e-6;  // m, the default grains.d_mean
const std::string kScenes = std::string(SALTATION_SOURCE_DIR) + "/assets/scenes";

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

std::string grain_toml(double x, double y, double vx, double vy, double d = 0, bool fixed = false) {
  std::string s = "[[grain]]\nx = " + num(x) + "\ny = " + num(y) + "\nvx = " + num(vx) +
                  "\nvy = " + num(vy) + "\n";
  if (d > 0) s += "d = " + num(d) + "\n";
  if (fixed) s += "fixed = true\n";
  return s;
}

struct Built {
  Scene scene;
  Model model;
  std::unique_ptr<World> world;
};

Built build(const Scene& scene, bool triggers = true) {
  Built b;
  b.scene = scene;
  b.model = resolve_model(b.scene);
  b.world = std::make_unique<World>(b.model, make_bed(b.scene, b.model, ""));
  if (triggers) b.world->release_triggers(b.scene.trigger);
  return b;
}
Built build(const std::string& toml, const std::vector<std::string>& sets = {},
            bool triggers = true) {
  return build(parse_scene(toml, "hard.toml", sets), triggers);
}

double max_speed(const World& w) {
  const Grains& g = w.grains();
  double v = 0;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) v = std::max(v, std::hypot(g.vx[i], g.vy[i]));
  return v;
}

bool all_finite(const World& w) {
  const Grains& g = w.grains();
  for (std::size_t i = 0; i < g.size(); ++i) {
    for (double v : {g.x[i], g.y[i], g.vx[i], g.vy[i], g.ax[i], g.ay[i]})
      if (!std::isfinite(v)) return false;
  }
  return true;
}

struct Course {
  bool ok = true;        // no NumericalError, every check passed
  std::string error;     // the guard's message otherwise
  double max_speed = 0;  // m/s, over the check points
  double max_ke = 0;     // J
};

// Steps the world to t_end, calling World::check() (which throws NumericalError on a non-finite
// or escaped grain) and measuring the speeds every `every` steps and at the end.
Course run_checked(World& w, double t_end, long every = 50) {
  Course c;
  try {
    while (w.time() < t_end) {
      for (long n = 0; n < every && w.time() < t_end; ++n) w.step();
      w.check();
      c.max_speed = std::max(c.max_speed, max_speed(w));
      c.max_ke = std::max(c.max_ke, w.kinetic_energy());
    }
    w.check();
  } catch (const NumericalError& e) {
    c.ok = false;
    c.error = e.what();
  }
  return c;
}

// The end state every case must reach: finite, inside, below a speed bound.
void expect_sound(const World& w, const Course& c, double v_bound) {
  EXPECT_TRUE(c.ok) << c.error;
  EXPECT_TRUE(all_finite(w));
  EXPECT_NO_THROW(w.check());
  EXPECT_LE(c.max_speed, v_bound) << "kinetic energy not bounded (max KE " << c.max_ke << " J)";
  const Grains& g = w.grains();
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    ASSERT_GE(g.x[i], 0.0) << "grain " << i;
    ASSERT_LT(g.x[i], w.model().width) << "grain " << i;
  }
}

// The log wind at the top wall (m/s): more than any grain can get from the wind.
double u_top(const Model& m) {
  return m.u_star / m.kappa * std::log1p(m.height / m.y0);
}

// A whole run (bed, triggers, recorder, checks at every output time) into a temporary folder.
struct WholeRun {
  nlohmann::json summary;
  double max_speed_end = 0;  // m/s, over the mobile grains at the end
  double max_ke = 0;         // J, largest kinetic energy of the time series
  double ke_bound = 0;       // J, every mobile grain at the log wind speed of the top wall
};

WholeRun whole_run(const Scene& scene, const std::string& name) {
  const fs::path out = fresh_dir(name);
  saltation::Run run(scene, RunOptions{""});
  WholeRun r;
  r.summary = run.execute(out.string());
  EXPECT_FALSE(run.failed()) << r.summary.value("error", "");
  EXPECT_TRUE(all_finite(run.world()));
  EXPECT_NO_THROW(run.world().check());
  r.max_speed_end = max_speed(run.world());
  for (const Sample& x : run.recorder().samples()) r.max_ke = std::max(r.max_ke, x.kinetic_energy);
  const Grains& g = run.world().grains();
  const double u = u_top(run.model());
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) r.ke_bound += 0.5 * g.m[i] * u * u;
  fs::remove_all(out);
  return r;
}

// ---- Fine dust: the drag relaxes faster than the step -------------------------------------------

// A lone 20 um grain in still air (theta = 0) or in a log wind (theta > 0), no bed, tall box
// (assets/scenes/test_hard_dust.toml). The contact stiffness is so soft (k_hat 1e-3:
// 2/sqrt(2k) = 64 ms) that dt may be many times the drag relaxation time tau_p = 1/beta ~ 2.3 ms;
// the grain touches nothing.
Scene dust_scene(double dt, double shields, const std::string& integrator = "exponential") {
  return load_scene(
      kScenes + "/test_hard_dust.toml",
      {"run.dt=" + num(dt), "wind.shields=" + num(shields), "wind.drag_integrator=" + integrator});
}

TEST(HardCase, FineDustFallsAtItsTerminalSpeedForAnyStep) {
  const double g0 = 9.81, d = 20e-6;
  // dt = 1e-6 (beta dt < 1e-3) takes the series branch of the exponential step, the others the
  // exponential itself.
  for (double dt : {1e-6, 1e-4, 1e-3, 2.5e-3, 1e-2, 3e-2, 6e-2}) {
    SCOPED_TRACE("dt = " + num(dt));
    Built b = build(dust_scene(dt, 0.0), false);
    World& w = *b.world;
    const Model& m = b.model;
    ASSERT_LT(dt, m.dt_limit);
    const double v_t = terminal_speed(DragLaw::kCheng, m.rho_a, m.mu, m.d_mean, m.rho_s, d, g0);
    const double beta = g0 / v_t;  // at the terminal speed, beta(v_t) v_t = g
    std::printf("dust, dt = %.1e s: beta dt = %.3g at the terminal speed %.5f m/s\n", dt, beta * dt,
                v_t);
    // Steady once the speed changes by less than 1e-12 relative over a step (at most 2 s; with
    // beta dt < 1e-3 a step changes it by less than that only very near the end: 1e-14 then).
    double prev = -1;
    long steady_steps = 0;
    while (w.time() < 2.0 && steady_steps < 5) {
      w.step();
      const double v = -w.grains().vy[0];
      steady_steps = std::abs(v - prev) <= (dt < 1e-5 ? 1e-14 : 1e-12) * v ? steady_steps + 1 : 0;
      prev = v;
    }
    EXPECT_NO_THROW(w.check());
    EXPECT_GE(steady_steps, 5) << "not steady at t = " << w.time() << " s: v = " << prev;
    EXPECT_NEAR(-w.grains().vy[0] / v_t, 1.0, 1e-9);
    EXPECT_EQ(w.grains().vx[0], 0.0);
    EXPECT_LT(w.time(), 2.0) << "steady well before the time limit";
  }
}

TEST(HardCase, FineDustFromRestApproachesTerminalSpeedMonotonicallyAtLargeSteps) {
  // dt = 4 tau_p: the explicit drag's amplification would be |1 - h + h^2/2| ~ 5 per step.
  Built b = build(dust_scene(1e-2, 0.0), false);
  World& w = *b.world;
  const Model& m = b.model;
  const double v_t = terminal_speed(DragLaw::kCheng, m.rho_a, m.mu, m.d_mean, m.rho_s, 20e-6, 9.81);
  double prev = 0;
  for (int n = 0; n < 50; ++n) {
    w.step();
    const double v = -w.grains().vy[0];
    EXPECT_GE(v, prev) << "step " << n + 1;
    EXPECT_LE(v, v_t * (1 + 1e-12)) << "step " << n + 1;
    prev = v;
  }
  EXPECT_NEAR(prev / v_t, 1.0, 1e-9);
}

TEST(HardCase, ExplicitDragBlowsUpForDustAtLargeStepsAndTheGuardSaysWhere) {
  // The defect the exponential integrator fixes, kept switchable for comparison: the explicit
  // drag at dt = 4 tau_p diverges, and the guard stops it at a step boundary, naming the grain.
  Built b = build(dust_scene(1e-2, 0.0, "explicit"), false);
  World& w = *b.world;
  ASSERT_FALSE(w.fluid()->exponential());
  const Course c = run_checked(w, 1.0, 1);
  ASSERT_FALSE(c.ok) << "the explicit drag survived dt = 4 tau_p";
  EXPECT_NE(c.error.find("grain 0"), std::string::npos) << c.error;
  EXPECT_NE(c.error.find("step"), std::string::npos) << c.error;
  std::printf("explicit drag, dust at dt = 1e-2 s: %s\n", c.error.c_str());
  // And at a small step (beta dt = 0.04) the explicit drag is fine, and after 200 steps (8 tau_p)
  // both agree to within (beta dt)^2 of the speed.
  Built e = build(dust_scene(1e-4, 0.0, "explicit"), false);
  Built x = build(dust_scene(1e-4, 0.0), false);
  for (int n = 0; n < 200; ++n) {
    e.world->step();
    x.world->step();
  }
  const double ve = e.world->grains().vy[0], vx = x.world->grains().vy[0];
  EXPECT_NEAR(ve / vx, 1.0, 0.04 * 0.04);
}

TEST(HardCase, FineDustInStrongWindTakesTheWindSpeedForAnyStep) {
  // theta = 0.5 for 20 um dust: u* = 0.47 m/s, the wind at the grain ~13 m/s: released at rest,
  // beta dt is ~2 to ~70 over these steps. Horizontally the grain must end at the local wind
  // speed, vertically at the still-air terminal speed (no lift; once the grain moves with the
  // wind the relative velocity is vertical).
  for (double dt : {1e-3, 1e-2, 4e-2}) {
    SCOPED_TRACE("dt = " + num(dt));
    Built b = build(dust_scene(dt, 0.5), false);
    World& w = *b.world;
    const Course c = run_checked(w, 0.5, 1);
    expect_sound(w, c, u_top(w.model()));
    const Grains& g = w.grains();
    const double u = w.wind()->u(g.y[0]);
    EXPECT_NEAR(g.vx[0] / u, 1.0, 1e-3) << "vx " << g.vx[0] << " u " << u;
    const Model& m = w.model();
    const double v_t =
        terminal_speed(DragLaw::kCheng, m.rho_a, m.mu, m.d_mean, m.rho_s, g.d[0], m.gravity);
    // At dt = 40 ms the grain falls ~1 mm per step, through ~0.06 m/s of wind shear: the predicted
    // relative velocity has that much horizontally, which raises beta by ~1% (Cheng, Re ~ 0.1).
    // A resolution error of the step, not an instability.
    EXPECT_NEAR(-g.vy[0] / v_t, 1.0, dt < 0.02 ? 2e-3 : 2e-2);
  }
}

TEST(HardCase, SandResultsMatchTheExplicitDragToOrderBetaDt) {
  // 200 um sand at the default dt: beta dt ~ 1e-5. A grain released at rest 20 D up in the wind
  // at theta = 0.1 (relative speed ~4 m/s, beta up to ~30/s) for 30 000 steps, with each
  // integrator: velocities and displacements agree to within a few beta dt, relative. (Without
  // wind nothing can differ: no fluid pass is built.)
  const std::string toml =
      "[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\nfloor = \"flat\"\n"
      "[trigger]\ncount = 0\n[wind]\nshields = 0.1\nfeedback = false\n" +
      grain_toml(20 * kD, 20 * kD, 0, 0);
  Built x = build(toml, {"wind.drag_integrator=explicit"});
  Built e = build(toml);
  ASSERT_TRUE(e.world->fluid()->exponential());
  double beta_dt = 0, path = 0;
  for (int n = 0; n < 30000; ++n) {
    x.world->step();
    e.world->step();
    path += std::hypot(x.world->grains().vx[0], x.world->grains().vy[0]) * x.model.dt;
    const FluidAccel a = x.world->fluid()->accel(x.world->grains(), *x.world->wind(), 0);
    const double rv =
        std::hypot(x.world->grains().vx[0] - x.world->wind()->u(x.world->grains().y[0]),
                   x.world->grains().vy[0]);
    if (rv > 0) beta_dt = std::max(beta_dt, std::hypot(a.drag_x, a.drag_y) / rv * x.model.dt);
  }
  const Grains& gx = x.world->grains();
  const Grains& ge = e.world->grains();
  const double dv = std::hypot(ge.vx[0] - gx.vx[0], ge.vy[0] - gx.vy[0]);
  const double v = std::hypot(gx.vx[0], gx.vy[0]);
  const double dx = std::hypot(periodic_dx(ge.x[0] - gx.x[0], x.model.width), ge.y[0] - gx.y[0]);
  std::printf(
      "sand, 30000 steps in wind: max beta dt %.1e, |v_exp - v_explicit| / |v| = %.1e, "
      "|x_exp - x_explicit| / path = %.1e\n",
      beta_dt, dv / v, dx / path);
  EXPECT_LT(beta_dt, 1e-4);
  EXPECT_GT(v, 1.0);
  EXPECT_LT(dv / v, 10 * beta_dt);
  EXPECT_LT(dx / path, 10 * beta_dt);
}

// ---- Wind from none to very strong --------------------------------------------------------------

std::string small_bed() {
  return "[run]\noutput_interval = 0.005\nseed = 7\n[domain]\nwidth = 40\nheight = 40\n"
         "[grains]\ncount = 120\n[trigger]\ncount = 4\nheight_min = 5\nheight_max = 15\n";
}

TEST(HardCase, VeryStrongWindOnASmallBedStaysBoundedAndInside) {
  for (double theta : {1.0, 2.0}) {
    SCOPED_TRACE("theta = " + num(theta));
    Scene sc = parse_scene(small_bed() + "[wind]\nshields = " + num(theta) + "\nlift = 0.425\n",
                           "strong.toml", {"run.duration=0.1", "domain.height=75"});
    const WholeRun r = whole_run(sc, "strong");
    EXPECT_EQ(r.summary["status"], "ok");
    // The log wind at the top wall bounds what the wind can give a grain.
    const Model m = resolve_model(sc);
    EXPECT_LT(r.max_speed_end, u_top(m));
    EXPECT_LT(r.max_ke, r.ke_bound);
    std::printf(
        "theta = %.0f: u* = %.2f m/s, u(top) <= %.1f m/s, max speed at the end %.2f m/s, "
        "max KE %.2e J (bound %.2e J)\n",
        theta, m.u_star, u_top(m), r.max_speed_end, r.max_ke, r.ke_bound);
  }
}

TEST(HardCase, NoWindWithDragOnNothingMoves) {
  // theta = 0 with drag, lift and feedback built: u = 0 everywhere, so the air only damps. The
  // settled bed keeps the residual creep its settling stopped at (speeds below 1% of the resting
  // speed), and nothing else moves.
  Built b = build(small_bed() + "[wind]\nshields = 0\nlift = 0.425\n", {}, /*triggers=*/false);
  World& w = *b.world;
  ASSERT_NE(w.fluid(), nullptr);
  const Grains start = w.grains();
  const Course c = run_checked(w, 0.1, 500);
  expect_sound(w, c, 0.01 * b.model.rest_speed);
  EXPECT_LT(max_speed(w), 1e-5);
  const Grains& g = w.grains();
  double moved = 0;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i)
    moved = std::max(
        moved, std::hypot(periodic_dx(g.x[i] - start.x[i], b.model.width), g.y[i] - start.y[i]));
  EXPECT_LT(moved, 1e-4 * b.model.d_mean);
  EXPECT_EQ(w.airborne(), 0);
  EXPECT_LT(std::abs(w.flux()) / b.model.q_unit, 1e-7);
  for (double y = 0; y <= b.model.height; y += 0.1 * b.model.d_mean) ASSERT_EQ(w.wind()->u(y), 0.0);
}

// ---- Grains created overlapping -----------------------------------------------------------------

TEST(HardCase, GrainsCreatedOverlappingSeparateWithoutExploding) {
  // Pairs overlapping by 30, 40 and 50% of D (side by side, on top of each other, diagonal; equal
  // and unequal sizes), and one grain pressed 40% into the bottom wall. Each pair's relative motion
  // obeys xi'' = -2k xi - 2 gamma xi' whatever the masses, so the pair separates within one
  // contact time with a relative speed below the undamped sqrt(2k) xi0, each grain with half of
  // it; later impacts cannot raise the largest speed (the per-mass law exchanges velocities like
  // equal masses), only gravity adds g t.
  const double D = kD;
  std::string grains;
  struct Pair {
    double x, y, dx, dy, d1, d2;
  };
  const std::vector<Pair> pairs = {
      {5 * D, 20 * D, 0.7 * D, 0, D, D},   // 30%, side by side
      {12 * D, 20 * D, 0, 0.6 * D, D, D},  // 40%, stacked
      {20 * D, 20 * D, 0.5 * D / std::sqrt(2.0), 0.5 * D / std::sqrt(2.0), D, D},  // 50%, diagonal
      {28 * D, 20 * D, 0.5 * (0.6 + 1.4) * D * 0.6, 0, 0.6 * D, 1.4 * D},  // 40% of the mean
      {35 * D, 30 * D, 0, 0.5 * D, D, D},                                  // 50%, stacked
  };
  double xi0 = 0;
  for (const Pair& p : pairs) {
    grains += grain_toml(p.x, p.y, 0, 0, p.d1) + grain_toml(p.x + p.dx, p.y + p.dy, 0, 0, p.d2);
    xi0 = std::max(xi0, 0.5 * (p.d1 + p.d2) - std::hypot(p.dx, p.dy));
  }
  grains += grain_toml(35 * D, 0.1 * D, 0, 0, D);  // 40% into the bottom wall
  Built b = build(
      "[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\nfloor = \"flat\"\n"
      "[trigger]\ncount = 0\n" +
      grains);
  World& w = *b.world;
  const Model& m = b.model;
  ASSERT_NEAR(xi0, 0.5 * D, 1e-12);
  // Every pair is apart after two contact times.
  while (w.time() < 2 * m.t_contact) w.step();
  const Grains& g = w.grains();
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    const std::size_t i = 2 * k, j = i + 1;
    const double r = std::hypot(periodic_dx(g.x[j] - g.x[i], m.width), g.y[j] - g.y[i]);
    EXPECT_GE(r, 0.5 * (g.d[i] + g.d[j])) << "pair " << k << " still overlaps";
  }
  EXPECT_GE(g.y.back(), 0.5 * g.d.back()) << "the grain in the wall is out";
  const double t_end = 0.02;
  const Course c = run_checked(w, t_end, 10);
  const double v_wall = std::sqrt(m.bottom.k) * 0.4 * D;  // undamped bound at the wall
  const double bound = std::max(0.5 * std::sqrt(2 * m.grain.k) * xi0, v_wall) + m.gravity * t_end;
  std::printf("overlapping start: max speed %.3f m/s, bound %.3f m/s\n", c.max_speed, bound);
  expect_sound(w, c, bound);
}

// ---- Wide polydispersity ------------------------------------------------------------------------

TEST(HardCase, WidePolydispersityBedSettlesAndSaltatesStably) {
  Scene sc = parse_scene(small_bed() + "[wind]\nshields = 0.1\nlift = 0.425\n", "poly.toml",
                         {"grains.d_sigma=0.4", "grains.count=150", "run.duration=0.1"});
  const Model m = resolve_model(sc);
  const Grains bed = make_bed(sc, m, "");
  const auto [lo, hi] = std::minmax_element(bed.d.begin(), bed.d.end());
  EXPECT_GE(*lo, 0.5 * m.d_mean * (1 - 1e-12));
  EXPECT_LE(*hi, 1.5 * m.d_mean * (1 + 1e-12));
  EXPECT_LT(*lo, 0.6 * m.d_mean) << "sigma 0.4 reaches the truncation at 0.5 D";
  EXPECT_GT(*hi, 1.4 * m.d_mean) << "sigma 0.4 reaches the truncation at 1.5 D";
  const WholeRun r = whole_run(sc, "poly");
  EXPECT_EQ(r.summary["status"], "ok");
  EXPECT_LT(r.max_speed_end, u_top(m));
  EXPECT_LT(r.max_ke, r.ke_bound);
}

// ---- At the bed height, just below it, and at zero relative velocity ----------------------------

TEST(HardCase, GrainsAtAndJustBelowTheBedHeightAndAtZeroRelativeVelocityStayFinite) {
  // A sparse frozen floor (centres at 0.5 D, x < 10 D) makes h0 = 0.5 D exactly. Free grains:
  // one exactly at h0, one an ulp below, one an ulp above, one moving below h0, and one 10 D
  // up moving exactly with the wind. Lift on (it divides by |v_r|), feedback on.
  const double D = kD, h0 = 0.5 * D;
  std::string floor;
  for (int k = 0; k < 10; ++k) floor += grain_toml((k + 0.5) * D, h0, 0, 0, D, true);
  const std::string free =
      grain_toml(15 * D, h0, 0, 0) + grain_toml(20 * D, std::nextafter(h0, 0.0), 0, 0) +
      grain_toml(25 * D, std::nextafter(h0, 1.0), 0, 0) +
      grain_toml(30 * D, std::nextafter(h0, 0.0), 1.0, 0) + grain_toml(35 * D, h0 + 10 * D, 0, 0);
  Built b = build(
      "[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\nfloor = \"flat\"\n"
      "[trigger]\ncount = 0\n[wind]\nshields = 0.1\nlift = 0.425\n" +
      floor + free);
  World& w = *b.world;
  ASSERT_EQ(w.h0(), h0);
  const std::size_t first = w.grains().n_fixed, with_wind = first + 4;
  Grains& g = w.grains_mutable();
  g.vx[with_wind] = w.wind()->u(g.y[with_wind]);
  w.forces_only(true, true, true, true);
  const WindProfile& wind = *w.wind();
  EXPECT_EQ(wind.u(h0), 0.0);
  EXPECT_EQ(wind.dudy(h0), 0.0);
  EXPECT_TRUE(std::isfinite(wind.dudy(std::nextafter(h0, 1.0))));
  for (std::size_t i = first; i < g.size(); ++i) {
    const FluidAccel a = w.fluid()->accel(g, wind, i);
    EXPECT_TRUE(std::isfinite(a.drag_x) && std::isfinite(a.drag_y) && std::isfinite(a.lift_y)) << i;
  }
  for (std::size_t i : {first, first + 1, with_wind}) {  // zero relative velocity: no fluid force
    const FluidAccel a = w.fluid()->accel(g, wind, i);
    EXPECT_EQ(a.drag_x, 0.0) << i;
    EXPECT_EQ(a.drag_y, 0.0) << i;
    EXPECT_EQ(a.lift_y, 0.0) << i;
  }
  EXPECT_LT(w.fluid()->accel(g, wind, first + 3).drag_x, 0.0);  // still air below h0 brakes it
  // An ulp above h0 the lift is not small: C_d ~ 1/|v_r| in the Stokes limit, so C_d (u - v_x)
  // stays O(1) as v_r -> 0, times the shear u*/(kappa y0) at the bed. Finite, and bounded by that.
  const double lift_up = w.fluid()->accel(g, wind, first + 2).lift_y;
  const double stokes = 3 * b.model.rho_a * 0.425 / (2 * b.model.rho_s) *
                        drag_cd_v(DragLaw::kCheng, b.model.rho_a, b.model.mu, b.model.d_mean, 0.0) *
                        wind.dudy(std::nextafter(h0, 1.0));
  EXPECT_TRUE(std::isfinite(lift_up));
  EXPECT_LE(std::abs(lift_up), stokes * (1 + 1e-9));
  std::printf("lift on a grain at rest an ulp above h0: %.1f m/s^2 (%.1f g); at h0 exactly: %g\n",
              lift_up, lift_up / b.model.gravity, w.fluid()->accel(g, wind, first).lift_y);
  const Course c = run_checked(w, 0.02, 1);
  expect_sound(w, c, u_top(b.model));
}

TEST(HardCase, TopGrainOfARestingBedSitsExactlyAtTheBedHeightAndStrongWindLeavesTheBedAtRest) {
  // physics.md: with no trigger, no lift and no perturbation a settled bed stays at rest, however
  // strong the wind: the highest resting centre is h0 itself, where u = 0. (With lift it does not:
  // see GrainsAtAndJustBelowTheBedHeight... for the lift an ulp above h0.)
  for (double theta : {0.3, 1.0}) {
    SCOPED_TRACE("theta = " + num(theta));
    Built b = build(small_bed() + "[wind]\nshields = " + num(theta) + "\n", {}, /*triggers=*/false);
    World& w = *b.world;
    const Grains& g = w.grains();
    std::size_t top = g.n_fixed;
    for (std::size_t i = g.n_fixed; i < g.size(); ++i)
      if (g.y[i] > g.y[top]) top = i;
    ASSERT_EQ(g.y[top], w.h0());
    const FluidAccel a = w.fluid()->accel(g, *w.wind(), top);
    EXPECT_EQ(a.drag_x, 0.0);
    EXPECT_EQ(a.drag_y, 0.0);
    const Course c = run_checked(w, 0.05, 200);
    expect_sound(w, c, 0.01 * b.model.rest_speed);
    EXPECT_LT(max_speed(w), 1e-5);
  }
}

// ---- Periodic boundary and top wall -------------------------------------------------------------

TEST(HardCase, FastGrainCrossesThePeriodicBoundaryManyTimes) {
  // 20 m/s in a 40 D (8 mm) box, no gravity, no wind: 250 crossings in 0.1 s. Plus a grain at
  // x = 0 drifting left by less than half an ulp of L_x per step (x + L_x rounds to L_x itself).
  const double D = kD;
  Built b = build(
      "[run]\ngravity = 0\nskin = 2\n[domain]\nwidth = 40\nheight = 40\n"
      "[grains]\ncount = 0\nfloor = \"flat\"\n[trigger]\ncount = 0\n" +
      grain_toml(10 * D, 20 * D, 20.0, 0) + grain_toml(0.0, 30 * D, -1e-16, 0));
  World& w = *b.world;
  const double L = b.model.width, x0 = w.grains().x[0];
  long crossings = 0;
  double prev = x0;
  for (long n = 0; n < 60000; ++n) {
    w.step();
    const Grains& g = w.grains();
    ASSERT_GE(g.x[0], 0.0) << "step " << n + 1;
    ASSERT_LT(g.x[0], L) << "step " << n + 1;
    ASSERT_GE(g.x[1], 0.0) << "step " << n + 1;
    ASSERT_LT(g.x[1], L) << "step " << n + 1 << ": x = " << g.x[1];
    crossings += g.x[0] < prev;
    prev = g.x[0];
  }
  EXPECT_NO_THROW(w.check());
  const Grains& g = w.grains();
  EXPECT_EQ(g.vx[0], 20.0) << "momentum along x exactly conserved";
  EXPECT_EQ(g.vy[0], 0.0);
  EXPECT_EQ(g.y[0], 20 * D);
  EXPECT_GE(crossings, 249);
  const double expected = std::fmod(x0 + 20.0 * b.model.dt * static_cast<double>(w.steps()), L);
  EXPECT_NEAR(periodic_dx(g.x[0] - expected, L), 0.0, 1e-12);
}

TEST(HardCase, CollidingEqualGrainsAcrossThePeriodicBoundaryConserveMomentum) {
  // Six equal grains on one line (no gravity, no wind, no walls in reach), colliding with each
  // other across x = 0 for 0.05 s: the per-mass law is symmetric for equal masses.
  const double D = kD;
  std::string grains;
  const double vx[] = {3.0, -2.0, 1.5, -0.5, 2.5, -3.5};
  for (int k = 0; k < 6; ++k) grains += grain_toml((1 + 6.5 * k) * D, 20 * D, vx[k], 0);
  Built b = build(
      "[run]\ngravity = 0\n[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\n"
      "floor = \"flat\"\nd_sigma = 0\n[trigger]\ncount = 0\n" +
      grains);
  World& w = *b.world;
  auto momentum = [&] {
    double p = 0;
    for (std::size_t i = 0; i < w.grains().size(); ++i) p += w.grains().m[i] * w.grains().vx[i];
    return p;
  };
  const double p0 = momentum(), scale = w.grains().m[0] * 3.5;
  long touching_steps = 0;
  while (w.time() < 0.05) {
    w.step();
    touching_steps += contact_energy(b.model, w.neighbors(), w.grains()) > 0;
    for (double x : w.grains().x) ASSERT_TRUE(x >= 0 && x < b.model.width);
  }
  EXPECT_GT(touching_steps, 100) << "the grains must collide";
  EXPECT_NEAR(momentum(), p0, 1e-12 * scale);
  for (double y : w.grains().y) EXPECT_EQ(y, 20 * D);
  EXPECT_NO_THROW(w.check());
}

TEST(HardCase, GrainsThrownAtTheTopWallAreReflectedAndStayInside) {
  // Straight up at 2 to 15 m/s in a 40 D box under gravity. The top wall is the particle law
  // against a fixed grain (xi'' = -k xi - gamma xi'): the peak overlap is below v/sqrt(k)
  // (1.1 D at 15 m/s for k_hat 1e5: deep, but the spring stops it). Faster than 18.8 m/s the
  // spring would let the grain sink past its diameter, and the hard wall of the next test takes
  // over: none of these grains gets there.
  const double D = kD;
  const double speeds[] = {2.0, 5.0, 10.0, 15.0};
  std::string grains;
  for (int k = 0; k < 4; ++k) grains += grain_toml((5 + 10 * k) * D, 5 * D, 0, speeds[k]);
  Built b = build(
      "[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\nfloor = \"flat\"\n"
      "[trigger]\ncount = 0\n" +
      grains);
  World& w = *b.world;
  const Model& m = b.model;
  std::vector<double> peak(4, -1.0);
  std::vector<bool> down(4, false);
  Course c;
  try {
    while (w.time() < 0.03) {
      w.step();
      const Grains& g = w.grains();
      for (int k = 0; k < 4; ++k) {
        peak[k] = std::max(peak[k], g.y[k] + 0.5 * g.d[k] - m.height);
        if (peak[k] > 0 && g.vy[k] < 0) down[k] = true;
      }
      if (w.steps() % 100 == 0) w.check();
    }
    w.check();
  } catch (const NumericalError& e) {
    c.ok = false;
    c.error = e.what();
  }
  c.max_speed = max_speed(w);
  for (int k = 0; k < 4; ++k) {
    SCOPED_TRACE("vy = " + num(speeds[k]));
    EXPECT_GT(peak[k], 0.0) << "reached the top wall";
    EXPECT_LT(peak[k], speeds[k] / std::sqrt(m.top.k)) << "peak overlap bound";
    EXPECT_TRUE(down[k]) << "reflected";
    EXPECT_LT(w.grains().y[k], m.height);
  }
  EXPECT_EQ(w.wall_rescues(), 0) << "all on the spring";
  expect_sound(w, c, 20.0 + m.gravity * 0.03);
}

// The restitution of a wall from the paper's ratio gamma / sqrt(k) (supplement: 0.3 / sqrt(0.5)
// for the top wall, which takes the grain gamma, and 0.8 / sqrt(0.5) for the bottom one): for
// xi'' = -k xi - gamma xi', e = exp(-(gamma/2) t_c) with t_c = pi / sqrt(k - gamma^2/4).
double wall_restitution(double ratio) {
  return std::exp(-0.5 * ratio * M_PI / std::sqrt(1.0 - 0.25 * ratio * ratio));
}

TEST(HardCase, GrainsTooFastForTheWallSpringBounceOffAHardWallWithItsRestitution) {
  // One grain (d = D_mean, no gravity, no wind) shot at 30 and 100 m/s at the lid and at the
  // bottom wall of a 40 x 40 D box. The wall's spring stops a D_mean grain within its diameter
  // only below 18.8 m/s (lid) and 27.2 m/s (bottom) at k_hat 1e5; these would sink 1.1 to 5.3 D
  // into it (and at 100 m/s cover 0.83 D per step); past 1.5 D (the lid at both speeds, the
  // bottom wall at 100 m/s) the guard ended the run ("left the domain through the top wall").
  // Now the impact is a hard-wall collision: the grain comes back at e v
  // at once. Its speed is exactly v until it touches (nothing acts on it), the rescue multiplies
  // it by -e and nothing acts on it afterwards either, so the only error is rounding.
  const double D = kD;
  const double e_top = wall_restitution(0.3 / std::sqrt(0.5));     // 0.5056
  const double e_bottom = wall_restitution(0.8 / std::sqrt(0.5));  // 0.1159
  for (const double v : {30.0, 100.0}) {
    for (const bool lid : {true, false}) {
      SCOPED_TRACE(std::string(lid ? "lid" : "bottom wall") + " at " + num(v) + " m/s");
      const double vy = lid ? v : -v;
      Built b = build(
          "[run]\ngravity = 0\n[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\n"
          "d_sigma = 0\nfloor = \"flat\"\n[trigger]\ncount = 0\n" +
          grain_toml(20 * D, 20 * D, 0, vy, D));
      World& w = *b.world;
      const Model& m = b.model;
      const double e = lid ? e_top : e_bottom;
      ASSERT_NEAR(lid ? m.restitution_top : m.restitution_bottom, e, 1e-12);
      // Would the spring have stopped it? Peak overlap v xi_max/v, beyond d for both speeds.
      ASSERT_GT(v * (lid ? m.peak_per_speed_top : m.peak_per_speed_bottom), D);
      const Grains& g = w.grains();
      long steps = 0;
      while (g.vy[0] * vy > 0 && steps < 1000) {
        w.step();
        ++steps;
        ASSERT_NO_THROW(w.check()) << "step " << steps;
      }
      ASSERT_LT(steps, 1000) << "never came back";
      EXPECT_EQ(w.wall_rescues(), 1);
      EXPECT_NEAR(g.vy[0], -e * vy, 1e-12 * v);
      EXPECT_EQ(g.vx[0], 0.0);
      EXPECT_NEAR(w.fastest_wall_rescue(), v, 1e-12 * v);
      // Inside and off the wall: the overlap it would have had, mirrored and times e.
      EXPECT_GE(g.y[0], 0.5 * D);
      EXPECT_LE(g.y[0], m.height - 0.5 * D);
      // On its way back, at constant speed, for 5 D, and still one rescue.
      for (int n = 0; n < 5 * D / (e * v * m.dt); ++n) w.step();
      EXPECT_NEAR(g.vy[0], -e * vy, 1e-12 * v);
      EXPECT_NO_THROW(w.check());
      EXPECT_EQ(w.wall_rescues(), 1);
      EXPECT_NE(w.wall_rescue_warning().find("1 wall impact was too fast"), std::string::npos)
          << w.wall_rescue_warning();
    }
  }
}

TEST(HardCase, AHardWallCollisionWithFullDampingAlsoTakesWhatTheDashpotTakesAlongTheWall) {
  // contact.damping = "full": over a spring contact of duration t_c the wall's dashpot multiplies
  // v_x by exp(-gamma t_c) = e^2. The hard wall does the same.
  const double D = kD;
  Built b = build(
      "[run]\ngravity = 0\n[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\n"
      "d_sigma = 0\nfloor = \"flat\"\n[trigger]\ncount = 0\n[contact]\ndamping = \"full\"\n" +
      grain_toml(20 * D, 20 * D, 3.0, 40.0, D));
  World& w = *b.world;
  const double e = b.model.restitution_top;
  while (w.grains().vy[0] > 0) w.step();
  EXPECT_EQ(w.wall_rescues(), 1);
  EXPECT_NEAR(w.grains().vy[0], -e * 40.0, 1e-12 * 40.0);
  EXPECT_NEAR(w.grains().vx[0], e * e * 3.0, 1e-12 * 3.0);
}

TEST(HardCase, AGrainHeldPastTheWallByAForceTheSpringCannotBearStopsTheRun) {
  // Gravity 10^7 times too strong (k_hat 1e5): resting on the floor a grain would sink g/k = 20 D
  // into it. The hard wall throws it back, gravity throws it in again at the next step: that is
  // no impact but an overload, and it ends the run naming grain and wall.
  const double D = kD;
  Built b = build(
      "[run]\ngravity = 1e8\n[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\n"
      "floor = \"flat\"\n[trigger]\ncount = 0\n" +
      grain_toml(20 * D, 20 * D, 0, 0, D));
  try {
    for (int n = 0; n < 1000; ++n) b.world->step();
    FAIL() << "the grain stayed in the wall without an error";
  } catch (const NumericalError& e) {
    EXPECT_EQ(e.grain, 0);
    EXPECT_NE(e.cause.find("bottom wall"), std::string::npos) << e.what();
    EXPECT_NE(e.cause.find("two steps in a row"), std::string::npos) << e.what();
  }
}

// ---- Guards -------------------------------------------------------------------------------------

TEST(HardCase, NonFiniteAccelerationIsCaughtAtTheNextStepNamingItsCause) {
  Built b = build(small_bed() + "[wind]\nshields = 0.1\n");
  World& w = *b.world;
  for (int n = 0; n < 10; ++n) w.step();
  const std::size_t i = w.grains().n_fixed + 5;
  w.grains_mutable().ay[i] = std::numeric_limits<double>::quiet_NaN();
  try {
    w.step();
    w.check();
    FAIL() << "a NaN acceleration went through a step unnoticed";
  } catch (const NumericalError& e) {
    EXPECT_EQ(e.grain, static_cast<long>(i));
    EXPECT_EQ(e.step, 11);
    EXPECT_NE(e.cause.find("acceleration"), std::string::npos) << e.what();
  }
}

TEST(HardCase, GrainMovingFurtherThanThePeriodicWidthInOneStepIsWrappedIntoTheBox) {
  // Three and a half box widths in one step (a lone grain: nothing else to hit): x must land in
  // [0, L_x) where the periodic image says, not L_x beyond it.
  Built b = build(
      "[run]\ngravity = 0\n[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\n"
      "floor = \"flat\"\n[trigger]\ncount = 0\n" +
      grain_toml(10 * kD, 20 * kD, 0, 0));
  World& w = *b.world;
  const double L = b.model.width;
  w.grains_mutable().vx[0] = 3.5 * L / b.model.dt;
  for (int n = 1; n <= 4; ++n) {
    w.step();
    const double x = w.grains().x[0];
    ASSERT_TRUE(x >= 0 && x < L) << "step " << n << ": x = " << x;
    EXPECT_NEAR(periodic_dx(x - std::fmod(10 * kD + 3.5 * L * n, L), L), 0.0, 1e-12);
  }
  EXPECT_NO_THROW(w.check());
}

// ---- A large bed --------------------------------------------------------------------------------

TEST(HardCase, LargeBedSettlesAndStartsSaltatingStably) {
  // Reduced for CI: 4 000 grains in a 2 000 D wide box (the default bed's depth), ~5 s. The
  // 20 000-grain bed (10 000 D) took 69 s of CPU (136 s wall on the shared machine) when written,
  // past this suite's budget; the full size is the study command's (SALTATION_HARD_FULL=1 runs it
  // here, and it passed).
  const bool full = std::getenv("SALTATION_HARD_FULL") != nullptr;
  const int count = full ? 20000 : 4000;
  const int width = count / 2;
  Scene sc = parse_scene("[run]\nseed = 3\n[domain]\nwidth = " + std::to_string(width) +
                             "\nheight = 75\n[grains]\ncount = " + std::to_string(count) +
                             "\n[trigger]\ncount = " + std::to_string(count / 50) +
                             "\n[wind]\nshields = 0.1\nlift = 0.425\n",
                         "large.toml");
  Built b = build(sc);
  World& w = *b.world;
  EXPECT_EQ(static_cast<int>(w.grains().mobile()), count + count / 50);
  const Course c = run_checked(w, 0.02, 200);
  expect_sound(w, c, u_top(b.model));
  EXPECT_GT(w.airborne(), 0);
}

// ---- A long undamped run ------------------------------------------------------------------------

TEST(HardCase, LongUndampedRunUnderGravityKeepsItsEnergy) {
  // 40 equal grains bouncing elastically (e = 1 between grains and at both walls) under gravity
  // in a 40 x 40 D box for 1e6 steps at the default dt = t_c/20: total energy (kinetic +
  // potential + contact) may random-walk by the per-impact error, not grow.
  const Scene scene = testing::undamped_gas_scene("gravity = 9.81\n");
  const Model model = resolve_model(scene);
  ASSERT_EQ(model.grain.gamma, 0.0);
  ASSERT_EQ(model.bottom.gamma, 0.0);
  Grains grains = testing::undamped_gas(model, 8, 5, 5, 6, 0.2, 0.6);
  World w(model, std::move(grains));
  auto energy = [&] {
    double e = w.kinetic_energy() + contact_energy(model, w.neighbors(), w.grains());
    for (std::size_t i = 0; i < w.grains().size(); ++i)
      e += w.grains().m[i] * model.gravity * w.grains().y[i];
    return e;
  };
  const double e0 = energy();
  double worst = 0;
  const long steps = 1000000;
  for (long n = 1; n <= steps; ++n) {
    w.step();
    if (n % 1000 == 0) worst = std::max(worst, std::abs(energy() - e0) / e0);
    if (n % 200000 == 0)
      std::printf("undamped, %ld steps: dE/E = %+.2e\n", n, (energy() - e0) / e0);
  }
  const double drift = (energy() - e0) / e0;
  std::printf("undamped run, 1e6 steps (%.2f s) at t_c/20: drift %+.2e, worst %.2e\n", w.time(),
              drift, worst);
  EXPECT_NO_THROW(w.check());
  EXPECT_LT(worst, 2e-2);
}

// ---- Feedback: saturated, and suddenly loaded ---------------------------------------------------

// u at a fixed height after each wind update over [0, t_end], and h0 there.
struct WindTrace {
  std::vector<double> u, h0;
  double max_stress_ratio = 0;  // max over nodes and updates of tau_g / (rho_a u*^2)
};

WindTrace trace_wind(World& w, double y, double t_end) {
  WindTrace tr;
  const int every = w.wind_interval();
  const double full = w.model().rho_a * w.u_star() * w.u_star();
  while (w.time() < t_end) {
    w.step();
    if (w.steps() % every != 0) continue;
    tr.u.push_back(w.wind()->u(y));
    tr.h0.push_back(w.h0());
    for (int k = 0; k <= w.wind()->cells(); ++k)
      tr.max_stress_ratio = std::max(tr.max_stress_ratio, w.wind()->stress_at_node(k) / full);
  }
  return tr;
}

// Flip-flops of a series: consecutive changes of opposite sign (both larger than `tiny`), the
// signature of a coupling that over-corrects at every update (explicit coupling: every update).
int flip_flops(const std::vector<double>& s, double tiny) {
  int n = 0;
  for (std::size_t k = 2; k < s.size(); ++k) {
    const double a = s[k] - s[k - 1], b = s[k - 1] - s[k - 2];
    if (std::abs(a) > tiny && std::abs(b) > tiny && a * b < 0) ++n;
  }
  return n;
}

TEST(HardCase, SaturatedFeedbackFromManyTriggerGrainsDoesNotMakeTheWindOscillate) {
  // 60 trigger grains released at rest at once at theta = 0.1 on a 40 D bed: one grain at rest in
  // the wind carries more than rho_a u*^2 A, so the stress saturates from the bed up to the cloud,
  // the 0.1 u* rule lifts h0 to ~25 D above the bed, and the grains below feel no wind until the
  // stress relaxes. The relaxed coupling must not flip between consecutive updates; explicit
  // coupling (T_w -> 0) does at every update, which shows the measure sees an oscillation. What
  // remains with T_w = 1 ms (8 flip-flops of u, 15 of h0 in 1203 updates when written) are single
  // updates where the relaxed stress dips below 0.99 rho_a u*^2, h0 drops to the bed, the whole
  // cloud is in the wind for 10 steps and the stress refills: the threshold of the 0.1 u* rule.
  auto trace = [](const std::string& relaxation) {
    Built b = build(small_bed() + "[wind]\nshields = 0.1\nrelaxation = " + relaxation + "\n",
                    {"trigger.count=60", "trigger.height_max=25"});
    World& w = *b.world;
    const double y = w.wind()->h0_bed() + 10 * b.model.d_mean;
    WindTrace tr = trace_wind(w, y, 0.02);
    return std::tuple{std::move(b), tr, flip_flops(tr.u, 1e-6 * w.u_star()),
                      flip_flops(tr.h0, 1e-9)};
  };
  auto [b, tr, fu, fh] = trace("1e-3");
  const int updates = static_cast<int>(tr.u.size());
  std::printf(
      "saturated, T_w = 1 ms: max tau_g/(rho_a u*^2) = %.2f, flip-flops of u(10 D) %d and of h0 %d "
      "in %d updates\n",
      tr.max_stress_ratio, fu, fh, updates);
  EXPECT_GE(tr.max_stress_ratio, 1.0) << "the feedback must actually saturate";
  EXPECT_GT(*std::max_element(tr.h0.begin(), tr.h0.end()), b.world->wind()->h0_bed() + 10 * kD);
  EXPECT_LE(fu, updates / 50);
  EXPECT_LE(fh, updates / 50);
  World& w = *b.world;
  const Course c = run_checked(w, 0.05, 100);
  expect_sound(w, c, u_top(b.model));

  auto [be, tre, fue, fhe] = trace("1e-8");
  std::printf(
      "saturated, T_w = 1e-8 s (explicit): flip-flops of u(10 D) %d and of h0 %d in %zu updates\n",
      fue, fhe, tre.u.size());
  EXPECT_GT(fue, static_cast<int>(tre.u.size()) * 9 / 10);
}

TEST(HardCase, TriggerGrainsHangingAtRestInStrongWindDoNotMakeTheWindOscillate) {
  // theta = 1, ten grains at rest 20-30 D above the bed: at t = 0 each carries a large drag, the
  // profile weakens within T_w and recovers as the grains pick up speed: one turn, no flip-flop.
  Built b = build(small_bed() + "[wind]\nshields = 1\n",
                  {"trigger.count=10", "trigger.height_min=20", "trigger.height_max=30"});
  World& w = *b.world;
  const double y = w.wind()->h0_bed() + 10 * b.model.d_mean;
  const WindTrace tr = trace_wind(w, y, 0.02);
  const int fu = flip_flops(tr.u, 1e-6 * w.u_star()), fh = flip_flops(tr.h0, 1e-9);
  std::printf(
      "hanging triggers, theta = 1: max tau_g/(rho_a u*^2) = %.2f, flip-flops of u(10 D) %d and of "
      "h0 %d in %zu updates\n",
      tr.max_stress_ratio, fu, fh, tr.u.size());
  EXPECT_LE(fu, 2);
  EXPECT_LE(fh, 2);
  // The wind first drops (the grains take its momentum), then recovers: u(10 D) has one minimum.
  const auto lowest = std::min_element(tr.u.begin(), tr.u.end());
  EXPECT_LT(*lowest, tr.u.front());
  EXPECT_GT(tr.u.back(), *lowest);
  const Course c = run_checked(w, 0.03, 100);
  expect_sound(w, c, u_top(b.model));
}

// ---- The literal flat floor ---------------------------------------------------------------------

TEST(HardCase, FlatFloorBedMaySlideButNothingBlowsUp) {
  Scene sc = parse_scene(small_bed() + "[wind]\nshields = 0.1\n", "flat.toml",
                         {"grains.floor=flat", "run.duration=0.2"});
  const WholeRun r = whole_run(sc, "flat");
  const nlohmann::json& s = r.summary;
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["parameters"]["N_floor"], 0);
  bool warned = false;
  for (const auto& msg : s["warnings"])
    warned |= msg.get<std::string>().find("slide") != std::string::npos;
  EXPECT_TRUE(warned);
  const Model m = resolve_model(sc);
  EXPECT_LT(r.max_speed_end, u_top(m));
  EXPECT_LT(r.max_ke, r.ke_bound);
}

}  // namespace
}  // namespace saltation
