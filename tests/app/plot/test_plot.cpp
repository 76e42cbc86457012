// The figures' plotter: the figure's size follows its panels and header, and a panel's legend
// goes to the corner its data leave free.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "app/plot/plot.h"

#ifdef SALTATION_HAVE_RENDER
#include "render/png_io.h"
#endif

namespace fs = std::filesystem;
using namespace saltation;

namespace {

#ifdef SALTATION_HAVE_RENDER

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("saltation-plot-" + name + "-" + std::to_string(::getpid()) + ".png");
}

render::Image draw(const plot::Figure& figure, const std::string& name) {
  const fs::path path = temp(name);
  const std::string error = plot::write_png(figure, path.string());
  EXPECT_EQ(error, "");
  render::Image image = render::read_png(path.string());
  fs::remove(path);
  return image;
}

plot::Panel panel_with_points(double x, double y) {
  plot::Panel p;
  p.x = {"x", 0, 10, false};
  p.y = {"y", 0, 10, false};
  plot::Series data;
  data.color = {200, 30, 30};
  for (int k = 0; k < 9; ++k) {
    data.x.push_back(x + 0.2 * (k % 3));
    data.y.push_back(y + 0.2 * (k / 3));
  }
  p.series.push_back(data);
  // Only its legend sample is green.
  plot::Series named;
  named.label = "the legend";
  named.color = {0, 200, 0};
  named.marker = plot::Marker::kNone;
  named.line_width = 4;
  p.series.push_back(named);
  return p;
}

// Mean column and row of the pure green pixels; -1 when there are none.
std::pair<double, double> green_centre(const render::Image& image) {
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const std::uint8_t* p = &image.rgba[(static_cast<std::size_t>(y) * image.width + x) * 4];
      if (p[0] < 60 && p[1] > 150 && p[2] < 60) sx += x, sy += y, ++n;
    }
  return n > 0 ? std::pair{sx / n, sy / n} : std::pair{-1.0, -1.0};
}

TEST(Plot, FigureSizeFollowsItsPanelsAndHeader) {
  plot::Figure figure;
  figure.width = 640;
  figure.panel_height = 300;
  figure.columns = 2;
  figure.panels = {panel_with_points(2, 2), panel_with_points(2, 2), panel_with_points(2, 2)};
  const render::Image bare = draw(figure, "bare");
  EXPECT_EQ(bare.width, 640);
  EXPECT_EQ(bare.height, 600);  // two rows of panels, no header
  figure.title = "A title";
  figure.legend = {panel_with_points(0, 0).series.back()};
  const render::Image titled = draw(figure, "titled");
  EXPECT_EQ(titled.width, 640);
  EXPECT_GT(titled.height, 600 + 40);
  EXPECT_LT(titled.height, 600 + 200);
}

TEST(Plot, LegendGoesToTheCornerTheDataLeaveFree) {
  plot::Figure figure;
  figure.width = 800;
  figure.panel_height = 500;
  // Points in the upper left: the legend goes upper right; and the other way round.
  figure.panels = {panel_with_points(1, 8)};
  const auto [x1, y1] = green_centre(draw(figure, "upper_left"));
  EXPECT_GT(x1, 400);
  EXPECT_GT(y1, 0);
  EXPECT_LT(y1, 250);
  figure.panels = {panel_with_points(8, 8)};
  const auto [x2, y2] = green_centre(draw(figure, "upper_right"));
  EXPECT_GT(x2, 0);
  EXPECT_LT(x2, 400);
  EXPECT_LT(y2, 250);
  // Points in both upper corners: a lower one.
  figure.panels = {panel_with_points(1, 8)};
  plot::Panel& p = figure.panels[0];
  for (int k = 0; k < 9; ++k) {
    p.series[0].x.push_back(8 + 0.2 * (k % 3));
    p.series[0].y.push_back(8 + 0.2 * (k / 3));
  }
  EXPECT_GT(green_centre(draw(figure, "both_upper")).second, 250);
}

TEST(Plot, LogAxesSkipValuesTheyCannotShow) {
  plot::Figure figure;
  figure.width = 400;
  figure.panel_height = 300;
  plot::Panel p;
  p.x.log = p.y.log = true;
  plot::Series s;
  s.x = {-1, 0, 1, 10, 100};
  s.y = {1, 2, 0, 1e-3, 1e-1};
  s.line_width = 1;
  s.point_labels = {"a", "b", "c", "d", "e"};
  p.series.push_back(s);
  figure.panels = {p};
  const render::Image image = draw(figure, "log");
  EXPECT_EQ(image.height, 300);
}

TEST(Plot, AnAxisTicksItsOwnValuesInItsRangeElseRoundOnes) {
  plot::Axis x;
  x.log = true;
  EXPECT_EQ(plot::axis_ticks(x, 200, 2200), (std::vector<double>{200, 500, 1000, 2000}));
  x.ticks = {250, 500, 1000, 2000, 4000};
  EXPECT_EQ(plot::axis_ticks(x, 200, 2200), (std::vector<double>{250, 500, 1000, 2000}));
  plot::Axis y;
  EXPECT_EQ(plot::axis_ticks(y, 0, 1).size(), 6u);  // 0, 0.2, ..., 1
}

#else

TEST(Plot, WithoutTheRendererThereIsNoPng) {
  EXPECT_FALSE(plot::plotting_available());
  EXPECT_NE(plot::write_png({}, "unused.png"), "");
}

#endif

}  // namespace
