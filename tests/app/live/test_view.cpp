// The live view in real terminal sessions driven through tmux: the half-block frame, the status
// line, the keys, the colour-range lock, a terminal too small, a terminal closed mid-session, and
// the kitty display's inline PNG.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <regex>
#include <string>

#include "app/cli_harness.h"

namespace fs = std::filesystem;

namespace {

using namespace saltation::testing::cli;

fs::path temp(const std::string& name) {
  return saltation::testing::cli::temp("live-view", name);
}

/// A tmux server of our own (its own socket), killed at the end.
class Tmux {
 public:
  Tmux() : socket_("saltation-test-" + std::to_string(::getpid())) {}
  ~Tmux() { cmd("kill-server"); }
  static bool available() { return std::system("tmux -V > /dev/null 2>&1") == 0; }
  int cmd(const std::string& args) const {
    return std::system(("tmux -u -L " + socket_ + " " + args + " > /dev/null 2>&1").c_str());
  }
  /// Starts `command` in a detached session of cols x rows.
  void start(const std::string& command, int cols, int rows) const {
    const fs::path script = temp("pane.sh");
    std::ofstream(script) << command << "\n";
    cmd("new-session -d -s live -x " + std::to_string(cols) + " -y " + std::to_string(rows) +
        " 'sh " + script.string() + "'");
  }
  std::string capture() const {
    const fs::path f = temp("capture");
    std::system(
        ("tmux -u -L " + socket_ + " capture-pane -p -t live > " + f.string() + " 2>/dev/null")
            .c_str());
    std::string s = read_text(f);
    fs::remove(f);
    return s;
  }
  void keys(const std::string& keys) const { cmd("send-keys -t live " + keys); }

 private:
  std::string socket_;
};

/// theta on the status line ("t 0.123 s  theta 0.1000  u* ...").
std::optional<double> status_theta(const std::string& screen) {
  std::smatch m;
  static const std::regex re(R"(t ([0-9.]+) s  theta ([0-9.]+)  u\*)");
  if (std::regex_search(screen, m, re)) return std::stod(m[2]);
  return std::nullopt;
}
std::optional<double> status_time(const std::string& screen) {
  std::smatch m;
  static const std::regex re(R"(t ([0-9.]+) s  theta ([0-9.]+)  u\*)");
  if (std::regex_search(screen, m, re)) return std::stod(m[1]);
  return std::nullopt;
}

}  // namespace

TEST(Live, TmuxSessionShowsTheFrameAndTheKeysWork) {
  if (!Tmux::available()) GTEST_SKIP() << "tmux is not installed";
  const fs::path out = temp("tmux");
  const fs::path rc = temp("tmux-rc");
  Tmux tmux;
  tmux.start(std::string(SALTATION_EXE) + " live " + scene("test_small_bed.toml") + " --out " +
                 out.string() + " 2> " + temp("tmux-err").string() + "; echo $? > " + rc.string(),
             100, 30);
  std::string screen;
  ASSERT_TRUE(wait_until([&] { return status_theta(screen = tmux.capture()).has_value(); }, 120))
      << screen;
  // The half-block frame above the status line, the key line under it.
  EXPECT_NE(screen.find("\u2580\u2580\u2580\u2580\u2580\u2580\u2580\u2580"), std::string::npos)
      << screen;
  EXPECT_NE(screen.find("q quit"), std::string::npos) << screen;
  EXPECT_NE(screen.find("? help"), std::string::npos) << screen;
  const double theta0 = *status_theta(screen);
  EXPECT_NEAR(theta0, 0.1, 1e-9);
  ASSERT_TRUE(wait_until([&] { return status_time(screen = tmux.capture()).value_or(0) > 0; }, 30))
      << screen;
  tmux.keys("+");
  EXPECT_TRUE(wait_until(
      [&] {
        return std::abs(status_theta(screen = tmux.capture()).value_or(0) - (theta0 + 0.005)) <
               1e-9;
      },
      20))
      << screen;
  tmux.keys("Down");
  tmux.keys("Down");
  EXPECT_TRUE(wait_until(
      [&] {
        return std::abs(status_theta(screen = tmux.capture()).value_or(0) - (theta0 - 0.005)) <
               1e-9;
      },
      20))
      << screen;
  // Help on ?, gone on ? again.
  tmux.keys("?");
  EXPECT_TRUE(wait_until(
      [&] { return (screen = tmux.capture()).find("saltation live: keys") != std::string::npos; },
      10))
      << screen;
  tmux.keys("?");
  tmux.keys("l");
  EXPECT_TRUE(wait_until(
      [&] { return (screen = tmux.capture()).find("lift on") != std::string::npos; }, 10))
      << screen;
  tmux.keys("q");
  ASSERT_TRUE(wait_until([&] { return fs::exists(rc); }, 60));
  EXPECT_EQ(read_text(rc), "0\n");
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["session"]["mode"], "interactive");
  EXPECT_EQ(s["session"]["ended"], "quit");
  EXPECT_NEAR(s["parameters"]["theta_final"].get<double>(), theta0 - 0.005, 1e-9);
  EXPECT_NE(s["effects"].dump().find("\"lift\""), std::string::npos);
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  fs::remove_all(out);
  fs::remove(rc);
}

