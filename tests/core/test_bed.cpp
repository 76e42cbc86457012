// The deposited bed: settled, disordered, on a rough floor, and reused from the cache.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/bed.h"
#include "core/neighbors.h"
#include "core/run.h"
#include "scratch.h"

using namespace saltation;
namespace fs = std::filesystem;
using saltation::testing::fresh_dir;
using saltation::testing::read_text;

namespace {

Scene small(const std::vector<std::string>& sets = {}) {
  return load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/test_small_bed.toml", sets);
}

}  // namespace

TEST(Bed, IsSettledOnARoughFloorWithTheRequestedGrains) {
  Scene sc = small();
  Model m = resolve_model(sc);
  BedInfo info;
  Grains g = make_bed(sc, m, "", &info);
  EXPECT_FALSE(info.from_cache);
  EXPECT_GT(info.settle_time, 0.0);
  EXPECT_EQ(g.mobile(), 120u);
  ASSERT_GT(g.n_fixed, 30u);  // one floor row of ~40 grains in 40 D
  for (std::size_t i = 0; i < g.n_fixed; ++i) EXPECT_DOUBLE_EQ(g.y[i], 0.5 * g.d[i]);
  for (std::size_t i = 0; i < g.size(); ++i) {
    EXPECT_EQ(g.vx[i], 0.0);
    EXPECT_GE(g.d[i], 0.5 * m.d_mean);
    EXPECT_LE(g.d[i], 1.5 * m.d_mean);
  }
  // Settled: overlaps are the tiny static ones of a bed under gravity (~ weight / k).
  NeighborList nl(m.width, m.height, 0.0);
  nl.rebuild(g);
  double worst = 0;
  for (const auto* list : {&nl.mobile_pairs(), &nl.fixed_pairs()})
    for (const Pair& p : *list) {
      const double dx = periodic_dx(g.x[p.j] - g.x[p.i], m.width), dy = g.y[p.j] - g.y[p.i];
      worst = std::max(worst, 0.5 * (g.d[p.i] + g.d[p.j]) - std::hypot(dx, dy));
    }
  EXPECT_LT(worst, 1e-3 * m.d_mean);
  // Disordered: the grains' heights are not a few lattice rows.
  double top = 0;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) top = std::max(top, g.y[i]);
  EXPECT_LT(top, 6 * m.d_mean);  // 120 grains in 40 D: about three layers above the floor
}

TEST(Bed, SameSceneReusesTheCachedBedAndAnotherSeedDoesNot) {
  const fs::path dir = fresh_dir("beds");
  Scene sc = small();
  Model m = resolve_model(sc);
  BedInfo first, second, other;
  Grains a = make_bed(sc, m, dir.string(), &first);
  Grains b = make_bed(sc, m, dir.string(), &second);
  EXPECT_FALSE(first.from_cache);
  EXPECT_TRUE(second.from_cache);
  EXPECT_EQ(first.cache_file, second.cache_file);
  EXPECT_EQ(a.x, b.x);  // bit for bit (hex floats in the file)
  EXPECT_EQ(a.y, b.y);
  EXPECT_EQ(a.d, b.d);
  EXPECT_EQ(a.n_fixed, b.n_fixed);
  Scene sc2 = small({"grains.bed_seed=99"});
  Grains c = make_bed(sc2, resolve_model(sc2), dir.string(), &other);
  EXPECT_FALSE(other.from_cache);
  EXPECT_NE(other.cache_file, first.cache_file);
  EXPECT_NE(a.x, c.x);
  // The wind does not change the bed: a scene that differs only in theta shares it.
  Scene sc3 = small({"wind.shields=0.3"});
  BedInfo windy;
  make_bed(sc3, resolve_model(sc3), dir.string(), &windy);
  EXPECT_TRUE(windy.from_cache);
  fs::remove_all(dir);
}

