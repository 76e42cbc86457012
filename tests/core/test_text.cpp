#include <gtest/gtest.h>

#include <cmath>
#include <string>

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

TEST(Text, AValueWithItsUncertaintyToTwoSignificantDigits) {
  EXPECT_EQ(format_plus_minus(1.5234, 0.052), "1.523 ± 0.052");
  EXPECT_EQ(format_plus_minus(0.0012345, 0.00011), "0.00123 ± 0.00011");
  EXPECT_EQ(format_plus_minus(1234.5, 56), "1234 ± 56");  // round half to even in printf
  EXPECT_EQ(format_plus_minus(0.5, 0), "0.5");            // no uncertainty: the value alone
  EXPECT_EQ(format_plus_minus(0.5, std::nan("")), "0.5");
}

TEST(Text, TheShortestTextReadsBackAsTheSameDouble) {
  EXPECT_EQ(shortest(0.0075), "0.0075");
  EXPECT_EQ(shortest(2.0), "2");
  EXPECT_EQ(std::stod(shortest(0.1 + 0.2)), 0.1 + 0.2);  // 0.30000000000000004
  EXPECT_EQ(shortest(std::nan("")), "nan");
  EXPECT_EQ(shortest(-std::nan("")), "nan");  // to_chars would say "-nan"
}
