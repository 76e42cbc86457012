// The Verlet neighbour list: every pair closer than (d_i + d_j)/2 + skin (minimum image in x),
// each once, none of two frozen grains, and a rebuild as soon as a grain has moved more than
// skin/2 (so no contact is ever missed).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "core/bed.h"
#include "core/grains.h"
#include "core/model.h"
#include "core/neighbors.h"
#include "core/scene.h"
#include "core/world.h"

namespace saltation {
namespace {

constexpr double kD = 200e-6;  // m
constexpr double kRho = 2650;  // kg/m^3

using PairSet = std::set<std::pair<std::uint32_t, std::uint32_t>>;

// A random polydisperse set in a width x height (D) box: `frozen` floor grains along the bottom,
// then mobile grains anywhere, with some forced against x = 0 and x = L_x and a few just outside
// the walls in y (grains may stray there before a guard stops a run).
Grains random_grains(double width, double height, int frozen, int mobile, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  auto diameter = [&] { return kD * (0.5 + u(rng)); };  // 0.5 .. 1.5 D
  Grains g;
  for (int i = 0; i < frozen; ++i)
    g.add(u(rng) * width * kD, 0.5 * kD * u(rng), 0, 0, diameter(), kRho, true);
  for (int i = 0; i < mobile; ++i) {
    double x = u(rng) * width * kD;
    if (i % 10 == 1) x = 0.6 * kD * u(rng);                       // near x = 0
    if (i % 10 == 2) x = width * kD - 0.6 * kD * u(rng) - 1e-12;  // near x = L_x
    double y = u(rng) * height * kD;
    if (i % 50 == 3) y = -0.3 * kD * u(rng);               // below the bottom wall
    if (i % 50 == 4) y = height * kD + 0.3 * kD * u(rng);  // above the top wall
    if (i % 10 == 5) y = 0.8 * kD * u(rng);                // among the frozen grains
    g.add(x, y, 0, 0, diameter(), kRho, false);
  }
  return g;
}

// All pairs within reach, by brute force over all pairs with the minimum image.
PairSet brute_force_pairs(const Grains& g, double width, double skin) {
  PairSet out;
  for (std::uint32_t i = 0; i < g.size(); ++i) {
    for (std::uint32_t j = i + 1; j < g.size(); ++j) {
      if (g.is_fixed(i) && g.is_fixed(j)) continue;
      const double dx = periodic_dx(g.x[j] - g.x[i], width), dy = g.y[j] - g.y[i];
      const double reach = 0.5 * (g.d[i] + g.d[j]) + skin;
      if (dx * dx + dy * dy < reach * reach) out.insert({i, j});
    }
  }
  return out;
}

void expect_complete_list(double width_d, double height_d, int frozen, int mobile,
                          std::uint64_t seed) {
  SCOPED_TRACE("box " + std::to_string(width_d) + " x " + std::to_string(height_d) + " D, seed " +
               std::to_string(seed));
  const double width = width_d * kD, height = height_d * kD, skin = 0.3 * kD;
  const Grains g = random_grains(width_d, height_d, frozen, mobile, seed);
  NeighborList list(width, height, skin);
  list.rebuild(g);

  PairSet seen;
  for (const Pair& p : list.mobile_pairs()) {
    EXPECT_LT(p.i, p.j);
    EXPECT_FALSE(g.is_fixed(p.i) || g.is_fixed(p.j))
        << p.i << "-" << p.j << " is not mobile-mobile";
    EXPECT_TRUE(seen.insert({p.i, p.j}).second) << "pair " << p.i << "-" << p.j << " twice";
  }
  for (const Pair& p : list.fixed_pairs()) {
    EXPECT_LT(p.i, p.j);
    EXPECT_TRUE(g.is_fixed(p.i)) << "fixed pair " << p.i << "-" << p.j << ": i must be frozen";
    EXPECT_FALSE(g.is_fixed(p.j)) << "frozen-frozen pair " << p.i << "-" << p.j;
    EXPECT_TRUE(seen.insert({p.i, p.j}).second) << "pair " << p.i << "-" << p.j << " twice";
  }
  const PairSet expected = brute_force_pairs(g, width, skin);
  ASSERT_GT(expected.size(), 100u);
  // Every pair within reach is listed ...
  long missing = 0, across = 0;
  for (const auto& p : expected) {
    if (!seen.count(p)) {
      if (++missing <= 10) ADD_FAILURE() << "missing pair " << p.first << "-" << p.second;
    }
    across += std::abs(g.x[p.second] - g.x[p.first]) > 0.5 * width;  // only via the periodic image
  }
  EXPECT_EQ(missing, 0);
  EXPECT_GT(across, 0) << "the set must test pairs across x = 0 / x = L_x";
  // ... and nothing else.
  for (const auto& p : seen)
    EXPECT_TRUE(expected.count(p)) << "pair out of reach " << p.first << "-" << p.second;
}

TEST(Neighbor, ListHoldsEveryPairWithinReachOnceInAWideBox) {
  for (std::uint64_t seed : {1, 2, 3}) expect_complete_list(250, 40, 200, 2000, seed);
}

TEST(Neighbor, ListHoldsEveryPairWithinReachInANarrowBox) {
  // 5 D wide: fewer than 3 cell columns, so the grid falls back to a single column.
  for (std::uint64_t seed : {4, 5}) expect_complete_list(5, 60, 4, 300, seed);
  // 8 D wide: a few columns, each the neighbour of the others through the periodic boundary.
  for (std::uint64_t seed : {6, 7}) expect_complete_list(8, 60, 6, 400, seed);
}

TEST(Neighbor, ListHoldsEveryPairWithinReachInABoxOfThreeColumns) {
  // 6 D wide: three columns (cells are at least 1.8 D wide), where a column's two neighbours are
  // each other's too and the stencil's wrap-around shift decides the image.
  for (std::uint64_t seed : {8, 9, 10}) expect_complete_list(6, 60, 5, 350, seed);
}

TEST(Neighbor, StaleOnlyAfterSomeGrainMovedMoreThanHalfTheSkin) {
  const double width = 50 * kD, skin = 0.3 * kD;
  const Grains g = random_grains(50, 20, 10, 100, 11);
  NeighborList list(width, 20 * kD, skin);
  list.rebuild(g);
  EXPECT_FALSE(list.stale());
  // Displacements accumulate per grain; several grains each below skin/2 keep the list valid.
  list.moved(20, 0.3 * skin, 0);
  list.moved(21, 0, -0.45 * skin);
  list.moved(22, 0.3 * skin, 0.3 * skin);  // |d| = 0.42 skin
  list.moved(20, 0.15 * skin, 0);          // 0.45 skin in all
  EXPECT_FALSE(list.stale());
  list.moved(20, 0.06 * skin, 0);  // 0.51 skin
  EXPECT_TRUE(list.stale());
  list.rebuild(g);
  EXPECT_FALSE(list.stale()) << "a rebuild resets the displacement record";
  list.moved(30, -0.36 * skin, 0.36 * skin);  // |d| = 0.509 skin, diagonally
  EXPECT_TRUE(list.stale());
}

TEST(Neighbor, StaleWhenADisplacementIsNaN) {
  const Grains g = random_grains(50, 20, 10, 100, 12);
  NeighborList list(50 * kD, 20 * kD, 0.3 * kD);
  list.rebuild(g);
  list.moved(40, std::numeric_limits<double>::quiet_NaN(), 0);
  EXPECT_TRUE(list.stale());
  list.rebuild(g);
  list.moved(41, 0, std::numeric_limits<double>::quiet_NaN());
  EXPECT_TRUE(list.stale());
}

TEST(Neighbor, WorldRebuildsTheListTheStepAGrainPassesHalfTheSkin) {
  // One free grain at constant velocity (no gravity, no wind): the list is rebuilt at the first
  // step whose accumulated displacement exceeds skin/2, and not before.
  const Scene scene = parse_scene(
      "[run]\ngravity = 0\n[domain]\nwidth = 40\nheight = 40\n[grains]\ncount = 0\n"
      "[trigger]\ncount = 0\n[[grain]]\nx = 0.004\ny = 0.004\nvx = 0.7\nvy = 0.2\n",
      "test.toml");
  const Model model = resolve_model(scene);
  World w(model, make_bed(scene, model, ""));
  const double half_skin = 0.5 * model.skin;
  double x_prev = w.grains().x[0], y_prev = w.grains().y[0];
  double moved = 0;  // since the last build
  long builds = w.neighbors().builds(), rebuilt = 0;
  for (int n = 0; n < 2000; ++n) {
    w.step();
    const double dx = periodic_dx(w.grains().x[0] - x_prev, model.width);
    const double dy = w.grains().y[0] - y_prev;
    x_prev = w.grains().x[0];
    y_prev = w.grains().y[0];
    const double before = moved;
    moved += std::hypot(dx, dy);  // a straight line: distances add up
    if (w.neighbors().builds() != builds) {
      EXPECT_GT(moved, half_skin) << "rebuilt too early at step " << n;
      EXPECT_LE(before, half_skin) << "rebuilt too late at step " << n;
      builds = w.neighbors().builds();
      moved = 0;
      ++rebuilt;
    } else {
      EXPECT_LE(moved, half_skin * (1 + 1e-12)) << "not rebuilt at step " << n;
    }
  }
  EXPECT_GT(rebuilt, 5);
}

}  // namespace
}  // namespace saltation