// The bed settles in a world of its own: a grain it threw too fast into a wall was reflected as
// by a hard wall, and nothing said so (the run's warning counts only the run's world). Now the
// count goes with the bed, into its cache file too, and the run warns of it, naming the settling.
TEST(Bed, WallImpactsWhileTheBedSettlesAreKeptWithItAndTheRunSaysSo) {
  const fs::path dir = fresh_dir("rescued-beds");
  // One row of 20 grains on the bare wall, under gravity 800 times the Earth's on a spring
  // k_hat = 1000: the 1.6 D fall reaches ~2.5 m/s, past the ~2 m/s the spring stops.
  const Scene sc = small({"grains.floor=\"flat\"", "grains.count=20", "contact.stiffness=1000",
                          "run.gravity=8000", "run.duration=0.001"});
  const Model m = resolve_model(sc);
  BedInfo settled, cached;
  make_bed(sc, m, dir.string(), &settled);
  make_bed(sc, m, dir.string(), &cached);
  ASSERT_FALSE(settled.from_cache);
  EXPECT_GT(settled.wall_rescues, 0);
  EXPECT_GT(settled.fastest_wall_rescue, 1.0);
  ASSERT_TRUE(cached.from_cache) << cached.cache_problem;
  EXPECT_EQ(cached.wall_rescues, settled.wall_rescues);
  EXPECT_EQ(cached.fastest_wall_rescue, settled.fastest_wall_rescue);
  const std::string said = "while the bed settled (when this cached bed was made): " +
                           std::to_string(settled.wall_rescues) + " wall impact";
  const saltation::Run run(sc, RunOptions{dir.string()});
  const auto& warnings = run.warnings();
  EXPECT_TRUE(std::any_of(warnings.begin(), warnings.end(), [&](const std::string& w) {
    return w.rfind(said, 0) == 0;
  })) << said;
  // A bed settled without them keeps the cache format of older versions (no rescues line).
  const Scene quiet = small();
  BedInfo plain;
  make_bed(quiet, resolve_model(quiet), dir.string(), &plain);
  EXPECT_EQ(plain.wall_rescues, 0);
  EXPECT_EQ(read_text(plain.cache_file).find("rescues"), std::string::npos);
  fs::remove_all(dir);
}

/// The cache file's lines.
std::vector<std::string> lines_of(const fs::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

void write_lines(const fs::path& p, const std::vector<std::string>& lines) {
  std::ofstream out(p);
  for (const std::string& line : lines) out << line << '\n';
}

// A cache cut at a line boundary once ran with 134 grains of 510, as a "cached bed": a file that
// is not whole is never taken for a bed, the run says why, and the bed is settled and stored anew.
TEST(Bed, DamagedCacheFileIsSettledAfreshAndSaidSo) {
  const fs::path dir = fresh_dir("damaged_beds");
  Scene sc = small();
  Model m = resolve_model(sc);
  BedInfo made;
  const Grains bed = make_bed(sc, m, dir.string(), &made);
  EXPECT_TRUE(made.cache_problem.empty()) << made.cache_problem;
  const std::vector<std::string> whole = lines_of(made.cache_file);
  ASSERT_EQ(whole.size(), bed.size() + 2);  // recipe, a line per grain, the checksum line
  ASSERT_TRUE(whole.back().starts_with("end " + std::to_string(bed.size()) + " "));

  std::vector<std::string> changed = whole;
  changed[5][3] = changed[5][3] == '1' ? '2' : '1';  // one digit of a grain's x
  const std::vector<std::vector<std::string>> damages = {
      {whole.begin(), whole.begin() + 40},  // cut at a line boundary
      {whole.begin(), whole.end() - 1},     // the checksum line lost
      changed,
  };
  for (const auto& damaged : damages) {
    write_lines(made.cache_file, damaged);
    BedInfo info;
    const Grains g = make_bed(sc, m, dir.string(), &info);
    EXPECT_FALSE(info.from_cache);
    EXPECT_NE(info.cache_problem.find(made.cache_file), std::string::npos) << info.cache_problem;
    EXPECT_EQ(g.mobile(), bed.mobile());
    EXPECT_EQ(g.x, bed.x);                        // settled afresh: the same bed
    EXPECT_EQ(lines_of(made.cache_file), whole);  // and stored whole again
  }
  fs::remove_all(dir);
}

TEST(Bed, CacheThatCannotBeWrittenIsSaidAndTheRunGoesOn) {
  Scene sc = small();
  Model m = resolve_model(sc);
  BedInfo info;
  const Grains g = make_bed(sc, m, "/proc/self/no-beds-here", &info);
  EXPECT_EQ(g.mobile(), 120u);
  EXPECT_FALSE(info.from_cache);
  EXPECT_NE(info.cache_problem.find("/proc/self/no-beds-here"), std::string::npos)
      << info.cache_problem;
}

TEST(Bed, TooManyGrainsForTheDomainIsABadScene) {
  Scene sc = small({"grains.count=5000"});
  EXPECT_THROW(make_bed(sc, resolve_model(sc), ""), SceneError);
}

TEST(Bed, FlatFloorHasNoFrozenGrains) {
  Scene sc = small({"grains.floor=\"flat\"", "grains.count=40"});
  Grains g = make_bed(sc, resolve_model(sc), "");
  EXPECT_EQ(g.n_fixed, 0u);
  EXPECT_EQ(g.mobile(), 40u);
}
