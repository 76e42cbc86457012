#include "core/text.h"

#include <gtest/gtest.h>

using namespace saltation;

TEST(Text, FormatsOneNumberAndJoinsAList) {
  EXPECT_EQ(format("%.3g", 0.012345), "0.0123");
  EXPECT_EQ(format("%+.1f%%", -2.25), "-2.2%");  // round half to even in printf
  EXPECT_EQ(join({}, ", "), "");
  EXPECT_EQ(join({"wind"}), "wind");
  EXPECT_EQ(join({"wind", "h0", "momentum"}, " "), "wind h0 momentum");
}
