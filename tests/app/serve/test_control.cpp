// The page's controls: the ones a lesson can say become the lesson's line, checked with the
// lesson's limits; anything else malformed is an error that says what is wrong.
#include <gtest/gtest.h>

#include <string>

#include "app/serve/control.h"

namespace saltation::serve {
namespace {

std::string error_of(const std::string& text) {
  std::string error;
  EXPECT_FALSE(parse_control(text, error).has_value()) << text;
  return error;
}

Control parsed(const std::string& text) {
  std::string error;
  const auto c = parse_control(text, error);
  EXPECT_TRUE(c.has_value()) << text << ": " << error;
  return c.value_or(Control{});
}

TEST(Control, ThetaIsTheLessonsSetCommand) {
  const Control c = parsed(R"({"cmd":"theta","value":0.02})");
  ASSERT_TRUE(c.line);
  EXPECT_EQ(c.line->name, "set");
  EXPECT_EQ(c.line->args[0], "wind.shields");
  EXPECT_DOUBLE_EQ(std::stod(c.line->args[1]), 0.02);
}

TEST(Control, ThetaOutOfRangeNanOrNotANumberIsRefused) {
  EXPECT_NE(error_of(R"({"cmd":"theta","value":-0.1})").find("wind.shields"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"theta","value":11})").find("0 to 10"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"theta","value":"nan"})").find("must be a number"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"theta","value":NaN})").find("not JSON"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"theta"})").find("missing"), std::string::npos);
  EXPECT_FALSE(error_of(R"({"cmd":"theta","value":1e999})").empty());
}

TEST(Control, SpeedIsZeroOrPositiveAndBounded) {
  EXPECT_DOUBLE_EQ(parsed(R"({"cmd":"speed","value":0.05})").value, 0.05);
  EXPECT_DOUBLE_EQ(parsed(R"({"cmd":"speed","value":0})").value, 0);
  EXPECT_NE(error_of(R"({"cmd":"speed","value":-1})").find("speed"), std::string::npos);
  EXPECT_FALSE(error_of(R"({"cmd":"speed","value":1e9})").empty());
}

TEST(Control, UnknownOrMalformedSaysWhatIsExpected) {
  EXPECT_NE(error_of(R"({"cmd":"explode"})").find("unknown control 'explode'"), std::string::npos);
  EXPECT_NE(error_of("not json").find("not JSON"), std::string::npos);
  EXPECT_NE(error_of("[1,2]").find("JSON object"), std::string::npos);
  EXPECT_NE(error_of(R"({"value":1})").find("needs \"cmd\""), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"lift","on":"yes"})").find("true or false"), std::string::npos);
}

TEST(Control, TogglesTakeOnOrFlip) {
  EXPECT_EQ(parsed(R"({"cmd":"lift","on":true})").on, true);
  EXPECT_FALSE(parsed(R"({"cmd":"lift"})").on.has_value());
  const Control f = parsed(R"({"cmd":"feedback","on":false})");
  ASSERT_TRUE(f.line);
  EXPECT_EQ(f.line->args[1], "off");
  EXPECT_FALSE(parsed(R"({"cmd":"feedback"})").line.has_value());
}

TEST(Control, ViewAndRecordingAreLessonLinesToo) {
  EXPECT_EQ(parsed(R"({"cmd":"color_by","value":"vx"})").line->args[1], "vx");
  EXPECT_FALSE(error_of(R"({"cmd":"color_by","value":"mood"})").empty());
  EXPECT_EQ(parsed(R"({"cmd":"overlays","value":["wind","h0"]})").line->args[1], "wind,h0");
  EXPECT_EQ(parsed(R"({"cmd":"overlays","value":[]})").line->args[1], "none");
  EXPECT_FALSE(error_of(R"({"cmd":"overlays","value":["fog"]})").empty());
  EXPECT_EQ(parsed(R"({"cmd":"record","on":true})").line->args[0], "on");
  EXPECT_EQ(parsed(R"({"cmd":"caption","text":"look\nhere"})").line->args[0], "look here");
  EXPECT_FALSE(error_of(R"({"cmd":"zoom","factor":0})").empty());
  EXPECT_DOUBLE_EQ(parsed(R"({"cmd":"pan","dx":-1})").value, -1);
}

TEST(Control, ALineIsOneLessonCommandButNotRunOrQuit) {
  EXPECT_EQ(parsed(R"({"cmd":"line","text":"perturb 0.3"})").line->name, "perturb");
  EXPECT_NE(error_of(R"({"cmd":"line","text":"run 1"})").find("not a control"), std::string::npos);
  EXPECT_NE(error_of(R"({"cmd":"line","text":"dance"})").find("unknown command"),
            std::string::npos);
}

TEST(Control, ALessonIsNamedPlainly) {
  EXPECT_EQ(parsed(R"({"cmd":"lesson","name":"onset"})").name, "onset");
  EXPECT_FALSE(error_of(R"({"cmd":"lesson","name":"../../etc/passwd"})").empty());
  EXPECT_FALSE(error_of(R"({"cmd":"lesson"})").empty());
  EXPECT_EQ(parsed(R"({"cmd":"lesson_stop"})").cmd, "lesson_stop");
}

}  // namespace
}  // namespace saltation::serve
