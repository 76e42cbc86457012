// Lifetimes, live flux and survival statistics (app/analysis/lifetime.h) against values worked out
// by hand and, for the likelihood interval, its coverage on simulated exponential lifetimes.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "app/analysis/lifetime.h"

namespace saltation::sweep {
namespace {

constexpr double kDt = 0.01;  // output interval

// q~ = q while t < t_stop (airborne grains above h0), then stopped, sampled every kDt to t_end.
std::vector<Sample> series(double t_end, double t_stop, double q, int airborne) {
  std::vector<Sample> s;
  for (int k = 0; k * kDt <= t_end + 1e-9; ++k) {
    Sample x;
    x.t = k * kDt;
    const bool alive = x.t < t_stop - 1e-9;
    x.q_tilde = alive ? q : 0;
    x.airborne = alive ? airborne : 0;
    s.push_back(x);
  }
  return s;
}

TEST(Lifetime, AStoppedRunLivesFromTheTargetToTheStop) {
  const RunLifetime r = run_lifetime(series(9.5, 9.0, 0.002, 5), 4.0, 1e-4);
  EXPECT_NEAR(r.lifetime, 5.0, 1e-9);
  EXPECT_FALSE(r.censored);
  // Live window: 0.5 s after the target to 0.5 s before the stop.
  EXPECT_NEAR(r.live_seconds, 4.0, 1e-9);
  EXPECT_DOUBLE_EQ(r.live_q, 0.002);
  EXPECT_DOUBLE_EQ(r.airborne, 5.0);
  EXPECT_NEAR(r.live_error, 0.0, 1e-15);  // a constant flux
}

TEST(Lifetime, ARunStillGoingAtTheEndIsCensored) {
  const RunLifetime r = run_lifetime(series(25.0, 1e9, 0.001, 3), 5.0, 1e-4);
  EXPECT_NEAR(r.lifetime, 20.0, 1e-9);
  EXPECT_TRUE(r.censored);
  EXPECT_NEAR(r.live_seconds, 19.5, 1e-9);  // no decay to leave out at the end
}

TEST(Lifetime, AFluxThatStoppedBeforeTheTargetLivedZeroAndHasNoLiveFlux) {
  const RunLifetime r = run_lifetime(series(6.0, 3.0, 0.001, 3), 5.0, 1e-4);
  EXPECT_EQ(r.lifetime, 0.0);
  EXPECT_FALSE(r.censored);
  EXPECT_EQ(r.live_seconds, 0.0);
  EXPECT_TRUE(std::isnan(r.live_q));
}

TEST(Lifetime, AShortLifeGivesNoLiveFlux) {
  // 1.2 s of life leaves 0.2 s between the skip and the tail: less than the 0.5 s minimum.
  const RunLifetime r = run_lifetime(series(8.0, 6.2, 0.001, 3), 5.0, 1e-4);
  EXPECT_NEAR(r.lifetime, 1.2, 1e-9);
  EXPECT_TRUE(std::isnan(r.live_q));
}

TEST(Lifetime, TheStopRuleIsTheRunsOwn) {
  // A flux below stop_flux with a grain still above h0 has not stopped.
  std::vector<Sample> s = series(10.0, 6.0, 0.001, 2);
  for (Sample& x : s)
    if (x.t >= 6.0 - 1e-9 && x.t < 7.0 - 1e-9) x.airborne = 1;
  EXPECT_NEAR(run_lifetime(s, 4.0, 1e-4).lifetime, 3.0, 1e-9);
}

TEST(Survival, ExponentialMaximumLikelihoodWithCensoring) {
  // Deaths at 1, 2, 4 and one run censored at 3: tau = (1 + 2 + 3 + 4) / 3.
  const Survival s = survival({{1, false}, {2, false}, {3, true}, {4, false}});
  EXPECT_EQ(s.deaths, 3);
  EXPECT_DOUBLE_EQ(s.exposure, 10.0);
  EXPECT_DOUBLE_EQ(s.tau, 10.0 / 3);
  // The interval's ends are where twice the log-likelihood has dropped by 3.84.
  auto l = [](double tau) { return -3 * std::log(tau) - 10 / tau; };
  EXPECT_NEAR(2 * (l(s.tau) - l(s.tau_lo)), 3.841458820694124, 1e-9);
  EXPECT_NEAR(2 * (l(s.tau) - l(s.tau_hi)), 3.841458820694124, 1e-9);
  EXPECT_LT(s.tau_lo, s.tau);
  EXPECT_GT(s.tau_hi, s.tau);
}

TEST(Survival, NoDeathGivesALowerBoundOnly) {
  const Survival s = survival({{20, true}, {20, true}});
  EXPECT_TRUE(std::isinf(s.tau));
  EXPECT_TRUE(std::isinf(s.tau_hi));
  EXPECT_NEAR(s.tau_lo, 40 / 1.920729410347062, 1e-9);
  EXPECT_TRUE(std::isnan(s.km_median));
  EXPECT_EQ(s.longest, 20);
}

TEST(Survival, KaplanMeierMedian) {
  // S: 4/5 after t = 1, x 3/4 after t = 2 (the run censored at 2 was at risk), x 1/2 after 3.
  const Survival s = survival({{1, false}, {2, false}, {2, true}, {3, false}, {4, true}});
  EXPECT_EQ(s.km_median, 3.0);
  // Half the runs died at once: the median is that time.
  EXPECT_EQ(survival({{1, false}, {1, false}, {5, true}, {5, true}}).km_median, 1.0);
}

TEST(Survival, ZeroLifetimesAreFlooredAtTheResolution) {
  const Survival s = survival({{0, false}, {0, false}}, 0.01);
  EXPECT_DOUBLE_EQ(s.tau, 0.01);
  EXPECT_GT(s.tau_hi, s.tau);
}

TEST(Survival, TheIntervalCoversTheTrueLifetime) {
  // 8 runs with exponential lifetimes (tau = 4 s) capped at 10 s, 4000 times: the 95% interval
  // of the profile likelihood should hold the true tau about 95% of the time.
  std::mt19937_64 rng(7);
  std::exponential_distribution<double> life(1 / 4.0);
  int covered = 0, trials = 4000;
  for (int k = 0; k < trials; ++k) {
    std::vector<Observation> obs;
    for (int i = 0; i < 8; ++i) {
      const double t = life(rng);
      obs.push_back(t > 10 ? Observation{10, true} : Observation{t, false});
    }
    const Survival s = survival(obs, 1e-9);
    covered += s.tau_lo <= 4.0 && 4.0 <= s.tau_hi;
  }
  const double coverage = static_cast<double>(covered) / trials;
  EXPECT_GT(coverage, 0.93);
  EXPECT_LT(coverage, 0.97);
}

TEST(PoolLive, WeighsRunsByTheirLiveSeconds) {
  RunLifetime a, b, dead;
  a.live_q = 0.001, a.live_error = 1e-4, a.live_seconds = 1, a.airborne = 2;
  b.live_q = 0.002, b.live_error = 1e-4, b.live_seconds = 3, b.airborne = 6;
  dead.lifetime = 0;  // no live window: left out
  const PooledFlux p = pool_live({a, b, dead});
  EXPECT_EQ(p.runs, 2);
  EXPECT_DOUBLE_EQ(p.seconds, 4);
  EXPECT_DOUBLE_EQ(p.mean, 0.00175);
  EXPECT_DOUBLE_EQ(p.airborne, 5.0);
  // Scatter: sqrt(n / (n - 1) sum w^2 (q - mean)^2) / sum w = sqrt(2 (0.75^2 + 9 0.25^2)) 1e-3 / 4.
  // Propagated: sqrt(1 + 9) 1e-4 / 4 = 7.9e-5, smaller.
  EXPECT_NEAR(p.error, 0.000375, 1e-12);
  EXPECT_TRUE(std::isnan(pool_live({dead}).mean));
}

}  // namespace
}  // namespace saltation::sweep

