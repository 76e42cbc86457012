// The camera: the default view fits the scene at any aspect, and the default movie's slow
// motion lets a viewer follow a hop.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "core/run.h"
#include "core/scene.h"
#include "core/sink.h"
#include "render/view.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

TEST(View, WideBoxInA16By9FrameFillsTheHeightAndShowsPartOfTheWidth) {
  Snapshot s;
  s.d_mean = 200e-6;
  s.width = 250 * s.d_mean;
  s.height = 75 * s.d_mean;
  RenderSection render;
  render.width = 1920;
  render.height = 1080;
  const View view(render, s);
  EXPECT_NEAR(view.py(0), 1080, 1e-6);      // the floor at the bottom edge
  EXPECT_NEAR(view.py(s.height), 0, 1e-6);  // the top wall at the top edge: nothing blank
  EXPECT_NEAR(view.left(), 0, 1e-12);
  EXPECT_NEAR(view.right(), s.height * 1920.0 / 1080, 1e-9);  // 133 of the 250 D
  // At the box's own aspect, the whole box as before.
  render.height = 576;
  const View whole(render, s);
  EXPECT_NEAR(whole.right() - whole.left(), s.width, 1e-9);
  EXPECT_NEAR(whole.py(0), 576, 1e-6);
}

// The copies of a span of the periodic domain that a view shows (robustness issue 15: a grain of
// 1e5 m in an 8 mm box, replayed from a trajectory, was drawn once per box it spans, 10^7 times a
// frame; one at 1e30 m had copy numbers past the range of long).
TEST(View, PeriodicCopiesAreThoseThatReachTheViewAndAtMostSixtyFour) {
  auto copies = [](double lo, double hi, double left, double right, double period) {
    const Copies c = periodic_copies(lo, hi, left, right, period);
    return std::pair<long, long>{c.first, c.last};
  };
  using Range = std::pair<long, long>;
  EXPECT_EQ(copies(0.3, 0.7, 0, 3, 1), Range(0, 2));   // a view three boxes wide
  EXPECT_EQ(copies(-0.1, 0.1, 0, 1, 1), Range(0, 1));  // across the boundary: both sides
  EXPECT_EQ(copies(0.3, 0.7, 0, 1, 0), Range(0, 0));   // no period: the span itself
  EXPECT_GT(copies(1.3, 1.7, 0, 1, 0).first, copies(1.3, 1.7, 0, 1, 0).second);  // out of view
  // Wider than 64 boxes: the 64 copies around the view's middle.
  const Range wide = copies(-1e6, 1e6, 0, 1, 1);
  EXPECT_EQ(wide.second - wide.first + 1, kMostCopies);
  EXPECT_LE(wide.first, 0);
  EXPECT_GE(wide.second, 0);
  const Range wide_view = copies(0.3, 0.7, 0, 1e9, 1);
  EXPECT_EQ(wide_view.second - wide_view.first + 1, kMostCopies);
  EXPECT_NEAR(0.5 * (wide_view.first + wide_view.second), 5e8, kMostCopies);
  // Beyond what a double can place, or not a number: none.
  for (const auto& [lo, hi] : std::vector<std::pair<double, double>>{
           {1e30, 1e30 + 1e14}, {-1e300, -1e300}, {NAN, 1}, {0, INFINITY}, {-INFINITY, 0}}) {
    const Range none = copies(lo, hi, 0, 1, 1e-3);
    EXPECT_GT(none.first, none.second) << lo << " " << hi;
  }
}

TEST(View, NarrowBoxIsCentredWithRoomForItsCopies) {
  Snapshot s;
  s.d_mean = 200e-6;
  s.width = 40 * s.d_mean;
  s.height = 75 * s.d_mean;
  RenderSection render;  // 1920 x 576
  const View view(render, s);
  EXPECT_NEAR(view.px(0.5 * s.width), 960, 1e-6);
  EXPECT_LT(view.left(), 0);
  EXPECT_GT(view.right(), s.width);
}

/// Keeps every snapshot it is given.
struct Keep : SnapshotSink {
  std::vector<Snapshot> snapshots;
  void consume(Snapshot s) override { snapshots.push_back(std::move(s)); }
  void finish() override {}
};

// The default scene's movie, as a viewer sees it: between consecutive frames a grain in flight
// moves a median of at most about 30 px at 1920 px width, so a hop can be followed (in real
// time at 30 frames/s it was about 1000 px, half the frame).
TEST(View, DefaultMovieSlowMotionLetsAViewerFollowAHop) {
  Scene scene = load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/onset.toml",
                           {"run.duration=0.4", "render.t_end=0.4"});
  ASSERT_EQ(scene.render.width, 1920);
  ASSERT_GE(scene.render.fps / scene.render.playback_fps, 10) << "no slow motion by default";
  testing::ScratchDir out("slow_motion_run");
  // The test beds cache of the core tests: the bed is settled once per machine.
  saltation::Run run(scene,
                     {(std::filesystem::temp_directory_path() / "saltation-test-beds").string()});
  Keep keep;
  run.execute(out.str(), {&keep});
  ASSERT_GT(keep.snapshots.size(), 100u);
  std::vector<double> moves;  // px per frame, grains in flight, from 0.2 s when hops are common
  for (std::size_t k = 1; k < keep.snapshots.size(); ++k) {
    const Snapshot &a = keep.snapshots[k - 1], &b = keep.snapshots[k];
    if (a.t < 0.2 || a.x.size() != b.x.size()) continue;
    const View view(scene.render, b);
    for (std::size_t i = 0; i < b.x.size(); ++i) {
      if (b.fixed[i] || b.y[i] < b.h0 + b.d_mean) continue;
      double dx = std::abs(double{b.x[i]} - a.x[i]);
      dx = std::min(dx, b.width - dx);  // across the periodic boundary
      moves.push_back(std::hypot(dx, double{b.y[i]} - a.y[i]) * view.scale());
    }
  }
  ASSERT_GT(moves.size(), 1000u);
  std::nth_element(moves.begin(), moves.begin() + moves.size() / 2, moves.end());
  const double median = moves[moves.size() / 2];
  RecordProperty("median_px_per_frame", std::to_string(median));
  EXPECT_LE(median, 30) << "median px per frame of " << moves.size();
}

}  // namespace
}  // namespace saltation::render
