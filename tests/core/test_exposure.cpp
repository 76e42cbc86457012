// The exposed cap of a grain cut by h0 (wind.exposure): its share of the frontal area and the
// chord-weighted mean of a profile over it, against values worked out by hand and a converged
// integral of the log profile.
#include <gtest/gtest.h>

#include <cmath>

#include "core/bed.h"
#include "core/exposure.h"
#include "core/world.h"

using namespace saltation;

namespace {

constexpr double kR = 100e-6;  // m, the radius of a D_mean = 200 um grain

// The chord-weighted mean of profile(z) over the cap by the midpoint rule with n cells in
// z - h0 = H s^2 (s in [0, 1], H the cap height: the cells crowd towards the cut line, where the
// log profile and its shear vary fastest); converged to ~1e-8 for the log profile at n = 20000.
template <class Profile>
double converged_mean(double h, double r, double y, const Profile& profile, int n = 20000) {
  const double cap = r - h;
  double num = 0, den = 0;
  for (int k = 0; k < n; ++k) {
    const double s = (k + 0.5) / n;
    const double z = h + cap * s * s;                             // above the centre
    const double w = 2 * std::sqrt(r * r - z * z) * 2 * cap * s;  // chord x dz/ds
    num += w * profile(y + z);
    den += w;
  }
  return num / den;
}

}  // namespace

TEST(Exposure, FractionIsOneHalfAtTheCentreAndVanishesAtTheTop) {
  // f = (acos(q) - q sqrt(1 - q^2)) / pi with q = h/r.
  EXPECT_DOUBLE_EQ(exposed_fraction(0, kR), 0.5);  // half the disc above its centre line
  // q = 1/2: acos = pi/3, q sqrt(1 - q^2) = sqrt(3)/4, so f = 1/3 - sqrt(3)/(4 pi) = 0.19550...
  EXPECT_NEAR(exposed_fraction(0.5 * kR, kR), 1.0 / 3 - std::sqrt(3.0) / (4 * M_PI), 1e-15);
  EXPECT_EQ(exposed_fraction(kR, kR), 0.0);
  // q = 1 - e: acos(1 - e) = sqrt(2e)(1 + e/12 + 3e^2/160 + ...) and
  // q sqrt(1 - q^2) = sqrt(2e)(1 - e) sqrt(1 - e/2) = sqrt(2e)(1 - 5e/4 + 7e^2/32 + ...), so
  // f = 4 sqrt(2) e^(3/2) / (3 pi) (1 - 3e/20 + O(e^2)): a thin cap vanishes like its
  // height^(3/2), and the formula keeps its digits there (e = 1e-6: f ~ 6e-10).
  for (double e : {1e-2, 1e-4, 1e-6}) {
    const double q = (1 - e) * kR / kR, ee = 1 - q;  // the e the function sees
    const double f = exposed_fraction(q * kR, kR);
    const double series = 4 * std::sqrt(2.0) * std::pow(ee, 1.5) / (3 * M_PI) * (1 - 0.15 * ee);
    EXPECT_NEAR(f, series, (ee * ee + 1e-9) * f) << e;
  }
  // Decreasing in h, and the cap's own fraction is the same number.
  double previous = 0.5;
  for (int k = 1; k < 100; ++k) {
    const double h = k * kR / 100;
    const double f = exposed_fraction(h, kR);
    EXPECT_LT(f, previous);
    EXPECT_EQ(exposed_cap(h, kR).fraction, f);
    previous = f;
  }
}

TEST(Exposure, CapNodesLieInTheCapAndTheirWeightsSumToOne) {
  for (double q : {0.0, 0.3, 0.9, 0.999}) {
    const ExposedCap cap = exposed_cap(q * kR, kR);
    double sum = 0;
    for (int k = 0; k < ExposedCap::kNodes; ++k) {
      EXPECT_GT(cap.z[k], q * kR);
      EXPECT_LT(cap.z[k], kR);
      EXPECT_GT(cap.w[k], 0.0);
      sum += cap.w[k];
    }
    EXPECT_NEAR(sum, 1.0, 1e-15);
    // A uniform wind averages to itself.
    EXPECT_NEAR(cap_mean(cap, 0.0, [](double) { return 3.25; }), 3.25, 4e-15);
  }
  // The thinnest cap (h an ulp below r) still has its nodes and no NaN; at h = r there is none.
  const ExposedCap thin = exposed_cap(std::nextafter(kR, 0.0), kR);
  EXPECT_GT(thin.fraction, 0.0);
  EXPECT_LT(thin.fraction, 1e-20);
  EXPECT_NEAR(cap_mean(thin, 0.0, [](double) { return 1.0; }), 1.0, 1e-15);
  const ExposedCap none = exposed_cap(kR, kR);
  EXPECT_EQ(none.fraction, 0.0);
  EXPECT_EQ(cap_mean(none, 0.0, [](double) { return 1.0; }), 0.0);
}

