// The panels of `saltation compare` from folders made by hand: the onset panel's notes say what
// was not sampled in words, and the lifetime panel ticks the boxes' widths.
#include <gtest/gtest.h>

#include <cmath>

#include "app/sweep/compare_panels.h"

using namespace saltation;
using namespace saltation::sweep;

namespace {

// A folder of box `width` with one down cell at theta: `deaths` of 4 runs died, alive for
// `exposure` s in all, and a live flux when some lived.
Folder box(double width, double theta, int deaths, double exposure) {
  Folder f;
  f.label = "width " + std::to_string(static_cast<int>(width)) + " D";
  f.width = width;
  Cell c;
  c.branch = "down";
  c.theta = theta;
  c.runs = 4;
  c.sustained = 4 - deaths;
  c.lifetimes.runs = 4;
  c.lifetimes.deaths = deaths;
  c.lifetimes.exposure = exposure;
  c.lifetimes.tau = deaths > 0 ? exposure / deaths : INFINITY;
  c.lifetimes.tau_lo = 0.5 * c.lifetimes.tau;
  c.lifetimes.tau_hi = 2 * c.lifetimes.tau;
  c.live.runs = 4 - deaths;
  c.live.mean = 4 - deaths > 0 ? 0.001 : NAN;
  f.cells = {c};
  return f;
}

}  // namespace

TEST(ComparePanels, OnsetNotesNameWhatNoThetaShowedInWords) {
  Folder lived = box(500, 0.006, 0, 80);
  lived.thr.lowest_all_sustained = 0.006;
  lived.thr.highest_stopped = 0.005;
  Folder died = box(250, 0.006, 4, 1.2);  // every run stopped: no theta where all kept going
  died.thr.highest_stopped = 0.006;
  const auto panel = onset_panel({lived, died}, "down");
  ASSERT_TRUE(panel.has_value());
  ASSERT_EQ(panel->notes.size(), 3u);
  EXPECT_NE(panel->notes[1].find("all kept going from θ = 0.006"), std::string::npos);
  EXPECT_NE(panel->notes[2].find("at no θ did all keep going"), std::string::npos)
      << panel->notes[2];
  for (const std::string& note : panel->notes) EXPECT_EQ(note.find("nan"), std::string::npos);
}

TEST(ComparePanels, TheLifetimePanelTicksTheBoxesWidths) {
  const auto panel =
      lifetime_panel({box(250, 0.006, 4, 1.2), box(500, 0.006, 1, 60), box(2000, 0.006, 0, 80)});
  ASSERT_TRUE(panel.has_value());
  EXPECT_TRUE(panel->x.log);
  EXPECT_EQ(panel->x.ticks, (std::vector<double>{250, 500, 2000}));
}
