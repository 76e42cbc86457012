// Resting grains, the bed height h0 and the surface grains, on configurations built by hand.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "core/bed_surface.h"
#include "core/contacts.h"
#include "core/scene.h"

using namespace saltation;

namespace {

struct Layout {
  Scene scene = parse_scene("[run]\ngravity = 0\n[domain]\nwidth = 20\nheight = 20\n", "bed.toml");
  Model model = resolve_model(scene);
  double D = model.d_mean;
};

// A floor row of touching grains of diameter D at y = D/2, plus grains given as (x, y) in D.
Grains build(const Layout& s, const std::vector<std::pair<double, double>>& mobile) {
  Grains g;
  for (int i = 0; i < 20; ++i) g.add((i + 0.5) * s.D, 0.5 * s.D, 0, 0, s.D, 2650, true);
  for (auto [x, y] : mobile) g.add(x * s.D, y * s.D, 0, 0, s.D, 2650, false);
  return g;
}

double bed_of(const Layout& s, const Grains& g) {
  NeighborList nl(s.model.width, s.model.height, s.model.skin);
  nl.rebuild(g);
  return bed_height(g, resting_grains(s.model, nl, g));
}

}  // namespace

TEST(BedSurface, BedHeightIsTheHighestRestingCentre) {
  Layout s;
  // Two grains resting in the dips of the floor (touching it: slightly overlapping), one higher.
  const double dip = 0.5 + std::sqrt(3.0) / 2 - 1e-6;
  Grains g = build(s, {{1.0, dip}, {5.0, dip}});
  EXPECT_NEAR(bed_of(s, g), dip * s.D, 1e-12);
}

TEST(BedSurface, BedHeightFollowsGrainsAddedAndRemoved) {
  Layout s;
  const double dip = 0.5 + std::sqrt(3.0) / 2 - 1e-6;
  const double second = dip + std::sqrt(3.0) / 2 - 1e-6;  // on top of two first-layer grains
  Grains one = build(s, {{1.0, dip}, {2.0, dip}});
  Grains two = build(s, {{1.0, dip}, {2.0, dip}, {1.5, second}});
  EXPECT_NEAR(bed_of(s, one), dip * s.D, 1e-12);
  EXPECT_NEAR(bed_of(s, two), second * s.D, 1e-12);  // added: h0 rises by one layer
  Grains none = build(s, {});
  EXPECT_NEAR(bed_of(s, none), 0.5 * s.D, 1e-12);  // removed: the floor's centres
}

TEST(BedSurface, FlyingAndFastGrainsDoNotRaiseTheBed) {
  Layout s;
  const double dip = 0.5 + std::sqrt(3.0) / 2 - 1e-6;
  const double second = dip + std::sqrt(3.0) / 2 - 1e-6;
  // A grain at rest in the air (touching nothing), and one touching the bed but moving fast.
  Grains g = build(s, {{1.0, dip}, {2.0, dip}, {8.0, 6.0}, {1.5, second}});
  g.vx.back() = 1.0;
  EXPECT_NEAR(bed_of(s, g), dip * s.D, 1e-12);
  g.vx.back() = 0.0;  // once it is at rest it belongs to the bed
  EXPECT_NEAR(bed_of(s, g), second * s.D, 1e-12);
}

TEST(BedSurface, SurfaceGrainsHaveNoRestingGrainAboveThem) {
  Layout s;
  const double dip = 0.5 + std::sqrt(3.0) / 2 - 1e-6;
  const double second = dip + std::sqrt(3.0) / 2 - 1e-6;
  Grains g = build(s, {{1.0, dip}, {2.0, dip}, {1.5, second}, {6.0, dip}});
  NeighborList nl(s.model.width, s.model.height, s.model.skin);
  nl.rebuild(g);
  auto surface = surface_grains(g, resting_grains(s.model, nl, g), s.model.width);
  std::sort(surface.begin(), surface.end());
  // Mobile grains are 20..23: 20 and 21 are covered by 22; 22 and 23 are at the surface.
  EXPECT_EQ(surface, (std::vector<std::size_t>{22, 23}));
}

TEST(BedSurface, RestingFromTheContactPassFlagsIsTheRestingTest) {
  // The step's contact pass flags the grains touching another; resting_grains from those flags
  // (walls tested there) must be the resting test with its own pass over the pairs.
  Layout s;
  const double dip = 0.5 + std::sqrt(3.0) / 2 - 1e-6;
  // 20 touches the floor; 21 is within the list's skin of it but touches nothing; 22 touches only
  // the lid (20 D up); 23 touches the floor but moves.
  Grains g = build(s, {{1.0, dip}, {5.0, dip + 0.05}, {10.0, 19.6}, {15.0, dip}});
  g.vx[23] = 1.0;
  NeighborList nl(s.model.width, s.model.height, s.model.skin);
  nl.rebuild(g);
  ASSERT_GT(nl.fixed_pairs().size(), 0u);
  std::vector<std::uint8_t> touching(g.size(), 0);
  add_contact_forces(s.model, nl, g, touching.data());
  EXPECT_EQ(touching[20], 1);
  EXPECT_EQ(touching[21], 0);
  EXPECT_EQ(touching[22], 0);  // a wall is not a pair
  EXPECT_EQ(touching[23], 1);
  const std::vector<std::uint8_t> fused = resting_grains(s.model, g, touching);
  EXPECT_EQ(fused, resting_grains(s.model, nl, g));
  EXPECT_EQ(std::vector<std::uint8_t>(fused.begin() + 20, fused.end()),
            (std::vector<std::uint8_t>{1, 0, 1, 0}));
}
