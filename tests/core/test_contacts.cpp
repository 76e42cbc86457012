// Contacts integrated by the World's velocity Verlet, against the analytic values of physics.md
// ("Contacts", "Integrator"): the per-mass spring-dashpot of the paper (supplement Eqs. 8-9).
//
// Two free grains. The acceleration of grain i is a_i = -(k xi + gamma v_n) n, whatever its mass
// (v_n = (v_i - v_j) . n, n from i to j), and grain j gets the opposite acceleration. The overlap
// xi = (d_i + d_j)/2 - |r_ij| has xi' = v_n, so
//     xi'' = (a_i - a_j) . n = -2k xi - 2 gamma xi'.
// With omega^2 = 2k - gamma^2 and xi(0) = 0, xi'(0) = v_in (contact start):
//     xi(t) = (v_in/omega) exp(-gamma t) sin(omega t),
// which is 0 again at t_c = pi/omega = pi / sqrt(2k - gamma^2) (contact end: the force is not
// clipped, the contact ends when the overlap returns to 0). There
//     xi'(t_c) = v_in exp(-gamma t_c) cos(pi) = -v_in exp(-gamma t_c),
// so the normal restitution is e = exp(-gamma t_c). Neither depends on the masses or on v_in.
//
// A wall is a grain that never moves: xi'' = -k xi - gamma_w xi', i.e. the same with 2k -> k and
// 2 gamma -> gamma_w: t_c,w = pi / sqrt(k - gamma_w^2/4), e_w = exp(-(gamma_w/2) t_c,w).
//
// Sampling error at the contact boundaries (measured here, see ImpactSpread below): the force is
// not clipped, so at contact start the relative acceleration jumps from 0 to -c gamma v_in
// (c = 2 between grains, 1 at a wall) and at the end from c gamma v_out to 0. Verlet integrates
// the acceleration by the trapezoid rule over each step, which misses up to half a step of such a
// jump: an impulse error up to c gamma v dt / 2 per boundary, i.e. a relative error of e up to
// c gamma dt / 2 from each boundary, linear in where within a step that boundary falls (its
// phase). As t_c is fixed, the end phase is the start phase plus a constant, so the linear parts
// of the two boundaries cancel and a single collision's e takes one of two values about c gamma dt
// apart (~4% between grains, ~5% at the bottom wall at dt = t_c/50), picked by whether the contact
// spans n or n + 1 samples. Averaged over phases only the O(dt^2) error is left. The tests below
// assert the phase average to 0.5% and each single collision to c gamma dt + 0.5%; the contact
// duration is insensitive to this (the overlap is continuous) and is asserted to 0.5% for every
// collision.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "core/bed.h"
#include "core/contacts.h"
#include "core/grains.h"
#include "core/model.h"
#include "core/neighbors.h"
#include "core/scene.h"
#include "core/world.h"
#include "undamped_gas.h"

