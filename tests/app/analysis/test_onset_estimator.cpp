// The jump estimators (app/analysis/onset_estimator.h) on synthetic sweeps with the real data's
// grid (the lifetime plans' theta), seed count (4), cap (20 s) and noise (per-run live flux
// scattered by 7% + 2e-5, as the 250-1000 D runs near the onset scatter; more for short lives), in
// boxes of 250, 500 and 1000 D (and 2000 D on its plan's grid): they must not call a continuous
// onset a jump, must find a jump of many grains' flux, and must bound any jump they cannot resolve
// (one of a few grains' flux dies by chance as a continuous onset does). Populations die out with
// the lifetimes measured: they grow with the number of grains airborne, and one grain's flux per
// width falls as 1 / width.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "app/analysis/lifetime.h"
#include "app/analysis/onset_estimator.h"
#include "app/sweep/figures.h"

namespace saltation::sweep {
namespace {

const std::vector<double> kGrid = {0.003, 0.0035, 0.004, 0.0045, 0.005, 0.0055,
                                   0.006, 0.0065, 0.007, 0.008,  0.01};
constexpr int kSeeds = 4;
constexpr double kCap = 20;  // s at the target
constexpr double kInf = std::numeric_limits<double>::infinity();
// q~ of one airborne grain in 250 D, as measured: q~ / grains above h0 is 3.7e-4 in 250 D (theta =
// 0.008), 2.0e-4 in 500 D and 1.07e-4 in 1000 D (theta = 0.004-0.005), about 4e-4 x 250 D / width.
constexpr double kOneGrain250 = 4e-4;
// The lifetime of a small population, as measured: tau = exp(a + b n) with n grains airborne,
// fitted by `scripts/width-table.py --population` (likelihood of deaths against exposure) to the
// 19 cells of lifetime_w250, _w500 and _w1000 (its first 21 runs) with more than one grain
// airborne: a = -3.44, b = 1.13 (n = 4: 2.9 s; n = 6: 28 s).
constexpr double kLifeA = -3.44, kLifeB = 1.13;

// Either law: q = q0 + slope (theta - theta_c) from theta_c up, carried by n = q / kOneGrain
// grains that live exp(kLifeA + kLifeB n) on average (exponentially distributed): a small
// population dies by chance whether the onset is continuous (q0 = 0) or jumps (q0 > 0), so a jump
// whose flux is a few grains in a box looks continuous there. Below theta_c established
// saltation dies within 0.3 s.
struct Law {
  double q0, slope, theta_c;
};

std::vector<RunLifetime> runs_at(const Law& law, double theta, double width, std::mt19937_64& rng) {
  std::vector<RunLifetime> runs;
  const double kOneGrain = kOneGrain250 * 250 / width;
  const double q = law.q0 + law.slope * (theta - law.theta_c);
  const bool exists = theta >= law.theta_c && q > 0;
  const double tau = !exists ? 0.3 : std::exp(kLifeA + kLifeB * q / kOneGrain);
  std::exponential_distribution<double> death(1 / tau);
  std::normal_distribution<double> unit;
  const LiveWindow w;
  for (int s = 0; s < kSeeds; ++s) {
    RunLifetime r;
    const double t = death(rng);
    r.censored = t > kCap;
    r.lifetime = std::min(t, kCap);
    r.live_seconds = r.censored ? kCap - w.skip : r.lifetime - w.skip - w.tail;
    if (exists && r.live_seconds >= w.min_length) {
      const double sigma = (0.07 * q + 2e-5) * std::sqrt((kCap - w.skip) / r.live_seconds);
      r.live_q = q + sigma * unit(rng);
      r.live_error = r.live_seconds >= 2 * w.block ? sigma : kNaN;  // as run_lifetime: 2 blocks
      r.airborne = q / kOneGrain;
    } else {
      r.live_seconds = 0;
    }
    runs.push_back(r);
  }
  return runs;
}

std::vector<LivePoint> sweep(const Law& law, double width, std::mt19937_64& rng,
                             std::vector<Cell>* cells = nullptr,
                             const std::vector<double>& grid = kGrid) {
  std::vector<LivePoint> points;
  for (double theta : grid) {
    const std::vector<RunLifetime> runs = runs_at(law, theta, width, rng);
    const PooledFlux p = pool_live(runs);
    std::vector<Observation> life;
    for (const RunLifetime& r : runs) life.push_back({r.lifetime, r.censored});
    points.push_back({theta, p.mean, p.error, p.airborne, survival(life).tau_hi, p.runs, kSeeds});
    if (cells) {
      // What the retired estimator saw: a run is "sustained" when it was alive at the cap.
      Cell c;
      c.branch = "down";
      c.theta = theta;
      c.runs = kSeeds;
      std::vector<double> q;
      for (const RunLifetime& r : runs)
        if (r.censored && std::isfinite(r.live_q)) q.push_back(r.live_q);
      c.sustained = static_cast<int>(q.size());
      if (!q.empty()) {
        double m = 0, ss = 0;
        for (double v : q) m += v;
        m /= static_cast<double>(q.size());
        for (double v : q) ss += (v - m) * (v - m);
        c.q_mean = m;
        c.q_err = q.size() > 1 ? std::sqrt(ss / (q.size() - 1.0) / q.size()) : 0.07 * m + 2e-5;
      }
      cells->push_back(c);
    }
  }
  return points;
}

struct Tally {
  int continuous = 0, jump = 0, unknown = 0, n = 0;
  std::vector<double> bounds;  // the bound on a jump of each sweep that has one
  double bound_quantile(double q) const {
    std::vector<double> b = bounds;
    std::sort(b.begin(), b.end());
    return b.empty() ? kNaN : b[static_cast<std::size_t>(q * static_cast<double>(b.size() - 1))];
  }
};

// The boxes of the finite-size test: 250, 500 and 1000 D on the plans' grid, and the 2000 D box on
// its own (lifetime_w2000: the five theta nearest the 1000 D box's stop).
struct Box {
  double width;
  std::vector<double> grid;
};
const std::vector<Box> kThreeBoxes = {{250, kGrid}, {500, kGrid}, {1000, kGrid}};
const std::vector<Box> kFourBoxes = {
    {250, kGrid}, {500, kGrid}, {1000, kGrid}, {2000, {0.003, 0.0035, 0.004, 0.0045, 0.005}}};

// The finite-size verdict over the boxes, n times.
Tally run_many(const Law& law, int n, std::uint64_t seed,
               const std::vector<Box>& design = kThreeBoxes) {
  std::mt19937_64 rng(seed);
  Tally t;
  for (int k = 0; k < n; ++k) {
    std::vector<BoxOnset> boxes;
    for (const Box& b : design) {
      const LiveOnset o = live_onset(sweep(law, b.width, rng, nullptr, b.grid));
      if (o.verdict == OnsetVerdict::kMeasured)
        boxes.push_back({b.width, o.q_stop, o.q_stop_error, o.grid_spread});
    }
    const FiniteSizeOnset f = finite_size_onset(boxes);
    ++t.n;
    t.continuous += f.verdict == FiniteSizeVerdict::kContinuous;
    t.jump += f.verdict == FiniteSizeVerdict::kJump;
    t.unknown += f.verdict == FiniteSizeVerdict::kCannotTell;
    if (std::isfinite(f.jump_bound)) t.bounds.push_back(f.jump_bound);
  }
  return t;
}

TEST(OnsetEstimator, AContinuousOnsetIsNotCalledAJump) {
  // The laws the data fit (q~ = 0.39 (theta - 0.0034) through the surviving 250 D points; theta_0
  // = 0.0026 and 0.0030 from the 1000 D and 500 D live flux), with the zero moved across grid
  // steps so that it falls anywhere between two theta; in the three boxes measured so far and with
  // the 2000 D box on its own grid.
  for (const std::vector<Box>* design : {&kThreeBoxes, &kFourBoxes}) {
    for (double zero : {0.0026, 0.003, 0.0034, 0.0037, 0.0041, 0.0048}) {
      const Tally t = run_many({0, 0.39, zero}, 300, 11, *design);
      SCOPED_TRACE(std::to_string(design->size()) + " boxes, theta_0 = " + std::to_string(zero));
      // Hardly ever a jump, and where it cannot tell, the bound on a jump is well below the
      // 0.0012 the retired estimator reported.
      EXPECT_LE(t.jump, 0.05 * t.n);
      std::printf(
          "%zu boxes, theta_0 = %.4f: %d continuous, %d jump, %d not yet known of %d; bound on a "
          "jump: median %.2g, 90%% below %.2g\n",
          design->size(), zero, t.continuous, t.jump, t.unknown, t.n, t.bound_quantile(0.5),
          t.bound_quantile(0.9));
      // The jump the retired estimator reported for these boxes is excluded in 90% of sweeps.
      EXPECT_LT(t.bound_quantile(0.9), 0.0012);
    }
  }
}

TEST(OnsetEstimator, ATrueJumpIsFound) {
  // The size the retired estimator reported for the 500 D box, at theta_c on and between grid
  // points, and a larger one where the 1000 D box stops.
  for (const std::vector<Box>* design : {&kThreeBoxes, &kFourBoxes}) {
    for (const Law law : {Law{0.0012, 0.39, 0.006}, Law{0.0012, 0.39, 0.0062},
                          Law{0.0012, 0.39, 0.0049}, Law{0.002, 0.39, 0.0035}}) {
      const Tally t = run_many(law, 300, 12, *design);
      SCOPED_TRACE(std::to_string(design->size()) + " boxes, q0 = " + std::to_string(law.q0) +
                   ", theta_c = " + std::to_string(law.theta_c));
      std::printf(
          "%zu boxes, jump %.4f at theta_c = %.4f: %d jump, %d continuous, %d not yet "
          "known of %d\n",
          design->size(), law.q0, law.theta_c, t.jump, t.continuous, t.unknown, t.n);
      EXPECT_GE(t.jump, 0.9 * t.n);
      EXPECT_LE(t.continuous, 0.05 * t.n);
    }
  }
}

TEST(OnsetEstimator, ASmallJumpIsBoundedButNotResolved) {
  // A jump of a few grains' flux in these boxes (0.0005 is 1.25 grains in 250 D, 5 in 1000 D)
  // dies by chance as a continuous onset does: the verdict is often "continuous" or "not yet
  // known", never a reason to exclude such a jump. What holds is the bound: any jump is below
  // jump_bound, which covers the true jump in 95% of the sweeps or more.
  for (const std::vector<Box>* design : {&kThreeBoxes, &kFourBoxes}) {
    for (double q0 : {0.0003, 0.0005, 0.0008}) {
      const Tally t = run_many({q0, 0.39, 0.0035}, 300, 21, *design);
      SCOPED_TRACE(std::to_string(design->size()) + " boxes, q0 = " + std::to_string(q0));
      const auto covered =
          std::count_if(t.bounds.begin(), t.bounds.end(), [&](double b) { return b >= q0; });
      std::printf(
          "%zu boxes, jump %.4f: %d jump, %d continuous, %d not yet known of %d; the "
          "bound covers it in %ld\n",
          design->size(), q0, t.jump, t.continuous, t.unknown, t.n, static_cast<long>(covered));
      EXPECT_GE(static_cast<double>(covered), 0.95 * t.n);
    }
  }
}

TEST(OnsetEstimator, OneBoxBoundsTheJumpFromAbove) {
  // The live flux at theta_alive (+ 2 sigma) lies above a true jump in 95% of the sweeps. The line
  // at theta_dead (- 2 sigma) lies below it only when the jump's flux is many grains: a jump of
  // 3e-4 (1.5 grains in 500 D) stops above theta_c by chance, where the line is above the jump,
  // so the one-box sentence claims no lower bound.
  for (double width : {500.0, 1000.0}) {
    for (double q0 : {3e-4, 0.0012}) {
      std::mt19937_64 rng(13);
      int n = 0, below = 0, above = 0;
      for (int k = 0; k < 300; ++k) {
        const LiveOnset o = live_onset(sweep({q0, 0.39, 0.006}, width, rng));
        if (o.verdict != OnsetVerdict::kMeasured) continue;
        ++n;
        below += o.q_dead - 2 * o.q_dead_error <= q0;
        above += o.jump_upper >= q0;
      }
      SCOPED_TRACE(std::to_string(width) + " D, q0 = " + std::to_string(q0));
      EXPECT_GE(n, 230);
      EXPECT_GE(above, 0.95 * n);
      if (q0 > 1e-3) EXPECT_GE(below, 0.95 * n);
      if (q0 < 1e-3 && width == 500) EXPECT_LT(below, 0.9 * n);
    }
  }
}

TEST(OnsetEstimator, TheRetiredExtrapolationCallsAContinuousOnsetAJump) {
  // Why jump_at_onset is no longer a headline: with "sustained" meaning "alive at the cap", the
  // continuous law's finite lifetimes push the bracket up, and the law fixed at its lower end
  // reports q~0 > 0 at 2 sigma or more in most 500 D sweeps (where it reported 0.0012). In 250 D
  // the continuous law lives to the cap at too few theta for its fit, as the real 250 D runs did.
  std::mt19937_64 rng(14);
  int old_jump = 0, n = 0;
  for (int k = 0; k < 200; ++k) {
    std::vector<Cell> cells;
    sweep({0, 0.39, 0.0034}, 500, rng, &cells);
    const JumpAtOnset j = jump_at_onset(cells, "down");
    ++n;
    old_jump += j.ok && j.sigmas >= 2;
  }
  EXPECT_GE(old_jump, 0.8 * n);
}

TEST(OnsetEstimator, FiniteSizeLawsByHand) {
  // q_stop halving with each doubling of the width: the continuous law exactly.
  FiniteSizeOnset f = finite_size_onset({{250, 8e-4, 5e-5}, {500, 4e-4, 5e-5}, {1000, 2e-4, 5e-5}});
  EXPECT_EQ(f.verdict, FiniteSizeVerdict::kContinuous);
  EXPECT_NEAR(f.continuous_c, 8e-4, 1e-12);
  EXPECT_NEAR(f.continuous_chi2, 0, 1e-12);
  // The same flux in every box: the jump law; c is the weighted mean, its error 5e-5 / sqrt(3).
  f = finite_size_onset({{250, 1e-3, 5e-5}, {500, 1e-3, 5e-5}, {1000, 1e-3, 5e-5}});
  EXPECT_EQ(f.verdict, FiniteSizeVerdict::kJump);
  EXPECT_NEAR(f.jump_c, 1e-3, 1e-12);
  EXPECT_NEAR(f.jump_c_error, 5e-5 / std::sqrt(3.0), 1e-12);
  // Errors too large to choose.
  f = finite_size_onset({{250, 8e-4, 5e-4}, {500, 6e-4, 5e-4}});
  EXPECT_EQ(f.verdict, FiniteSizeVerdict::kCannotTell);
  EXPECT_EQ(finite_size_onset({{250, 8e-4, 5e-5}}).verdict, FiniteSizeVerdict::kCannotTell);
}

TEST(OnsetEstimator, SaysWhenItCannotTell) {
  // Alive at the lowest theta of the grid: no bracket.
  std::vector<LivePoint> p;
  for (double t : kGrid) p.push_back({t, 0.39 * (t - 0.002), 5e-5, 1, kInf, 1, 4});
  LiveOnset o = live_onset(p);
  EXPECT_EQ(o.verdict, OnsetVerdict::kCannotTell);
  EXPECT_NE(live_onset_verdict(o).find("does not reach below"), std::string::npos);
  // Two living theta only.
  p = {{0.004, kNaN, kNaN, kNaN, 0.5, 0, 4},
       {0.005, 1e-3, 1e-4, 5, kInf, 4, 4},
       {0.006, 1.3e-3, 1e-4, 6, kInf, 4, 4}};
  o = live_onset(p);
  EXPECT_EQ(o.verdict, OnsetVerdict::kCannotTell);
  EXPECT_EQ(o.points, 2);
  // Nothing alive.
  EXPECT_EQ(live_onset({{0.004, kNaN, kNaN, kNaN, 0.5, 0, 4}}).verdict, OnsetVerdict::kCannotTell);
}

TEST(OnsetEstimator, ExactLineByHand) {
  // q = 0.4 (theta - 0.004) exactly at 0.005, 0.006, 0.007 with equal errors; dead at 0.0045.
  std::vector<LivePoint> p = {{0.0045, kNaN, kNaN, kNaN, 0.5, 0, 4},
                              {0.005, 4e-4, 2e-5, 2, kInf, 4, 4},
                              {0.006, 8e-4, 2e-5, 4, kInf, 4, 4},
                              {0.007, 1.2e-3, 2e-5, 6, kInf, 4, 4}};
  const LiveOnset o = live_onset(p);
  EXPECT_EQ(o.verdict, OnsetVerdict::kMeasured);
  EXPECT_NEAR(o.slope, 0.4, 1e-9);
  EXPECT_NEAR(o.theta_zero, 0.004, 1e-9);
  EXPECT_EQ(o.theta_dead, 0.0045);
  EXPECT_EQ(o.theta_alive, 0.005);
  EXPECT_NEAR(o.one_grain, 2e-4, 1e-12);
  EXPECT_NEAR(o.q_dead, 2e-4, 1e-9);  // the line at 0.0045: one grain's flux
  EXPECT_NEAR(o.n_dead, 1, 1e-6);
  EXPECT_NEAR(o.jump_upper, 4e-4 + 2 * 2e-5, 1e-12);
  // A line that reaches 0 above a living theta misfits (here: 0.4 (theta - 0.0055) exactly).
  p[1].q = -2e-4, p[2].q = 2e-4, p[3].q = 6e-4;
  EXPECT_EQ(live_onset(p).verdict, OnsetVerdict::kMisfit);
}

}  // namespace
}  // namespace saltation::sweep