namespace saltation {
namespace {

// The dilute phase: fast grains leave the Verlet list and are paired again at every step; after
// any sequence of moves that leaves the list fresh, every contact is listed exactly once.
TEST(Neighbor, DilutePhaseMissesNoContactAsItsGrainsFlyThroughTheBed) {
  for (std::uint64_t seed : {4, 5, 6}) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const double width_d = 120, height_d = 30, width = width_d * kD, skin = 0.3 * kD;
    Grains g = random_grains(width_d, height_d, 100, 900, seed);
    std::mt19937_64 rng(seed + 100);
    std::uniform_real_distribution<double> u(-1, 1);
    for (std::size_t i = g.n_fixed; i < g.size(); ++i)
      if (i % 15 == 0) g.vx[i] = 5.0, g.vy[i] = 0.5 * u(rng);  // one grain in 15 is fast
    NeighborList list(width, height_d * kD, skin);
    list.set_dilute_speed(1.0);
    list.rebuild(g);
    ASSERT_GT(list.dilute_grains(), 50u);
    int refreshed = 0;
    for (int step = 0; step < 60; ++step) {
      // Slow grains creep (a tenth of the skin per 10 steps), fast ones jump up to 3 D.
      for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
        const bool fast = g.vx[i] > 1;
        const double dx = (fast ? 3 * kD : 0.01 * skin) * u(rng);
        const double dy = (fast ? 1 * kD : 0.01 * skin) * u(rng);
        list.moved(i, dx, dy);
        g.x[i] = std::fmod(g.x[i] + dx + width, width);
        g.y[i] += dy;
      }
      if (list.stale()) {
        list.rebuild(g);
      } else {
        list.refresh(g);
        ++refreshed;
      }
      PairSet seen;
      for (const Pair& p : list.mobile_pairs()) {
        ASSERT_LT(p.i, p.j);
        ASSERT_FALSE(g.is_fixed(p.i));
        ASSERT_TRUE(seen.insert({p.i, p.j}).second) << "pair twice " << p.i << "-" << p.j;
      }
      for (const Pair& p : list.fixed_pairs()) {
        ASSERT_TRUE(g.is_fixed(p.i) && !g.is_fixed(p.j));
        ASSERT_TRUE(seen.insert({p.i, p.j}).second) << "pair twice " << p.i << "-" << p.j;
      }
      long missing = 0;
      for (const auto& p : brute_force_pairs(g, width, 0.0))  // the contacts now
        missing += !seen.count(p);
      ASSERT_EQ(missing, 0) << "step " << step;
    }
    EXPECT_GT(refreshed, 40);  // the fast grains' jumps did not make the list stale
  }
}

