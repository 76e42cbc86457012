// resolve_model: the constants derived from a scene, against the reference values of physics.md.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>

#include "core/model.h"
#include "core/scene.h"

namespace saltation {
namespace {

Model model_of(const std::string& toml) {
  return resolve_model(parse_scene(toml, "test.toml"));
}

std::string fmt6(double v) {  // how the message prints a limit
  std::ostringstream s;
  s.precision(6);
  s << v;
  return s.str();
}

TEST(Model, ContactDurationMatchesTheReferencePointsOfPhysicsMd) {
  // D = 200 um, k = k_hat g / D, gamma = 0.3 sqrt(k/0.5): 2k - gamma^2 = 1.82 k, so
  // t_c = pi / sqrt(1.82 k) = 332.5, 105.1, 33.25, 10.51 us for k_hat = 1e3 .. 1e6.
  const struct {
    double k_hat, t_c;
  } points[] = {{1e3, 333e-6}, {1e4, 105e-6}, {1e5, 33e-6}, {1e6, 10.5e-6}};
  for (const auto& p : points) {
    std::ostringstream toml;
    toml << "[contact]\nstiffness = " << p.k_hat << "\n";
    const Model m = model_of(toml.str());
    EXPECT_NEAR(m.grain.k, p.k_hat * 9.81 / 200e-6, 1e-9 * m.grain.k);
    EXPECT_NEAR(m.t_contact / p.t_c, 1.0, 0.01) << "k_hat = " << p.k_hat;
    EXPECT_DOUBLE_EQ(m.t_contact, contact_duration(m.grain, 2.0));
    EXPECT_DOUBLE_EQ(m.dt, m.t_contact / 20);  // default run.dt_fraction
  }
}

TEST(Model, RestitutionFromThePapersDampingRatios) {
  // Grains: e = exp(-gamma t_c) = exp(-0.3 sqrt(2) pi / sqrt(1.82)) = 0.3723, at any stiffness.
  // Bottom wall: xi'' = -k xi - gamma_w xi' with gamma_w = 0.8 sqrt(2k):
  // e_w = exp(-(gamma_w/2) pi / sqrt(k - gamma_w^2/4)) = exp(-0.4 sqrt(2) pi / sqrt(0.68)) =
  // 0.1159.
  for (double k_hat : {1e3, 1e5, 1e6}) {
    std::ostringstream toml;
    toml << "[contact]\nstiffness = " << k_hat << "\n";
    const Model m = model_of(toml.str());
    EXPECT_NEAR(m.restitution, 0.372, 5e-4) << "k_hat = " << k_hat;
    EXPECT_NEAR(m.restitution_bottom, 0.116, 5e-4) << "k_hat = " << k_hat;
    EXPECT_NEAR(m.grain.gamma / std::sqrt(m.grain.k), 0.3 / std::sqrt(0.5), 1e-12);
    EXPECT_NEAR(m.bottom.gamma / std::sqrt(m.bottom.k), 0.8 / std::sqrt(0.5), 1e-12);
    // Top wall: the grain gamma on the wall equation (our choice in physics.md).
    EXPECT_DOUBLE_EQ(m.top.gamma, m.grain.gamma);
    EXPECT_DOUBLE_EQ(m.restitution_top, contact_restitution(m.top, 1.0));
  }
}

TEST(Model, ShearVelocityFromTheShieldsNumber) {
  // u* = sqrt(theta (s - 1) g D), s = 2650 / 1.174: the supplement's Fig. 1 values.
  const Model m048 = model_of("[wind]\nshields = 0.048\n");
  EXPECT_TRUE(m048.wind_on);
  EXPECT_NEAR(m048.u_star / 0.461, 1.0, 0.01);
  EXPECT_NEAR(model_of("[wind]\nshields = 0.44\n").u_star / 1.40, 1.0, 0.01);
  EXPECT_DOUBLE_EQ(m048.shear_velocity(0.44), model_of("[wind]\nshields = 0.44\n").u_star);
  // With gravity off the Shields scale keeps g = 9.81.
  EXPECT_DOUBLE_EQ(model_of("[run]\ngravity = 0\n[wind]\nshields = 0.048\n").u_star, m048.u_star);
}

TEST(Model, FluxUnitAtTheDefaults) {
  // q_unit = rho_s sqrt((s - 1) g D^3) = 2650 sqrt(2256.2 * 9.81 * (2e-4)^3) = 1.115 kg/(m s).
  EXPECT_NEAR(model_of("").q_unit, 1.115, 0.0005);
}

TEST(Model, GammaForRestitutionRoundTripsThroughContactRestitution) {
  for (double c : {1.0, 2.0}) {
    for (double k : {4.905e7, 4.905e9, 1e12}) {
      for (double e : {0.01, 0.116, 0.372, 0.65, 0.9, 0.999}) {
        const ContactLaw law{k, gamma_for_restitution(k, e, c)};
        EXPECT_NEAR(contact_restitution(law, c), e, 1e-12 * e) << "c " << c << " k " << k;
      }
      EXPECT_EQ(gamma_for_restitution(k, 1.0, c), 0.0);  // e = 1: no damping
    }
  }
  // A given restitution sets gamma (grains: c = 2; bottom wall: c = 1).
  const Model m = model_of("[contact]\nrestitution = 0.65\nwall_restitution = 0.5\n");
  EXPECT_NEAR(m.restitution, 0.65, 1e-12);
  EXPECT_NEAR(m.restitution_bottom, 0.5, 1e-12);
}

TEST(Model, PeakOverlapPerImpactSpeedOfTheWallSpring) {
  // xi'' = -k xi - gamma xi' from xi = 0 at speed v: xi = (v/w) e^(-gamma t/2) sin(w t). With no
  // dashpot the peak is v/sqrt(k); at critical damping (gamma = 2 sqrt(k)) xi = v t e^(-gamma t/2)
  // peaks at t = 2/gamma, at v/(e sqrt(k)). At the paper's top-wall ratio gamma/sqrt(k) =
  // 0.3/sqrt(0.5) = 0.42426: w = 0.97724 sqrt(k), the peak is at w t = atan(2w/gamma) = 1.35717,
  // where xi = (v/sqrt(k)) exp(-0.21707 x 1.35717) = 0.74485 v/sqrt(k).
  const double k = 4.905e9;
  EXPECT_NEAR(peak_overlap_per_speed({k, 0.0}, 1.0) * std::sqrt(k), 1.0, 1e-15);
  EXPECT_NEAR(peak_overlap_per_speed({k, 2.0 * std::sqrt(k)}, 1.0) * std::sqrt(k), std::exp(-1.0),
              1e-15);
  EXPECT_NEAR(peak_overlap_per_speed({k, 0.3 / std::sqrt(0.5) * std::sqrt(k)}, 1.0) * std::sqrt(k),
              0.74485, 1e-5);
  // The model's lid: a D_mean grain stops within its diameter below d/peak = 18.8 m/s.
  const Model m = model_of("");
  EXPECT_NEAR(m.d_mean / m.peak_per_speed_top, 2e-4 * std::sqrt(k) / 0.74485, 1e-3);
  EXPECT_DOUBLE_EQ(m.peak_per_speed_bottom, peak_overlap_per_speed(m.bottom, 1.0));
}

TEST(Model, TimeStepPastTheStabilityLimitIsRefusedNamingFileLineKeyAndLimit) {
  // k_hat = 1e5: k = 4.905e9 s^-2, limit 2 / sqrt(2k) = 20.19 us.
  const double limit = 2.0 / std::sqrt(2.0 * 1e5 * 9.81 / 200e-6);
  EXPECT_NEAR(model_of("").dt_limit, limit, 1e-12 * limit);
  const std::string toml = "[run]\nduration = 1\ndt = 3e-5\n";
  std::string message;
  try {
    model_of(toml);
  } catch (const SceneError& e) {
    message = e.what();
  }
  ASSERT_FALSE(message.empty()) << "run.dt = 30 us past the limit must throw SceneError";
  EXPECT_NE(message.find("test.toml:3: run.dt"), std::string::npos) << message;
  EXPECT_NE(message.find(fmt6(limit)), std::string::npos) << message;
  // Just below the limit is accepted as given.
  const Model ok = model_of("[run]\ndt = 2e-5\n");
  EXPECT_DOUBLE_EQ(ok.dt, 2e-5);
}

}  // namespace
}  // namespace saltation