namespace saltation::sweep {
namespace {

// Lifetimes drawn from the settling law, 16 seeds at 6 theta below theta_c, capped at 40 s.
std::vector<ThetaLifetimes> law_sample(std::mt19937_64& rng, double t0, double tc, double p) {
  std::vector<ThetaLifetimes> data;
  for (double theta : {0.003, 0.004, 0.005, 0.0055, 0.006, 0.0065}) {
    std::exponential_distribution<double> life(1 / (t0 * std::pow(theta / (tc - theta), p)));
    ThetaLifetimes d{theta, {}};
    for (int s = 0; s < 16; ++s) {
      const double t = life(rng);
      d.lifetimes.push_back(t > 40 ? Observation{40, true} : Observation{t, false});
    }
    data.push_back(d);
  }
  return data;
}

TEST(LifetimeLaw, RecoversTheLawWithHonestIntervals) {
  std::mt19937_64 rng(21);
  int p_covered = 0, tc_covered = 0, n = 40;
  double p_sum = 0;
  for (int k = 0; k < n; ++k) {
    const LifetimeLawFit f = fit_lifetime_law(law_sample(rng, 0.5, 0.007, 1.5));
    ASSERT_TRUE(f.ok) << f.message;
    p_covered += f.p_lo <= 1.5 && 1.5 <= f.p_hi;
    tc_covered += f.theta_c_lo <= 0.007 && 0.007 <= f.theta_c_hi;
    p_sum += f.p;
  }
  std::printf("p: mean %.3f, 95%% interval held 1.5 in %d of %d; theta_c's held 0.007 in %d\n",
              p_sum / n, p_covered, n, tc_covered);
  // 95% profile intervals on a grid: allow for the grid and for 40 samples.
  EXPECT_GE(p_covered, 0.85 * n);
  EXPECT_GE(tc_covered, 0.85 * n);
  EXPECT_NEAR(p_sum / n, 1.5, 0.2);
}

TEST(LifetimeLaw, ThetaCIsBoundedBelowByTheHighestDeathOnly) {
  // Deaths up to 0.005, runs alive at the cap from 0.006: theta_c may lie anywhere above 0.005,
  // also below the highest theta of the data.
  std::vector<ThetaLifetimes> data = {{0.003, {{0.3, false}, {0.4, false}, {0.2, false}}},
                                      {0.004, {{0.9, false}, {1.4, false}, {0.6, false}}},
                                      {0.005, {{3.0, false}, {5.0, false}, {40, true}}},
                                      {0.006, {{40, true}, {40, true}, {40, true}}},
                                      {0.007, {{40, true}, {40, true}, {40, true}}}};
  const LifetimeLawFit f = fit_lifetime_law(data);
  ASSERT_TRUE(f.ok) << f.message;
  EXPECT_GT(f.theta_c, 0.005);
  EXPECT_GE(f.theta_c_lo, 0.005);
  EXPECT_LT(f.theta_c_lo, 0.007);
  EXPECT_EQ(f.deaths, 8);
  // Too few deaths.
  EXPECT_FALSE(fit_lifetime_law({{0.003, {{0.3, false}}}, {0.004, {{40, true}}}}).ok);
}

}  // namespace
}  // namespace saltation::sweep