TEST(Neighbor, WithoutADiluteSpeedTheListIsThePlainVerletList) {
  const double width = 120 * kD, skin = 0.3 * kD;
  Grains g = random_grains(120, 30, 100, 900, 7);
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) g.vx[i] = 5.0;
  NeighborList plain(width, 30 * kD, skin), off(width, 30 * kD, skin);
  off.set_dilute_speed(std::numeric_limits<double>::infinity());
  plain.rebuild(g);
  off.rebuild(g);
  EXPECT_EQ(off.dilute_grains(), 0u);
  ASSERT_EQ(plain.mobile_pairs().size(), off.mobile_pairs().size());
  for (std::size_t k = 0; k < plain.mobile_pairs().size(); ++k) {
    EXPECT_EQ(plain.mobile_pairs()[k].i, off.mobile_pairs()[k].i);
    EXPECT_EQ(plain.mobile_pairs()[k].j, off.mobile_pairs()[k].j);
  }
}

}  // namespace
}  // namespace saltation

namespace saltation {
namespace {

// The step records every grain's displacement in one sweep (World::move_grains): it must say
// stale exactly when the grain-by-grain record does, dilute grains not counting, NaN counting.
TEST(Neighbor, TheStepsSweepMarksTheListStaleWhenTheGrainByGrainRecordDoes) {
  const double width = 120 * kD, skin = 0.3 * kD;
  Grains g = random_grains(120, 30, 100, 900, 8);
  for (std::size_t i = g.n_fixed; i < g.size(); i += 15) g.vx[i] = 5.0;  // dilute at a build
  NeighborList sweep(width, 30 * kD, skin), one(width, 30 * kD, skin);
  sweep.set_dilute_speed(1.0);
  one.set_dilute_speed(1.0);
  sweep.rebuild(g);
  one.rebuild(g);
  ASSERT_GT(sweep.dilute_grains(), 50u);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<double> sx(g.size()), sy(g.size());
  int stale = 0;
  for (int step = 0; step < 400; ++step) {
    for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
      const double reach = g.vx[i] > 1 ? 3 * kD : 0.02 * skin;  // dilute grains jump far
      sx[i] = reach * u(rng);
      sy[i] = reach * u(rng);
      one.moved(i, sx[i], sy[i]);
    }
    if (step == 250) sy[g.n_fixed + 7] = std::numeric_limits<double>::quiet_NaN();
    if (step == 250) one.moved(g.n_fixed + 7, 0, std::numeric_limits<double>::quiet_NaN());
    sweep.moved(g.n_fixed, g.size(), sx.data(), sy.data());
    ASSERT_EQ(sweep.stale(), one.stale()) << "step " << step;
    if (step == 250) EXPECT_TRUE(sweep.stale()) << "a NaN displacement makes the list stale";
    if (sweep.stale()) {
      ++stale;
      sweep.rebuild(g);
      one.rebuild(g);
    }
  }
  EXPECT_GT(stale, 3);
}

}  // namespace
}  // namespace saltation