TEST(Live, TmuxKeyKLocksAndUnlocksTheColourRange) {
  if (!Tmux::available()) GTEST_SKIP() << "tmux is not installed";
  const fs::path out = temp("range"), rc = temp("range-rc");
  Tmux tmux;
  // Wide enough for the whole status line, where the range's state is at the end.
  tmux.start(std::string(SALTATION_EXE) + " live " + scene("test_small_bed.toml") + " --out " +
                 out.string() + " 2> /dev/null; echo $? > " + rc.string(),
             160, 30);
  std::string screen;
  ASSERT_TRUE(wait_until([&] { return status_theta(screen = tmux.capture()).has_value(); }, 120))
      << screen;
  EXPECT_NE(screen.find("range locked"), std::string::npos) << "locked by default: " << screen;
  EXPECT_NE(screen.find("k range lock"), std::string::npos) << "on the key line: " << screen;
  tmux.keys("k");
  EXPECT_TRUE(wait_until(
      [&] { return (screen = tmux.capture()).find("range per frame") != std::string::npos; }, 20))
      << screen;
  EXPECT_NE(screen.find("colour range unlocked"), std::string::npos) << screen;
  // The help names the key and the state it is in.
  tmux.keys("?");
  EXPECT_TRUE(wait_until(
      [&] { return (screen = tmux.capture()).find("now per frame") != std::string::npos; }, 10))
      << screen;
  tmux.keys("?");
  tmux.keys("k");
  EXPECT_TRUE(wait_until(
      [&] { return (screen = tmux.capture()).find("range locked") != std::string::npos; }, 20))
      << screen;
  tmux.keys("q");
  ASSERT_TRUE(wait_until([&] { return fs::exists(rc) && !read_text(rc).empty(); }, 60));
  EXPECT_EQ(read_text(rc), "0\n");
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["session"]["color_range_locked"], true);
  const std::string actions = s["session"]["actions"].dump();
  EXPECT_NE(actions.find("colour range unlocked"), std::string::npos) << actions;
  EXPECT_LT(actions.find("colour range unlocked"), actions.find("colour range locked")) << actions;
  fs::remove_all(out);
  fs::remove(rc);
}

TEST(Live, TmuxTerminalTooSmallEndsCleanlyWithAMessage) {
  if (!Tmux::available()) GTEST_SKIP() << "tmux is not installed";
  const fs::path out = temp("small"), err = temp("small-err"), rc = temp("small-rc");
  Tmux tmux;
  tmux.start(std::string(SALTATION_EXE) + " live " + scene("test_small_bed.toml") + " --out " +
                 out.string() + " 2> " + err.string() + "; echo $? > " + rc.string(),
             20, 5);
  ASSERT_TRUE(wait_until([&] { return fs::exists(rc) && !read_text(rc).empty(); }, 60));
  EXPECT_EQ(read_text(rc), "2\n");
  const std::string message = read_text(err);
  EXPECT_NE(message.find("too small"), std::string::npos) << message;
  EXPECT_NE(message.find("40x8"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(err), fs::remove(rc);
}

TEST(Live, TmuxClosingTheTerminalEndsCleanlyWithTheOutputsSoFar) {
  if (!Tmux::available()) GTEST_SKIP() << "tmux is not installed";
  const fs::path out = temp("hangup"), err = temp("hangup-err");
  Tmux tmux;
  tmux.start(std::string(SALTATION_EXE) + " live " + scene("test_small_bed.toml") + " --out " +
                 out.string() + " 2> " + err.string(),
             100, 30);
  std::string screen;
  ASSERT_TRUE(
      wait_until([&] { return status_time(screen = tmux.capture()).value_or(0) > 0.02; }, 120))
      << screen;
  tmux.cmd("kill-session -t live");  // SIGHUP to the session's processes
  ASSERT_TRUE(wait_until([&] { return fs::exists(out / "summary.json"); }, 60)) << read_text(err);
  // The message about the hang-up comes last, after the outputs; on a loaded machine it can
  // take a while: wait for it rather than for a fixed time.
  EXPECT_TRUE(wait_until([&] { return read_text(err).find("SIGHUP") != std::string::npos; }, 60))
      << read_text(err);
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["session"]["ended"], "terminal closed");
  EXPECT_GT(s["t_end"].get<double>(), 0.02);
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "profiles.csv"));
  fs::remove_all(out);
  fs::remove(err);
}

TEST(Live, KittyDisplaySendsTheFrameAsAnInlinePng) {
  if (!Tmux::available()) GTEST_SKIP() << "tmux is not installed";
  // stdin is the tmux terminal (keys), stdout goes to a file: the graphics commands land there.
  const fs::path out = temp("kitty"), screen = temp("kitty-screen"), rc = temp("kitty-rc");
  Tmux tmux;
  tmux.start(std::string(SALTATION_EXE) + " live " + scene("test_small_bed.toml") +
                 " --display kitty --out " + out.string() + " > " + screen.string() +
                 " 2>/dev/null; echo $? > " + rc.string(),
             80, 24);
  ASSERT_TRUE(
      wait_until([&] { return read_text(screen).find("theta") != std::string::npos; }, 120));
  tmux.keys("q");
  ASSERT_TRUE(wait_until([&] { return fs::exists(rc) && !read_text(rc).empty(); }, 60));
  EXPECT_EQ(read_text(rc), "0\n");
  const std::string text = read_text(screen);
  const auto at = text.find("\x1b_Ga=T,f=100,");
  ASSERT_NE(at, std::string::npos);
  const auto payload = text.find(';', at);
  EXPECT_EQ(text.substr(payload + 1, 11), "iVBORw0KGgo");  // base64 of the PNG signature
  EXPECT_TRUE(std::regex_search(
      text, std::regex("c=80,r=[0-9]+,")));  // the frame over the cells above the status lines
  EXPECT_EQ(text.find("\u2580"), std::string::npos) << "no half blocks in kitty mode";
  fs::remove_all(out);
  fs::remove(screen), fs::remove(rc);
}
