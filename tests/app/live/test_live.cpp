// `saltation live` as a class meets it: a scripted lesson whose wind change the flux follows,
// script errors named by line, and real terminal sessions driven through tmux (half-block frame,
// status line, keys, a terminal too small, a terminal closed mid-session).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <thread>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status;
  std::string out, err;
};

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("saltation-live-" + name + "-" + std::to_string(::getpid()));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string scene(const std::string& name) {
  return std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/" + name;
}

/// Runs the binary with stdin from `input` (a file), stdout and stderr kept apart.
Result saltation(const std::string& args, const std::string& input) {
  const fs::path in = temp("stdin"), out = temp("stdout"), err = temp("stderr");
  std::ofstream(in) << input;
  const std::string cmd = std::string(SALTATION_EXE) + " " + args + " < " + in.string() + " > " +
                          out.string() + " 2> " + err.string();
  const int raw = std::system(cmd.c_str());
  Result r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(out), slurp(err)};
  fs::remove(in), fs::remove(out), fs::remove(err);
  return r;
}

struct Status {
  double t = 0, theta = 0, q = 0;
  int airborne = 0;
};

/// The `print` lines: t=... theta=... u*=... q~=... airborne=...
std::vector<Status> prints(const std::string& out) {
  std::vector<Status> v;
  const std::regex line(
      R"(t=([-0-9.e]+) theta=([-0-9.e]+) u\*=[-0-9.e]+ q~=([-0-9.e]+) airborne=(\d+))");
  for (std::sregex_iterator it(out.begin(), out.end(), line), end; it != end; ++it)
    v.push_back(
        {std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stoi((*it)[4])});
  return v;
}

nlohmann::json read_json(const fs::path& p) {
  nlohmann::json j;
  std::ifstream(p) >> j;
  return j;
}

bool wait_for(const std::function<bool()>& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return done();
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
    std::string s = slurp(f);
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

TEST(Live, ScriptedSessionTheFluxFollowsTheWind) {
  const fs::path out = temp("scripted");
  const std::string script =
      "# below the onset: the trigger grains settle\n"
      "run 0.3\n"
      "print\n"
      "\n"
      "set wind.shields 0.3\n"
      "perturb\n"
      "run 0.3\n"
      "print\n"
      "set wind.shields 0.003   # and down again\n"
      "run 1.0\n"
      "print\n";
  const Result r = saltation(
      "live " + scene("test_small_bed.toml") + " --set wind.shields=0.003 --out " + out.string(),
      script);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto p = prints(r.out);
  ASSERT_EQ(p.size(), 3u) << r.out;
  EXPECT_NEAR(p[0].t, 0.3, 1e-3);
  EXPECT_NEAR(p[0].theta, 0.003, 1e-9);
  EXPECT_LT(std::abs(p[0].q), 1e-3) << "the bed should be at rest after settling";
  EXPECT_NEAR(p[1].t, 0.6, 1e-3);
  EXPECT_NEAR(p[1].theta, 0.3, 1e-9);
  EXPECT_GT(p[1].q, 0.02) << "saltation should have started";
  EXPECT_GT(p[1].airborne, 0);
  EXPECT_NEAR(p[2].t, 1.6, 1e-3);
  EXPECT_LT(std::abs(p[2].q), 0.05 * p[1].q) << "the flux should have stopped or fallen far";
  // The core's outputs, and the session's log of what happened when.
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["session"]["mode"], "script");
  EXPECT_NEAR(s["t_end"].get<double>(), 1.6, 1e-3);
  EXPECT_NEAR(s["parameters"]["theta_final"].get<double>(), 0.003, 1e-9);
  EXPECT_EQ(s["perturbations"], 1);
  EXPECT_GE(s["session"]["actions"].size(), 5u);
  std::ifstream ts(out / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header, "t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta");
  int rows = 0;
  for (std::string line; std::getline(ts, line);) ++rows;
  EXPECT_NEAR(rows, 1.6 / 0.005 + 1, 2);  // output_interval 0.005 s
  EXPECT_TRUE(fs::exists(out / "profiles.csv"));
  fs::remove_all(out);
}

