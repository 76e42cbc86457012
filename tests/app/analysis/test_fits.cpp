// The fits of the paper's laws: known parameters back from exact data, and on noisy data
// unbiased estimates whose reported uncertainties match their scatter.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "app/analysis/fits.h"

using namespace saltation::sweep;

namespace {

/// Fits `trials` noisy copies of `exact` (Gaussian noise of sd sigma, seeded) and checks the
/// estimates: their mean within 4 standard errors of the truth (plus `bias` x their scatter), and
/// the median reported uncertainty within `spread` of their scatter.
void check_noisy_fits(const std::function<FitResult(const std::vector<double>&)>& fit,
                      const std::vector<double>& exact, const std::vector<double>& sigma,
                      const std::vector<double>& truth, std::uint64_t seed, double bias,
                      double spread) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0, 1);
  const int trials = 400;
  const std::size_t np = truth.size();
  std::vector<std::vector<double>> est(np), unc(np);
  for (int k = 0; k < trials; ++k) {
    std::vector<double> y = exact;
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += sigma[i] * gauss(rng);
    const FitResult f = fit(y);
    ASSERT_TRUE(f.ok) << f.message;
    for (std::size_t i = 0; i < np; ++i)
      est[i].push_back(f.p(static_cast<Eigen::Index>(i))),
          unc[i].push_back(f.sigma(static_cast<Eigen::Index>(i)));
  }
  for (std::size_t i = 0; i < np; ++i) {
    double m = 0, ss = 0;
    for (double v : est[i]) m += v / trials;
    for (double v : est[i]) ss += (v - m) * (v - m);
    const double sd = std::sqrt(ss / (trials - 1));
    std::sort(unc[i].begin(), unc[i].end());
    const double median = unc[i][trials / 2];
    EXPECT_NEAR(m, truth[i], 4 * sd / std::sqrt(trials) + bias * sd) << "parameter " << i;
    EXPECT_NEAR(median / sd, 1.0, spread)
        << "parameter " << i << ": reported " << median << ", scatter " << sd;
  }
}

}  // namespace

TEST(Fit, FluxLawReturnsKnownParametersWithHonestUncertainties) {
  const double q0 = 0.01, a = 1.52, tc = 0.048, noise = 5e-4;
  std::vector<double> theta;
  for (double t = 0.05; t <= 0.2001; t += 0.01) theta.push_back(t);
  std::vector<double> sigma(theta.size(), noise), exact;
  for (double t : theta) exact.push_back(flux_law(t, q0, a, tc));
  // Exact data: the parameters themselves.
  const auto e = fit_flux(theta, exact, sigma);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NEAR(e.p(0), q0, 1e-9);
  EXPECT_NEAR(e.p(1), a, 1e-7);
  EXPECT_NEAR(e.p(2), tc, 1e-9);
  // Noisy data: unbiased, and the reported uncertainty matches the scatter of the estimates.
  check_noisy_fits([&](const std::vector<double>& y) { return fit_flux(theta, y, sigma); }, exact,
                   sigma, {q0, a, tc}, 11, 0.0, 0.15);
}

TEST(Fit, FluxLawAtAFixedOnsetIsExactOnExactDataAndRefusesTooFewPoints) {
  std::vector<double> x = {0.006, 0.008, 0.01, 0.015}, y, s(4, 1e-4);
  for (double t : x) y.push_back(flux_law(t, 0.003, 2.0, 0.004));
  const auto f = fit_flux_at(x, y, s, 0.004);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_NEAR(f.p(0), 0.003, 1e-12);
  EXPECT_NEAR(f.p(1), 2.0, 1e-9);
  EXPECT_EQ(f.dof, 2);
  EXPECT_LT(f.sigma(0), 1e-9);  // exact data: no scatter, no uncertainty
  // theta_c fixed elsewhere: the law cannot follow, the scatter says so.
  const auto g = fit_flux_at(x, y, s, 0.005);
  EXPECT_GT(g.sigma(0), 1e-7);
  EXPECT_FALSE(fit_flux_at({0.01}, {0.002}, {1e-4}, 0.004).ok);
}

TEST(Fit, SettlingLawReturnsKnownParametersWithHonestUncertainties) {
  const double t0 = 0.524, tc = 0.048, p = 1.5, rel = 0.05;
  const std::vector<double> theta = {0.030, 0.033, 0.036, 0.039, 0.041, 0.043, 0.044, 0.045, 0.046};
  std::vector<double> exact, sigma;
  for (double t : theta)
    exact.push_back(settling_law(t, t0, tc, p)), sigma.push_back(rel * exact.back());
  const auto e = fit_settling(theta, exact, sigma);
  ASSERT_TRUE(e.ok) << e.message;
  EXPECT_NEAR(e.p(0), t0, 1e-7);
  EXPECT_NEAR(e.p(1), tc, 1e-9);
  EXPECT_NEAR(e.p(2), p, 1e-7);
  // A nonlinear fit is slightly biased at this noise: a tenth of the scatter besides.
  check_noisy_fits([&](const std::vector<double>& y) { return fit_settling(theta, y, sigma); },
                   exact, sigma, {t0, tc, p}, 5, 0.1, 0.2);
}
