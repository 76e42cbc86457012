#include <gtest/gtest.h>

#include "core/text.h"

using namespace saltation;

TEST(Text, FormatsOneNumberAndJoinsAList) {
  EXPECT_EQ(format("%.3g", 0.012345), "0.0123");
  EXPECT_EQ(format("%+.1f%%", -2.25), "-2.2%");  // round half to even in printf
  EXPECT_EQ(join({}, ", "), "");
  EXPECT_EQ(join({"wind"}), "wind");
  EXPECT_EQ(join({"wind", "h0", "momentum"}, " "), "wind h0 momentum");
}

TEST(Text, ALeadingMinusBecomesTheTypographicMinusSign) {
  EXPECT_EQ(with_minus_sign("-0.5"), "\u22120.5");
  EXPECT_EQ(with_minus_sign("0.5"), "0.5");
  EXPECT_EQ(with_minus_sign("1e-3"), "1e-3");  // only the sign of the number, not the exponent's
  EXPECT_EQ(with_minus_sign(""), "");
}
