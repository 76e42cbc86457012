// Measurements: sphere volumes spread over height bins, solid fractions of a real bed, the
// saturated flux window and the settling time of a run.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "core/bed.h"
#include "core/measure.h"

using namespace saltation;

TEST(Measure, SphereVolumeIsSpreadOverTheBinsItSpansAndConserved) {
  const double d = 2.0, bin = 0.5, v = M_PI * d * d * d / 6;
  std::vector<double> bins(20, 0.0);
  add_sphere_volume(bins, bin, 5.0, d);  // spans [4, 6): bins 8..11
  EXPECT_NEAR(std::accumulate(bins.begin(), bins.end(), 0.0), v, 1e-12);
  EXPECT_EQ(bins[7], 0.0);
  EXPECT_EQ(bins[12], 0.0);
  EXPECT_NEAR(bins[8], bins[11], 1e-12);  // symmetric about the centre
  EXPECT_NEAR(bins[9], bins[10], 1e-12);
  // The cap of height h = 0.5 of a sphere of radius 1: pi h^2 (3r - h)/3.
  EXPECT_NEAR(bins[8], M_PI * 0.25 * 2.5 / 3, 1e-12);
  // A sphere poking out of the first or last bin keeps all its volume.
  std::vector<double> edge(4, 0.0);
  add_sphere_volume(edge, bin, 0.2, d);
  add_sphere_volume(edge, bin, 1.9, d);
  EXPECT_NEAR(std::accumulate(edge.begin(), edge.end(), 0.0), 2 * v, 1e-12);
}

TEST(Measure, SolidFractionOfASettledBedStaysBelowOne) {
  Scene sc = load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/test_small_bed.toml",
                        {"measure.start=0"});
  Model m = resolve_model(sc);
  World w(m, make_bed(sc, m, ""));
  Recorder rec(m);
  rec.sample_profiles(w);
  const Profiles p = rec.profiles();
  double peak = 0;
  for (double c : p.concentration) peak = std::max(peak, c);
  // A 2D packing of spheres in a slab one D_mean thick: about 0.5-0.6 (physics.md).
  EXPECT_GT(peak, 0.4);
  EXPECT_LT(peak, 0.75);
}

TEST(Measure, SaturatedFluxUsesTheWindowAndSettlingTimeIsWhenTheFluxStoppedForGood) {
  Scene sc = load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/test_small_bed.toml",
                        {"measure.start=0.05", "wind.shields=0.003"});
  Model m = resolve_model(sc);
  World w(m, make_bed(sc, m, ""));
  w.release_triggers(sc.trigger);
  Recorder rec(m);
  while (w.time() < 0.5) {
    rec.sample(w);
    for (int k = 0; k < 1000; ++k) w.step();
  }
  const SaturatedFlux sat = rec.saturated_flux();
  EXPECT_GE(sat.t_start, 0.05);
  EXPECT_EQ(sat.blocks, 10);
  ASSERT_TRUE(rec.settling_time().has_value()) << "the trigger grains land and nothing moves on";
  const double ts = *rec.settling_time();
  for (const Sample& s : rec.samples()) {
    if (s.t >= ts) EXPECT_EQ(s.airborne, 0);
  }
  EXPECT_GT(ts, 0.0);
  EXPECT_TRUE(rec.settled_for(0.5 - ts - 0.01));
}