TEST(Exposure, LinearProfileAveragesToItsValueAtTheCentroid) {
  // For u = b (z - h0) the chord-weighted mean is b (z_c - h0), z_c the segment's centroid:
  // int_h^r z 2 sqrt(r^2 - z^2) dz = [-(2/3)(r^2 - z^2)^(3/2)]_h^r = (2/3)(r^2 - h^2)^(3/2), so
  // z_c - y = (2/3)(r^2 - h^2)^(3/2) / A_exp, A_exp = pi r^2 f; for h = 0: 4 r / (3 pi).
  const double y = 7e-4, b = 2e4;  // 1/s
  for (double q : {0.0, 0.1, 0.5, 0.9, 0.99}) {
    SCOPED_TRACE("h/r = " + std::to_string(q));
    const double h = q * kR, h0 = y + h;
    const double area = M_PI * kR * kR * exposed_fraction(h, kR);
    const double zc = 2.0 / 3 * std::pow(kR * kR - h * h, 1.5) / area;
    if (q == 0) EXPECT_NEAR(zc, 4 * kR / (3 * M_PI), 1e-15);
    const double exact = b * (zc - h);
    const double mean = cap_mean(exposed_cap(h, kR), y, [&](double z) { return b * (z - h0); });
    EXPECT_NEAR(mean, exact, 1e-3 * exact);  // 5 nodes crowded at the cut: 4.5e-4 at worst
  }
}

TEST(Exposure, LogProfileMeansMatchAConvergedIntegral) {
  // The accuracy the quadrature's comment claims: u_eff to 3e-4, u'_eff to 6e-3, at y0 = D/30,
  // for radii D/4 to 3D/4 and caps from half the disc to a sliver.
  const double D = 2 * kR, y0 = D / 30, ustar_k = 1.66, y = 5e-4;
  for (double r : {0.5 * kR, kR, 1.5 * kR}) {
    for (double q : {0.0, 0.3, 0.7, 0.95}) {
      SCOPED_TRACE("r/D = " + std::to_string(r / D) + ", h/r = " + std::to_string(q));
      const double h0 = y + q * r;
      auto u = [&](double z) { return ustar_k * std::log1p((z - h0) / y0); };
      auto du = [&](double z) { return ustar_k / (z - h0 + y0); };
      const ExposedCap cap = exposed_cap(q * r, r);
      const double u_ref = converged_mean(q * r, r, y, u), du_ref = converged_mean(q * r, r, y, du);
      EXPECT_NEAR(cap_mean(cap, y, u), u_ref, 3e-4 * u_ref);
      EXPECT_NEAR(cap_mean(cap, y, du), du_ref, 6e-3 * du_ref);
    }
  }
}

TEST(Exposure, OnlyGrainsCutByTheBedHeightAreExposed) {
  // A resting grain on the wall makes h0 its own centre; the wind profile is the log profile.
  Scene sc = parse_scene(
      "[grains]\ncount = 0\n[trigger]\ncount = 0\n[wind]\nshields = 0.1\nfeedback = false\n"
      "[[grain]]\nx = 0.01\ny = 0.98e-4\n",
      "one.toml");
  Model m = resolve_model(sc);
  World w(m, make_bed(sc, m, ""));
  const WindProfile& wind = *w.wind();
  const double h0 = wind.h0(), r = kR;
  ASSERT_EQ(h0, 0.98e-4);
  Exposure e;
  EXPECT_FALSE(exposure_of(std::nextafter(h0, 1.0), r, wind, e)) << "centre above h0: in the flow";
  EXPECT_FALSE(exposure_of(h0 - r, r, wind, e)) << "top at h0: buried";
  EXPECT_FALSE(exposure_of(h0 - 2 * r, r, wind, e)) << "top below h0: buried";
  ASSERT_TRUE(exposure_of(h0, r, wind, e));
  EXPECT_DOUBLE_EQ(e.fraction, 0.5);
  // The means of the profile itself (u = (u*/kappa) ln(1 + (z - h0)/y0)) and the half disc's
  // centroid 4r/(3 pi) above h0.
  auto u = [&](double z) { return m.u_star / m.kappa * std::log1p((z - h0) / m.y0); };
  auto du = [&](double z) { return m.u_star / (m.kappa * (z - h0 + m.y0)); };
  EXPECT_NEAR(e.u, converged_mean(0, r, h0, u), 3e-4 * e.u);
  EXPECT_NEAR(e.dudy, converged_mean(0, r, h0, du), 6e-3 * e.dudy);
  EXPECT_NEAR(e.centroid, h0 + 4 * r / (3 * M_PI), 1e-3 * r);
  EXPECT_GT(e.centroid, h0);
  // A quarter of the radius into the bed: less area, slower wind.
  Exposure lower;
  ASSERT_TRUE(exposure_of(h0 - 0.25 * r, r, wind, lower));
  EXPECT_DOUBLE_EQ(lower.fraction, exposed_fraction(0.25 * r, r));
  EXPECT_LT(lower.u, e.u);
}
