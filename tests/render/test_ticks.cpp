// Axis ticks and their labels, shared by the frame overlays and the figures' plotter.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "render/ticks.h"

namespace saltation::render {
namespace {

using V = std::vector<double>;

TEST(Ticks, RoundTicksAreRoundAndWithinTheCount) {
  EXPECT_EQ(round_ticks(0, 3, 5), (V{0, 1, 2, 3}));
  EXPECT_EQ(round_ticks(-3, 3, 7), (V{-3, -2, -1, 0, 1, 2, 3}));
  EXPECT_EQ(round_ticks(-3, 3, 4), (V{-2, 0, 2}));
  EXPECT_EQ(round_ticks(0, 15, 6), (V{0, 5, 10, 15}));
  const V small = round_ticks(0, 0.3, 4);
  ASSERT_EQ(small.size(), 4u);
  EXPECT_DOUBLE_EQ(small[3], 0.3);
  EXPECT_EQ(round_ticks(2, 1, 5), (V{2, 1}));  // an empty range: its ends
}

TEST(Ticks, LogTicksAreDecadesAndMoreOnShortRanges) {
  EXPECT_EQ(log_ticks(0.02, 0.5), (V{0.02, 0.05, 0.1, 0.2, 0.5}));
  const V decades = log_ticks(2e-4, 3);
  ASSERT_EQ(decades.size(), 4u);
  for (std::size_t k = 0; k < decades.size(); ++k)
    EXPECT_DOUBLE_EQ(decades[k], std::pow(10.0, -3.0 + static_cast<double>(k)));
  const V short_range = log_ticks(250, 1000);  // a factor of 4: every multiple
  ASSERT_EQ(short_range.size(), 8u);
  EXPECT_DOUBLE_EQ(short_range.front(), 300);
  EXPECT_DOUBLE_EQ(short_range.back(), 1000);
  EXPECT_TRUE(log_ticks(0, 1).empty());
  EXPECT_TRUE(log_ticks(1, 1).empty());
}

TEST(Ticks, NumbersReadAsPrinted) {
  EXPECT_EQ(format_number(0.35), "0.35");
  EXPECT_EQ(format_number(1500), "1500");
  EXPECT_EQ(format_number(0.001), "0.001");
  EXPECT_EQ(format_number(12000), "1.2\u00d710\u2074");
  EXPECT_EQ(format_number(1e-5), "10\u207b\u2075");
  EXPECT_EQ(format_number(-2), "\u22122");
  EXPECT_EQ(format_number(-3e5), "\u22123\u00d710\u2075");
  EXPECT_EQ(power_of_ten(0), "1");
  EXPECT_EQ(power_of_ten(-12), "10\u207b\u00b9\u00b2");
}

TEST(Ticks, LinearLabelsTakeTheDecimalsOfTheirStep) {
  EXPECT_EQ(tick_label(1, 0.5), "1.0");
  EXPECT_EQ(tick_label(0.5, 0.25), "0.50");
  EXPECT_EQ(tick_label(0.75, 0.25), "0.75");
  EXPECT_EQ(tick_label(0.01, 0.002), "0.010");
  EXPECT_EQ(tick_label(40, 20), "40");
  EXPECT_EQ(tick_label(-1.5, 0.5), "\u22121.5");
  EXPECT_EQ(tick_label(-1e-17, 0.1), "0.0");  // a sum's rounding is not a negative zero
  // Beyond what fixed decimals print well, and without a step: as format_number.
  EXPECT_EQ(tick_label(20000, 10000), "2\u00d710\u2074");
  EXPECT_EQ(tick_label(0.001), "0.001");
  EXPECT_EQ(tick_label(5e-4), "5\u00d710\u207b\u2074");
}

}  // namespace
}  // namespace saltation::render