namespace saltation {
namespace {

constexpr double kD = 200e-6;  // m, grains.d_mean (the default)
constexpr double kBox = 40;    // D_mean, width and height of the test box
constexpr int kPhases = 16;    // contact-start phases averaged over
const std::string kScenes = std::string(SALTATION_SOURCE_DIR) + "/assets/scenes";

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// A gravity-free, wind-free 40 x 40 D_mean box without a bed; `contact` goes into [contact].
std::string box_toml(const std::string& contact = "", double dt_fraction = 0.02,
                     double gravity = 0) {
  return "[run]\ngravity = " + num(gravity) + "\ndt_fraction = " + num(dt_fraction) +
         "\n[domain]\nwidth = " + num(kBox) + "\nheight = " + num(kBox) +
         "\n[grains]\ncount = 0\nfloor = \"flat\"\n[trigger]\ncount = 0\n[contact]\n" + contact;
}

std::string grain_toml(double x, double y, double vx, double vy, double d = 0) {
  std::string s = "[[grain]]\nx = " + num(x) + "\ny = " + num(y) + "\nvx = " + num(vx) +
                  "\nvy = " + num(vy) + "\n";
  if (d > 0) s += "d = " + num(d) + "\n";
  return s;
}

Model model_of(const std::string& toml) {
  return resolve_model(parse_scene(toml, "test.toml"));
}

std::unique_ptr<World> world_of(const Scene& scene) {
  const Model model = resolve_model(scene);
  return std::make_unique<World>(model, make_bed(scene, model, ""));
}
std::unique_ptr<World> world_of(const std::string& toml) {
  return world_of(parse_scene(toml, "test.toml"));
}

// ---- Measuring one impact
// ------------------------------------------------------------------------

enum class Target { kPair, kBottom, kTop };  // grains 0 and 1, or grain 0 and a wall

// Overlap (m) of the contact and the normal relative velocity, positive when closing (m/s).
double overlap(const World& w, Target target) {
  const Grains& g = w.grains();
  if (target == Target::kBottom) return 0.5 * g.d[0] - g.y[0];
  if (target == Target::kTop) return g.y[0] + 0.5 * g.d[0] - w.model().height;
  const double dx = periodic_dx(g.x[1] - g.x[0], w.model().width), dy = g.y[1] - g.y[0];
  return 0.5 * (g.d[0] + g.d[1]) - std::hypot(dx, dy);
}
double closing_speed(const World& w, Target target) {
  const Grains& g = w.grains();
  if (target == Target::kBottom) return -g.vy[0];
  if (target == Target::kTop) return g.vy[0];
  const double dx = periodic_dx(g.x[1] - g.x[0], w.model().width), dy = g.y[1] - g.y[0];
  const double r = std::hypot(dx, dy);
  return ((g.vx[0] - g.vx[1]) * dx + (g.vy[0] - g.vy[1]) * dy) / r;
}

struct Impact {
  double t_contact = 0;    // s, between the interpolated zero crossings of the overlap
  double restitution = 0;  // closing speed after / before
  int contacts = 0;        // separate contact intervals seen (1 for a clean impact)
};

// Steps the world from free flight through one impact and a few steps beyond. The overlap is
// linear in time before the contact and smooth inside, so the zero crossings are interpolated
// linearly between the steps that bracket them.
Impact follow_impact(World& w, Target target) {
  const double dt = w.model().dt;
  const double v_in = closing_speed(w, target);
  Impact out;
  double xi_prev = overlap(w, target), t_start = 0, t_end = -1;
  long after = 0;
  for (long n = 0; n < 200000 && after < 20; ++n) {
    w.step();
    const double xi = overlap(w, target);
    const double t_prev = static_cast<double>(w.steps() - 1) * dt;
    if (xi_prev <= 0 && xi > 0) {
      t_start = t_prev + dt * (-xi_prev) / (xi - xi_prev);
      ++out.contacts;
    }
    if (xi_prev > 0 && xi <= 0) t_end = t_prev + dt * xi_prev / (xi_prev - xi);
    if (t_end >= 0) ++after;
    xi_prev = xi;
  }
  out.t_contact = t_end - t_start;
  out.restitution = -closing_speed(w, target) / v_in;
  return out;
}

// Two grains approaching head-on along x at closing speed v, their contact point at x_contact
// (periodic), their contact starting `steps` time steps of dt after t = 0 (the fraction of a step
// sets the phase of the contact start). v_frame: common velocity added to both (m/s).
std::string head_on_toml(const std::string& base, double v, double steps, double dt,
                         double x_contact, double d0 = kD, double d1 = kD, double v_frame = 0) {
  const double width = kBox * kD, gap = v * dt * steps;
  double x0 = x_contact - 0.5 * d0 - 0.5 * gap, x1 = x_contact + 0.5 * d1 + 0.5 * gap;
  x0 = x0 < 0 ? x0 + width : x0;
  x1 = x1 >= width ? x1 - width : x1;
  const double y = 0.5 * kBox * kD;
  return base + grain_toml(x0, y, v_frame + 0.5 * v, 0, d0) +
         grain_toml(x1, y, v_frame - 0.5 * v, 0, d1);
}

// One grain approaching a wall at speed v, the contact starting after `steps` steps.
std::string wall_toml(const std::string& base, Target wall, double v, double steps, double dt) {
  const double gap = v * dt * steps, x = 0.5 * kBox * kD;
  if (wall == Target::kBottom) return base + grain_toml(x, 0.5 * kD + gap, 0, -v);
  return base + grain_toml(x, kBox * kD - 0.5 * kD - gap, 0, v);
}

// Impacts over kPhases contact-start phases spread evenly over one step.
struct ImpactSpread {
  double mean_e = 0, min_e = 1e300, max_e = -1e300;
  double min_tc = 1e300, max_tc = -1e300;
  int max_contacts = 0;
};
template <class MakeToml>
ImpactSpread over_phases(Target target, MakeToml make_toml, int phases = kPhases) {
  ImpactSpread s;
  for (int k = 0; k < phases; ++k) {
    const double steps = 3.0 + (k + 0.5) / phases;
    auto w = world_of(make_toml(steps));
    const Impact im = follow_impact(*w, target);
    s.mean_e += im.restitution / phases;
    s.min_e = std::min(s.min_e, im.restitution);
    s.max_e = std::max(s.max_e, im.restitution);
    s.min_tc = std::min(s.min_tc, im.t_contact);
    s.max_tc = std::max(s.max_tc, im.t_contact);
    s.max_contacts = std::max(s.max_contacts, im.contacts);
  }
  return s;
}

// The assertions of the header: t_c of every impact within 0.5%; e averaged over phases within
// 0.5%; e of every impact within c gamma dt + 0.5% (the boundary sampling error).
void expect_matches(const ImpactSpread& s, double e, double t_c, double c_gamma_dt,
                    const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(s.max_contacts, 1);
  EXPECT_NEAR(s.min_tc / t_c, 1.0, 5e-3);
  EXPECT_NEAR(s.max_tc / t_c, 1.0, 5e-3);
  EXPECT_NEAR(s.mean_e / e, 1.0, 5e-3);
  EXPECT_NEAR(s.min_e / e, 1.0, c_gamma_dt + 5e-3);
  EXPECT_NEAR(s.max_e / e, 1.0, c_gamma_dt + 5e-3);
}

// ---- Grain-grain collisions
// ----------------------------------------------------------------------

TEST(Contact, ShippedCollisionSceneBouncesWithTheModelRestitutionAndDuration) {
  const Scene scene = load_scene(kScenes + "/test_collision.toml");
  ASSERT_EQ(scene.grains.explicit_grains.size(), 2u);
  auto w = world_of(scene);
  const Model& m = w->model();
  const Grains& g = w->grains();
  const double p_before = g.m[0] * g.vx[0] + g.m[1] * g.vx[1];
  const double p_scale = g.m[0] * std::abs(g.vx[0]) + g.m[1] * std::abs(g.vx[1]);
  const Impact im = follow_impact(*w, Target::kPair);
  EXPECT_EQ(im.contacts, 1);
  EXPECT_NEAR(m.t_contact, 33.25e-6, 0.01e-6);  // pi / sqrt(2k - gamma^2) at k_hat 1e5
  EXPECT_NEAR(m.restitution, 0.3723, 1e-4);     // exp(-gamma t_c) for gamma/sqrt(k) = 0.3/sqrt(0.5)
  EXPECT_NEAR(im.t_contact / m.t_contact, 1.0, 5e-3);
  EXPECT_NEAR(im.restitution / m.restitution, 1.0, 2 * m.grain.gamma * m.dt + 5e-3);
  // Equal grains: the per-mass law gives equal and opposite forces, so momentum is conserved.
  const double p_after = g.m[0] * g.vx[0] + g.m[1] * g.vx[1];
  EXPECT_LT(std::abs(p_after - p_before), 1e-12 * p_scale);
}

TEST(Contact, RestitutionAndDurationBetweenGrainsMatchAnalyticValues) {
  const std::string base = box_toml();
  const Model m = model_of(base);
  for (double v : {0.1, 1.0, 3.0}) {
    const ImpactSpread s = over_phases(Target::kPair, [&](double steps) {
      return head_on_toml(base, v, steps, m.dt, 0.5 * m.width);
    });
    expect_matches(s, m.restitution, m.t_contact, 2 * m.grain.gamma * m.dt,
                   "impact speed " + num(v) + " m/s");
  }
}

TEST(Contact, UnequalGrainsBounceWithTheSameRestitutionUnderThePerMassLaw) {
  // Per-mass law: each grain's acceleration is independent of its mass, so the overlap equation,
  // t_c and e are those of equal grains.
  for (const char* mass : {"\"own\"", "\"reduced\""}) {
    // Reduced mass: a_i = (m_eff/m_i) f, a_j = -(m_eff/m_j) f with m_eff = 2 m_i m_j/(m_i + m_j),
    // so the relative acceleration is m_eff (1/m_i + 1/m_j) f = 2 f: the same equation again.
    const std::string base = box_toml(std::string("mass = ") + mass + "\n");
    const Model m = model_of(base);
    const ImpactSpread s = over_phases(Target::kPair, [&](double steps) {
      return head_on_toml(base, 1.0, steps, m.dt, 0.5 * m.width, 1.3 * kD, 0.7 * kD);
    });
    expect_matches(s, m.restitution, m.t_contact, 2 * m.grain.gamma * m.dt,
                   std::string("contact.mass = ") + mass);
  }
}

TEST(Contact, PaperLawDoesNotConserveMomentumOfUnequalGrainsButReducedMassDoes) {
  const double v = 1.0, v_frame = 0.3;
  for (const bool reduced : {false, true}) {
    const std::string base = box_toml(reduced ? "mass = \"reduced\"\n" : "mass = \"own\"\n");
    const Model m = model_of(base);
    auto w = world_of(head_on_toml(base, v, 3.5, m.dt, 0.5 * m.width, 1.3 * kD, 0.7 * kD, v_frame));
    const Grains& g = w->grains();
    const double v0 = g.vx[0], v1 = g.vx[1];
    const double p_scale = g.m[0] * std::abs(v0) + g.m[1] * std::abs(v1);
    const Impact im = follow_impact(*w, Target::kPair);
    ASSERT_EQ(im.contacts, 1);
    const double dv0 = g.vx[0] - v0, dv1 = g.vx[1] - v1;
    const double dp = g.m[0] * dv0 + g.m[1] * dv1;
    if (reduced) {
      EXPECT_LT(std::abs(dp), 1e-12 * p_scale) << "reduced mass must conserve momentum";
    } else {
      // Own mass: both grains get equal and opposite accelerations, so dv0 = -dv1, and the
      // closing speed goes from v to -e v: dv0 = -(1 + e) v / 2. Hence
      // dp = m0 dv0 + m1 dv1 = (m1 - m0) (1 + e) v / 2, nonzero for unequal masses.
      EXPECT_NEAR(dv0, -dv1, 1e-12 * v);
      const double expected = (g.m[1] - g.m[0]) * (1.0 + im.restitution) * v / 2;
      EXPECT_NEAR(dp, expected, 1e-9 * std::abs(expected));
      EXPECT_GT(std::abs(dp), 0.1 * p_scale) << "the paper's law must not conserve momentum here";
    }
  }
}

TEST(Contact, GivenRestitutionIsReproducedBetweenGrainsAndAtTheBottomWall) {
  for (double e : {0.65, 0.9}) {
    const std::string base =
        box_toml("restitution = " + num(e) + "\nwall_restitution = " + num(e) + "\n");
    const Model m = model_of(base);
    EXPECT_NEAR(m.restitution, e, 1e-12);
    EXPECT_NEAR(m.restitution_bottom, e, 1e-12);
    const ImpactSpread pair = over_phases(Target::kPair, [&](double steps) {
      return head_on_toml(base, 1.0, steps, m.dt, 0.5 * m.width);
    });
    expect_matches(pair, e, m.t_contact, 2 * m.grain.gamma * m.dt, "grains, e = " + num(e));
    const ImpactSpread wall = over_phases(Target::kBottom, [&](double steps) {
      return wall_toml(base, Target::kBottom, 1.0, steps, m.dt);
    });
    expect_matches(wall, e, m.t_contact_bottom, m.bottom.gamma * m.dt,
                   "bottom wall, e = " + num(e));
  }
}

TEST(Contact, CalibratedDampingGivesTheModelRestitutionAtACoarseStep) {
  // At dt = t_c/10 velocity Verlet over-damps: the phase-averaged e is 6.6% low between grains
  // and 5.7% at the bottom wall (Model.DiscreteRestitutionConvergesAtSecondOrderInTheStep).
  // run.calibrate_damping weakens the dashpots until the step's mean e is the model's; the
  // world's collisions must then reach it. Over 64 phases the mean resolves e to a 64th of a
  // single collision's spread (c gamma dt, 20-25% at this step) besides the 0.5% of the header.
  // The contact duration moves with the weaker dashpot, towards the model's.
  // A single collision's e still depends on its phase, over about c gamma dt (at this step 18% to
  // 21%, more than the header's first order): the worst single collision is no worse than
  // without the calibration (+20.5% against -22.9% between grains).
  constexpr int kFine = 64;
  std::string base = box_toml("", 0.1);
  const Model m = model_of(base);
  base.replace(base.find("[run]\n"), 6, "[run]\ncalibrate_damping = true\n");
  const Model cal = model_of(base);
  ASSERT_LT(cal.grain.gamma, m.grain.gamma);
  ASSERT_EQ(cal.restitution, m.restitution);
  for (double v : {0.1, 3.0}) {
    SCOPED_TRACE("impact speed " + num(v) + " m/s");
    auto pairs = [&](const std::string& toml) {
      return over_phases(
          Target::kPair,
          [&](double steps) { return head_on_toml(toml, v, steps, m.dt, 0.5 * m.width); }, kFine);
    };
    auto walls = [&](const std::string& toml) {
      return over_phases(
          Target::kBottom,
          [&](double steps) { return wall_toml(toml, Target::kBottom, v, steps, m.dt); }, kFine);
    };
    const ImpactSpread pair0 = pairs(box_toml("", 0.1)), wall0 = walls(box_toml("", 0.1));
    const ImpactSpread pair = pairs(base), wall = walls(base);
    EXPECT_LT(pair0.mean_e / m.restitution - 1.0, -0.05);
    EXPECT_LT(wall0.mean_e / m.restitution_bottom - 1.0, -0.05);
    EXPECT_NEAR(pair.mean_e / m.restitution, 1.0, 5e-3 + 2 * cal.grain.gamma * m.dt / kFine);
    EXPECT_NEAR(wall.mean_e / m.restitution_bottom, 1.0, 5e-3 + cal.bottom.gamma * m.dt / kFine);
    EXPECT_EQ(pair.max_contacts, 1);
    auto worst = [](const ImpactSpread& s, double e) {
      return std::max(std::abs(s.min_e / e - 1.0), std::abs(s.max_e / e - 1.0));
    };
    EXPECT_LT(worst(pair, m.restitution), worst(pair0, m.restitution));
    EXPECT_LT(worst(wall, m.restitution_bottom), worst(wall0, m.restitution_bottom));
    EXPECT_NEAR(pair.min_tc / m.t_contact, 1.0, 5e-3);
    EXPECT_NEAR(pair.max_tc / m.t_contact, 1.0, 5e-3);
  }
}

TEST(Contact, CollisionAcrossThePeriodicBoundaryActsLikeOneInTheMiddle) {
  const std::string base = box_toml();
  const Model m = model_of(base);
  auto middle = world_of(head_on_toml(base, 1.0, 3.5, m.dt, 0.5 * m.width));
  const Impact ref = follow_impact(*middle, Target::kPair);
  ASSERT_EQ(ref.contacts, 1);
  // Contact point on x = 0 = L_x, and one where a grain's centre crosses the boundary in contact.
  for (double x_contact : {0.0, 0.3 * kD}) {
    SCOPED_TRACE("contact point at x = " + num(x_contact));
    auto w = world_of(head_on_toml(base, 1.0, 3.5, m.dt, x_contact));
    const Impact im = follow_impact(*w, Target::kPair);
    EXPECT_EQ(im.contacts, 1);
    EXPECT_NEAR(im.t_contact / ref.t_contact, 1.0, 1e-9);
    EXPECT_NEAR(im.restitution / ref.restitution, 1.0, 1e-9);
  }
}

// ---- Walls
// ---------------------------------------------------------------------------------------

TEST(Contact, RestitutionAndDurationAtTheBottomWallMatchAnalyticValues) {
  const std::string base = box_toml();
  const Model m = model_of(base);
  EXPECT_NEAR(m.restitution_bottom, 0.116, 5e-4);  // gamma_w/sqrt(k) = 0.8/sqrt(0.5)
  for (double v : {0.1, 1.0, 3.0}) {
    const ImpactSpread s = over_phases(Target::kBottom, [&](double steps) {
      return wall_toml(base, Target::kBottom, v, steps, m.dt);
    });
    expect_matches(s, m.restitution_bottom, m.t_contact_bottom, m.bottom.gamma * m.dt,
                   "bottom wall, impact speed " + num(v) + " m/s");
  }
}

TEST(Contact, RestitutionAndDurationAtTheTopWallMatchAnalyticValues) {
  // The top wall uses the grain gamma with the wall equation xi'' = -k xi - gamma xi'.
  const std::string base = box_toml();
  const Model m = model_of(base);
  EXPECT_DOUBLE_EQ(m.top.gamma, m.grain.gamma);
  for (double v : {0.1, 1.0, 3.0}) {
    const ImpactSpread s = over_phases(
        Target::kTop, [&](double steps) { return wall_toml(base, Target::kTop, v, steps, m.dt); });
    expect_matches(s, m.restitution_top, m.t_contact_top, m.top.gamma * m.dt,
                   "top wall, impact speed " + num(v) + " m/s");
  }
}

TEST(Contact, GrainRestingOnTheBottomWallSettlesAtOverlapGOverK) {
  // Wall contact with gravity: y'' = k xi - gamma_w y' - g with xi = r - y, so
  // xi'' = -k xi - gamma_w xi' + g; at rest xi = g/k (here 2e-9 m = 1e-5 D). The transient decays
  // as exp(-gamma_w t / 2) (~25 us): 5000 steps (8 ms) leave nothing of it.
  const std::string base = box_toml("", 0.05, 9.81);
  const Model m = model_of(base);
  auto w = world_of(base + grain_toml(0.5 * m.width, 0.5 * kD, 0, 0));
  for (int n = 0; n < 5000; ++n) w->step();
  const double xi = 0.5 * kD - w->grains().y[0];
  const double expected = m.gravity / m.bottom.k;
  EXPECT_NEAR(xi / expected, 1.0, 1e-6);
  EXPECT_LT(std::abs(w->grains().vy[0]), 1e-9 * std::sqrt(m.gravity * kD));
}

// ---- Damping on the full relative velocity
// -------------------------------------------------------

// z component of r_ij x v_ij (r_ij = r_j - r_i, v_ij = v_i - v_j): |r_ij| times the relative
// tangential velocity.
double relative_angular_momentum(const World& w) {
  const Grains& g = w.grains();
  const double rx = periodic_dx(g.x[1] - g.x[0], w.model().width), ry = g.y[1] - g.y[0];
  return rx * (g.vy[0] - g.vy[1]) - ry * (g.vx[0] - g.vx[1]);
}
double relative_tangential_velocity(const World& w) {
  const Grains& g = w.grains();
  const double rx = periodic_dx(g.x[1] - g.x[0], w.model().width), ry = g.y[1] - g.y[0];
  return relative_angular_momentum(w) / std::hypot(rx, ry);
}

// Two grains meeting at closing speed v_n with relative tangential velocity v_t (along y).
std::unique_ptr<World> grazing_world(const std::string& base, double dt, double width) {
  const double vn = 0.01, vt = 0.01, gap = vn * dt * 3.5;
  // y offset chosen so that the centres are level when the contact starts (r_ij' = -v_ij).
  const double dy = 0.5 * vt * gap / vn, xc = 0.5 * width, yc = 0.5 * kBox * kD;
  return world_of(base + grain_toml(xc - 0.5 * kD - 0.5 * gap, yc - 0.5 * dy, 0.5 * vn, 0.5 * vt) +
                  grain_toml(xc + 0.5 * kD + 0.5 * gap, yc + 0.5 * dy, -0.5 * vn, -0.5 * vt));
}

TEST(Contact, FullDampingDecaysTheRelativeTangentialVelocityAsExpMinus2GammaT) {
  // Full damping: a_i = -k xi n - gamma v_ij, a_j = -a_i, so v_ij' = -2k xi n - 2 gamma v_ij and,
  // as r_ij' = -v_ij and r_ij x n = 0, L = r_ij x v_ij obeys L' = -2 gamma L exactly: L and the
  // tangential velocity L/|r_ij| decay as exp(-2 gamma t) during the contact (|r_ij| changes by
  // the overlap only, xi/D < 1e-3 at v_n = 0.01 m/s). Compared between steps inside the contact
  // (the boundary steps carry the sampling error of the header).
  const std::string base = box_toml("damping = \"full\"\n");
  const Model m = model_of(base);
  auto w = grazing_world(base, m.dt, m.width);
  long first = -1;
  while (first < 0 && w->steps() < 1000) {
    w->step();
    if (overlap(*w, Target::kPair) > 0) first = w->steps();
  }
  ASSERT_GT(first, 0);
  w->step();  // the second step in contact: the reference
  const double vt1 = relative_tangential_velocity(*w);
  const long ref = w->steps();
  ASSERT_GT(std::abs(vt1), 1e-3);
  for (long k : {10, 20, 40}) {  // the contact lasts ~50 steps at dt = t_c/50
    while (w->steps() < ref + k) w->step();
    ASSERT_GT(overlap(*w, Target::kPair), 0) << "still in contact after " << k << " steps";
    const double expected = std::exp(-2.0 * m.grain.gamma * static_cast<double>(k) * m.dt);
    EXPECT_NEAR(relative_tangential_velocity(*w) / vt1, expected, 0.01 * expected)
        << k << " steps into the contact";
  }
}

TEST(Contact, NormalDampingLeavesTheRelativeTangentialMotionUntouched) {
  // Normal damping: the force is along n, so L = r_ij x v_ij is conserved (Verlet conserves it
  // exactly for central forces: each half kick is along r_ij and each drift along v). The
  // tangential velocity L/|r_ij| changes only through the distance.
  const std::string base = box_toml("damping = \"normal\"\n");
  const Model m = model_of(base);
  auto w = grazing_world(base, m.dt, m.width);
  const double l0 = relative_angular_momentum(*w);
  ASSERT_GT(std::abs(l0), 0);
  long in_contact = 0;
  double worst = 0;
  for (int n = 0; n < 100; ++n) {
    w->step();
    in_contact += overlap(*w, Target::kPair) > 0;
    worst = std::max(worst, std::abs(relative_angular_momentum(*w) / l0 - 1.0));
  }
  EXPECT_GT(in_contact, 40);
  EXPECT_LT(worst, 1e-9);
}

// ---- Energy
// --------------------------------------------------------------------------------------

// An undamped (e = 1 between grains and at the walls: gamma = 0 everywhere), gravity-free,
// wind-free gas of equal grains. The contact forces derive from the potential sum m k xi^2 / 2
// (equal masses), so kinetic + contact energy is conserved up to Verlet's error. Set-up fixed
// first: 100 grains on a loose 10 x 10 lattice (spacing 4 D) in a 40 x 40 D box, speeds uniform in
// [0.25, 0.75] m/s in random directions, 1e5 steps (thousands of collisions), energy checked at
// every step. Returns the worst relative deviation and the one at the end.
std::pair<double, double> gas_energy_error(double dt_fraction) {
  const Scene scene = testing::undamped_gas_scene(
      "gravity = 0\ndt_fraction = " + std::to_string(dt_fraction) + "\n");
  const Model model = resolve_model(scene);
  EXPECT_EQ(model.grain.gamma, 0.0);
  EXPECT_EQ(model.bottom.gamma, 0.0);
  EXPECT_EQ(model.top.gamma, 0.0);
  Grains grains = testing::undamped_gas(model, 10, 10, 4, 4, 0.25, 0.75);
  World w(model, std::move(grains));
  auto energy = [&] {
    return w.kinetic_energy() + contact_energy(model, w.neighbors(), w.grains());
  };
  const double e0 = energy();
  double worst = 0;
  long touching = 0;
  for (int n = 0; n < 100000; ++n) {
    w.step();
    const double ec = contact_energy(model, w.neighbors(), w.grains());
    touching += ec > 0;
    worst = std::max(worst, std::abs(w.kinetic_energy() + ec - e0) / e0);
  }
  EXPECT_GT(touching, 10000) << "the gas must actually collide";
  return {worst, std::abs(energy() - e0) / e0};
}

TEST(ContactEnergy, UndampedGasOfEqualGrainsConservesEnergyAtFineStep) {
  // Each impact changes the energy by a zero-mean amount of order (omega dt)^2 (the force has a
  // kink at xi = 0), and thousands of impacts random-walk: at t_c/100 the sum stays below 1e-4.
  const auto [worst, end] = gas_energy_error(0.01);
  std::printf("undamped gas, dt = t_c/100, 1e5 steps: worst |dE/E| = %.2e, at the end %.2e\n",
              worst, end);
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(end, 1e-4);
}

TEST(ContactEnergy, UndampedGasAtTheDefaultStepDriftsOnlyByImpactNoise) {
  // At the default t_c/20 the per-impact error is 25x larger (rms 6e-4 of the pair's energy per
  // grain-grain and 9e-4 per wall impact); measured when written: worst 2.9e-3, end 1.8e-3. The
  // bound checks that it stays a random walk of that size, not a secular growth.
  const auto [worst, end] = gas_energy_error(0.05);
  std::printf("undamped gas, dt = t_c/20, 1e5 steps: worst |dE/E| = %.2e, at the end %.2e\n", worst,
              end);
  EXPECT_LT(worst, 1e-2);
}

}  // namespace
}  // namespace saltation
