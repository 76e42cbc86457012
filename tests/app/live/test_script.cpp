// The lesson scripts: commands, comments and their arguments, errors that name the line, and the
// check of what a script asks of the scene and the build.
#include <gtest/gtest.h>

#include <stdexcept>

#include "app/live/script.h"
#include "core/scene.h"

using namespace saltation;

namespace {

// The message of the error that parsing `text` as the script l.txt throws ("no error": none).
std::string parse_error(const std::string& text) {
  try {
    parse_script(text, "l.txt");
  } catch (const std::runtime_error& e) {
    return std::string(e.what());
  }
  return std::string("no error");
}

}  // namespace

TEST(Script, CommandsCommentsAndArguments) {
  const auto c = parse_script(
      "# a lesson\n\nset wind.shields 0.05  # gentle\r\ncaption  The wind rises  \nrun 0.5\n"
      "set render.overlays wind,h0\nperturb\nquit\n",
      "lesson.txt");
  ASSERT_EQ(c.size(), 6u);
  EXPECT_EQ(c[0].line, 3);
  EXPECT_EQ(c[0].name, "set");
  EXPECT_EQ(c[0].args, (std::vector<std::string>{"wind.shields", "0.05"}));
  EXPECT_EQ(c[1].args, (std::vector<std::string>{"The wind rises"}));  // the rest, trimmed
  EXPECT_EQ(c[2].args, (std::vector<std::string>{"0.5"}));
  EXPECT_EQ(split_overlays(c[3].args[1]), (std::vector<std::string>{"wind", "h0"}));
  EXPECT_TRUE(c[4].args.empty());
  EXPECT_EQ(c[5].name, "quit");
}

TEST(Script, ErrorsNameTheSourceTheLineAndWhatIsAllowed) {
  EXPECT_EQ(parse_error("run 1\nfly\n").rfind("l.txt:2: unknown command 'fly'", 0), 0u);
  EXPECT_NE(parse_error("set render.color_by red\n").find("expected speed, vx, vy or height"),
            std::string::npos);
  EXPECT_NE(parse_error("set render.overlays wind,rain\n").find("unknown overlay 'rain'"),
            std::string::npos);
  EXPECT_NE(parse_error("run nan\n").find("l.txt:1: run takes"), std::string::npos);
  EXPECT_NE(parse_error("perturb 1.5\n").find("optional probability in [0, 1]"), std::string::npos);
}

// A lesson's Shields number keeps to the scene's bound (it ran into a numerical failure).
TEST(Script, AShieldsNumberPastTheScenesBoundIsRefused) {
  EXPECT_EQ(parse_error("set wind.shields 1e308\n"),
            "l.txt:1: wind.shields: expected a number from 0 to 10 (got '1e308')");
  EXPECT_EQ(parse_error("set wind.shields 10\n"), "no error");
}

TEST(Script, NumbersAndSwitches) {
  double v = 0;
  EXPECT_TRUE(parse_number("2.5e-3", v));
  EXPECT_EQ(v, 2.5e-3);
  EXPECT_FALSE(parse_number("2.5x", v));
  EXPECT_FALSE(parse_number("inf", v));
  EXPECT_FALSE(parse_number("", v));
  EXPECT_EQ(parse_bool("On"), true);
  EXPECT_EQ(parse_bool("no"), false);
  EXPECT_EQ(parse_bool("maybe"), std::nullopt);
  EXPECT_TRUE(split_overlays("none").empty());
}

TEST(Script, TheCheckNamesWhatTheSceneOrTheBuildLacks) {
  auto error = [](const std::string& script, const std::string& scene_toml, bool can_render) {
    try {
      check_script(parse_script(script, "l.txt"), parse_scene(scene_toml, "s.toml"), "l.txt",
                   can_render);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string wind = "[wind]\nshields = 0.1\n", no_wind = "[wind]\nenabled = false\n";
  EXPECT_EQ(error("run 1\nset wind.shields 0.2\nsnapshot a.png\nrecord on\n", wind, true),
            "no error");
  EXPECT_EQ(error("run 1\nset wind.shields 0.2\n", no_wind, true),
            "l.txt:2: wind.shields: the scene has no [wind] table");
  EXPECT_NE(error("set wind.lift 0.4\n", "[wind]\ndrag = \"none\"\n", true)
                .find("l.txt:1: wind.lift: lift needs a drag law"),
            std::string::npos);
  EXPECT_EQ(error("set wind.lift 0\n", "[wind]\ndrag = \"none\"\n", true), "no error");
  EXPECT_EQ(error("run 1\nrecord on\n", wind, false),
            "l.txt:2: record: this build has no renderer");
  EXPECT_EQ(error("snapshot a.png\n", wind, false),
            "l.txt:1: snapshot: this build has no renderer");
  EXPECT_EQ(error("record off\n", wind, false), "no error");
}