TEST(Live, ScriptSwitchesEffectsOnTheRunningWorld) {
  const fs::path out = temp("switches");
  const Result r = saltation(
      "live " + scene("test_small_bed.toml") + " --out " + out.string(),
      "run 0.02\nset wind.lift 0.425\nset wind.feedback off\nset perturbation.probability 0.2\n"
      "set perturbation.interval 0.01\nrun 0.03\nprint\nquit\nrun 5\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = read_json(out / "summary.json");
  const auto effects = s["effects"].dump();
  EXPECT_NE(effects.find("\"lift\""), std::string::npos) << effects;
  EXPECT_EQ(effects.find("wind_feedback"), std::string::npos) << effects;
  EXPECT_NE(effects.find("perturbation"), std::string::npos) << effects;
  EXPECT_EQ(s["session"]["final"]["lift"], 0.425);
  EXPECT_EQ(s["session"]["final"]["feedback"], false);
  EXPECT_EQ(s["session"]["final"]["perturbation_interval"], 0.01);
  EXPECT_NEAR(s["t_end"].get<double>(), 0.05, 1e-4) << "quit ends the script";
  EXPECT_GE(s["perturbations"].get<int>(), 2) << "periodic perturbations every 0.01 s";
  // One clock across the switches: the series has no step back in time.
  std::ifstream ts(out / "timeseries.csv");
  std::string line;
  std::getline(ts, line);
  double last = -1;
  while (std::getline(ts, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, last);
    last = t;
  }
  fs::remove_all(out);
}

TEST(Live, ASessionThatOnlyRunsIsTheRunBitForBit) {
  // One run loop: a live session that switches nothing samples, steps and measures exactly as
  // `saltation run` does over the same time (the window set, since an open-ended session cannot
  // take it as a fraction of a duration).
  const fs::path live = temp("same-live"), run = temp("same-run");
  const std::string sets = " --set measure.start=0.02 --set run.duration=0.05";
  ASSERT_EQ(saltation("live " + scene("test_small_bed.toml") + sets + " --no-bed-cache --out " +
                          live.string(),
                      "run 0.05\n")
                .status,
            0);
  ASSERT_EQ(saltation("run " + scene("test_small_bed.toml") + sets +
                          " --no-render --no-bed-cache --out " + run.string(),
                      "")
                .status,
            0);
  for (const char* file : {"timeseries.csv", "profiles.csv"}) {
    EXPECT_FALSE(slurp(run / file).empty()) << file;
    EXPECT_EQ(slurp(live / file), slurp(run / file)) << file;
  }
  const auto a = read_json(live / "summary.json"), b = read_json(run / "summary.json");
  for (const char* key : {"saturated_flux", "steps", "t_end", "effects", "parameters"})
    EXPECT_EQ(a[key], b[key]) << key;
  fs::remove_all(live), fs::remove_all(run);
}

TEST(Live, ScriptErrorsNameTheLineAndNothingRuns) {
  const fs::path out = temp("bad");
  for (const auto& [script, expect] : std::vector<std::pair<std::string, std::string>>{
           {"run 0.1\n\n# fine so far\njump 3\n", "<stdin>:4: unknown command 'jump'"},
           {"set wind.shelds 0.1\n", "<stdin>:1: set: unknown key 'wind.shelds'"},
           {"run\n", "<stdin>:1: run takes"},
           {"run -1\n", "<stdin>:1: run takes"},
           {"set perturbation.probability 2\n", "<stdin>:1: perturbation.probability"},
           {"record maybe\n", "<stdin>:1: record takes on or off"}}) {
    const Result r =
        saltation("live " + scene("test_small_bed.toml") + " --out " + out.string(), script);
    EXPECT_EQ(r.status, 2) << script;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << script;
  }
  // The same from a file, named by its path.
  const fs::path file = temp("lesson.txt");
  std::ofstream(file) << "run 0.1\nfly away\n";
  const Result r = saltation("live " + scene("test_small_bed.toml") + " --script " + file.string() +
                                 " --out " + out.string(),
                             "");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(file.string() + ":2: unknown command 'fly'"), std::string::npos) << r.err;
  fs::remove(file);
}

TEST(Live, ScriptSnapshotsAndRecordingWriteFrames) {
  const fs::path out = temp("frames");
  const Result r = saltation(
      "live " + scene("test_small_bed.toml") +
          " --set render.width=160 --set render.height=96 --set render.fps=100 --out " +
          out.string(),
      "snapshot start.png\ncaption grains in the wind\nrecord on\nrun 0.05\nrecord off\nrun 0.02\n"
      "snapshot sub/end.png\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "start.png"));
  EXPECT_TRUE(fs::exists(out / "sub" / "end.png"));
  const fs::path frames = out / "recording_1" / "frames";
  const auto manifest = read_json(frames / "manifest.json");
  ASSERT_GE(manifest["frames"].size(), 5u);
  EXPECT_LE(manifest["frames"].size(), 6u);
  for (const auto& f : manifest["frames"]) {
    EXPECT_TRUE(fs::exists(frames / f["file"].get<std::string>()));
    EXPECT_EQ(f["caption"], "grains in the wind");
  }
  EXPECT_NE(slurp(out / "start.png"), slurp(out / "sub" / "end.png"));
  fs::remove_all(out);
}

TEST(Live, EachRecordingIsItsOwnSequenceFromZeroWithAMovie) {
  const fs::path out = temp("recordings");
  const bool ffmpeg = std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
  // Two recordings; the second is still on when the script ends.
  const Result r =
      saltation("live " + scene("test_small_bed.toml") +
                    " --set render.width=160 --set render.height=96 --set render.fps=100 --out " +
                    out.string(),
                "run 0.03\nrecord on\nrun 0.05\nrecord off\nrun 0.02\nrecord on\nrun 0.03\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "frames")) << "no frames numbered from the session's start";
  const std::vector<std::pair<int, std::size_t>> expected = {{1, 5}, {2, 3}};
  for (const auto& [n, count] : expected) {
    const std::string name = "recording_" + std::to_string(n);
    const fs::path dir = out / name;
    const auto manifest = read_json(dir / "frames" / "manifest.json");
    ASSERT_NEAR(static_cast<double>(manifest["frames"].size()), static_cast<double>(count), 1)
        << name;
    for (std::size_t k = 0; k < manifest["frames"].size(); ++k) {
      const auto& f = manifest["frames"][k];
      EXPECT_EQ(f["index"], k) << name;
      char file[32];
      std::snprintf(file, sizeof file, "frame_%06zu.png", k);
      EXPECT_EQ(f["file"], file) << name;
      EXPECT_TRUE(fs::exists(dir / "frames" / file)) << name << "/" << file;
    }
    const fs::path movie = dir / (name + ".mp4");
    // Where it went, on stderr once the session is over.
    EXPECT_NE(r.err.find("recording " + std::to_string(n) + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find((dir / "frames").string()), std::string::npos) << r.err;
    if (!ffmpeg) {
      EXPECT_NE(r.err.find("ffmpeg not on PATH"), std::string::npos) << r.err;
      continue;
    }
    ASSERT_TRUE(fs::exists(movie)) << r.err;
    EXPECT_EQ(manifest["movie_written"], true);
    EXPECT_NE(r.err.find(movie.string()), std::string::npos) << r.err;
    if (std::system("command -v ffprobe > /dev/null 2>&1") == 0) {
      const fs::path count_file = temp("recording-count");
      std::system(("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                   "stream=nb_read_frames -of csv=p=0 " +
                   movie.string() + " > " + count_file.string())
                      .c_str());
      EXPECT_EQ(std::stoul("0" + slurp(count_file)), manifest["frames"].size()) << name;
      fs::remove(count_file);
    }
  }
  const auto s = read_json(out / "summary.json");
  ASSERT_EQ(s["session"]["recordings"].size(), 2u);
  EXPECT_EQ(s["session"]["recordings"][0]["folder"], (out / "recording_1").string());
  // A second session into the same folder goes on with recording_3, and mixes nothing.
  const std::string second = slurp(out / "recording_2" / "frames" / "manifest.json");
  const Result again =
      saltation("live " + scene("test_small_bed.toml") +
                    " --set render.width=160 --set render.height=96 --set render.fps=100 --out " +
                    out.string(),
                "record on\nrun 0.02\n");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(fs::exists(out / "recording_3" / "frames" / "frame_000000.png"));
  EXPECT_EQ(slurp(out / "recording_2" / "frames" / "manifest.json"), second);
  fs::remove_all(out);
}

TEST(Live, ExampleLessonsParse) {
  const fs::path dir = fs::path(SALTATION_SOURCE_DIR) / "assets" / "lessons";
  int lessons = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".txt") continue;
    ++lessons;
    const Result r =
        saltation("live " + scene("onset.toml") + " --check --script " + e.path().string(), "");
    EXPECT_EQ(r.status, 0) << e.path() << ": " << r.err;
  }
  EXPECT_GE(lessons, 1);
}

TEST(Live, TmuxSessionShowsTheFrameAndTheKeysWork) {
  if (!Tmux::available()) GTEST_SKIP() << "tmux is not installed";
  const fs::path out = temp("tmux");
  const fs::path rc = temp("tmux-rc");
  Tmux tmux;
  tmux.start(std::string(SALTATION_EXE) + " live " + scene("test_small_bed.toml") + " --out " +
                 out.string() + " 2> " + temp("tmux-err").string() + "; echo $? > " + rc.string(),
             100, 30);
  std::string screen;
  ASSERT_TRUE(wait_for([&] { return status_theta(screen = tmux.capture()).has_value(); }, 120))
      << screen;
  // The half-block frame above the status line, the key line under it.
  EXPECT_NE(screen.find("\u2580\u2580\u2580\u2580\u2580\u2580\u2580\u2580"), std::string::npos)
      << screen;
  EXPECT_NE(screen.find("q quit"), std::string::npos) << screen;
  EXPECT_NE(screen.find("? help"), std::string::npos) << screen;
  const double theta0 = *status_theta(screen);
  EXPECT_NEAR(theta0, 0.1, 1e-9);
  ASSERT_TRUE(wait_for([&] { return status_time(screen = tmux.capture()).value_or(0) > 0; }, 30))
      << screen;
  tmux.keys("+");
  EXPECT_TRUE(wait_for(
      [&] {
        return std::abs(status_theta(screen = tmux.capture()).value_or(0) - (theta0 + 0.005)) <
               1e-9;
      },
      20))
      << screen;
  tmux.keys("Down");
  tmux.keys("Down");
  EXPECT_TRUE(wait_for(
      [&] {
        return std::abs(status_theta(screen = tmux.capture()).value_or(0) - (theta0 - 0.005)) <
               1e-9;
      },
      20))
      << screen;
  // Help on ?, gone on ? again.
  tmux.keys("?");
  EXPECT_TRUE(wait_for(
      [&] { return (screen = tmux.capture()).find("saltation live: keys") != std::string::npos; },
      10))
      << screen;
  tmux.keys("?");
  tmux.keys("l");
  EXPECT_TRUE(
      wait_for([&] { return (screen = tmux.capture()).find("lift on") != std::string::npos; }, 10))
      << screen;
  tmux.keys("q");
  ASSERT_TRUE(wait_for([&] { return fs::exists(rc); }, 60));
  EXPECT_EQ(slurp(rc), "0\n");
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
  ASSERT_TRUE(wait_for([&] { return status_theta(screen = tmux.capture()).has_value(); }, 120))
      << screen;
  EXPECT_NE(screen.find("range locked"), std::string::npos) << "locked by default: " << screen;
  EXPECT_NE(screen.find("k range lock"), std::string::npos) << "on the key line: " << screen;
  tmux.keys("k");
  EXPECT_TRUE(wait_for(
      [&] { return (screen = tmux.capture()).find("range per frame") != std::string::npos; }, 20))
      << screen;
  EXPECT_NE(screen.find("colour range unlocked"), std::string::npos) << screen;
  // The help names the key and the state it is in.
  tmux.keys("?");
  EXPECT_TRUE(wait_for(
      [&] { return (screen = tmux.capture()).find("now per frame") != std::string::npos; }, 10))
      << screen;
  tmux.keys("?");
  tmux.keys("k");
  EXPECT_TRUE(wait_for(
      [&] { return (screen = tmux.capture()).find("range locked") != std::string::npos; }, 20))
      << screen;
  tmux.keys("q");
  ASSERT_TRUE(wait_for([&] { return fs::exists(rc) && !slurp(rc).empty(); }, 60));
  EXPECT_EQ(slurp(rc), "0\n");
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
  ASSERT_TRUE(wait_for([&] { return fs::exists(rc) && !slurp(rc).empty(); }, 60));
  EXPECT_EQ(slurp(rc), "2\n");
  const std::string message = slurp(err);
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
      wait_for([&] { return status_time(screen = tmux.capture()).value_or(0) > 0.02; }, 120))
      << screen;
  tmux.cmd("kill-session -t live");  // SIGHUP to the session's processes
  ASSERT_TRUE(wait_for([&] { return fs::exists(out / "summary.json"); }, 60)) << slurp(err);
  // The message about the hang-up comes last, after the outputs; on a loaded machine it can
  // take a while: wait for it rather than for a fixed time.
  EXPECT_TRUE(wait_for([&] { return slurp(err).find("SIGHUP") != std::string::npos; }, 60))
      << slurp(err);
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
  ASSERT_TRUE(wait_for([&] { return slurp(screen).find("theta") != std::string::npos; }, 120));
  tmux.keys("q");
  ASSERT_TRUE(wait_for([&] { return fs::exists(rc) && !slurp(rc).empty(); }, 60));
  EXPECT_EQ(slurp(rc), "0\n");
  const std::string text = slurp(screen);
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
