// Seeded fuzz tests of the scene reader and what follows it: the shipped scenes, each mutated a
// few times over (a line deleted or duplicated, a character replaced, a number replaced by an edge
// value), run for 2 ms by the program; and the command line of `saltation run` on a small scene,
// its options mutated (edge numbers, huge integers, empty strings, missing values, unknown flags).
// Whatever the input, the program must end with 0 (ran), 2 (bad input) or 3 (numerical failure),
// never crash, hang or throw past main; on 2 it must leave no output folder; and it must write
// nothing but the output folder and the bed cache.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "app/cli_harness.h"

namespace fs = std::filesystem;

namespace {

namespace cli = ::saltation::testing::cli;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string text_of(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// Values at the edges of what a number can be (and one integer past 64 bits).
const char* const kEdgeValues[] = {"0",
                                   "-1",
                                   "1e308",
                                   "1e-308",
                                   "nan",
                                   "inf",
                                   "-inf",
                                   "9223372036854775807",
                                   "99999999999999999999"};

// One mutation of the scene's lines; returns what it did, for the failure message.
std::string mutate(std::vector<std::string>& lines, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  if (lines.empty()) lines.push_back("");
  const std::size_t i = pick(lines.size());
  switch (pick(4)) {
    case 0: {
      const std::string what = "deleted line " + std::to_string(i + 1) + ": " + lines[i];
      lines.erase(lines.begin() + static_cast<long>(i));
      return what;
    }
    case 1:
      lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
      return "duplicated line " + std::to_string(i + 1) + ": " + lines[i];
    case 2: {
      std::string& l = lines[i];
      const char c = static_cast<char>(32 + pick(95));  // printable ASCII
      if (l.empty()) {
        l = std::string(1, c);
      } else {
        l[pick(l.size())] = c;
      }
      return "changed a character of line " + std::to_string(i + 1) + " to " + l;
    }
    default: {
      // A number on a key's line (after the '='), replaced by an edge value.
      std::vector<std::size_t> candidates;
      static const std::regex number(R"(=\s*[-+]?[0-9][0-9.eE+-]*)");
      for (std::size_t k = 0; k < lines.size(); ++k)
        if (std::regex_search(lines[k], number)) candidates.push_back(k);
      if (candidates.empty()) return "nothing (no number)";
      const std::size_t k = candidates[pick(candidates.size())];
      const std::string value = kEdgeValues[pick(std::size(kEdgeValues))];
      lines[k] = std::regex_replace(lines[k], number, "= " + value,
                                    std::regex_constants::format_first_only);
      return "line " + std::to_string(k + 1) + " became " + lines[k];
    }
  }
}

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

TEST(Fuzz, MutatedScenesEndWithZeroTwoOrThreeAndWriteOnlyTheirOutputFolder) {
  // 400 cases of one or two mutations: 16 to 23 s on the shared two-core machine (three in four
  // are refused at load; a run settles its bed once per scene and bed parameters, then reuses it
  // from the cache). When written: 94 ran, 302 refused, 4 numerical failures (wind.shields =
  // 1e308, run.gravity = 9.2e18, an explicit grain at 1e308 m/s, a bed of dust on a spring too
  // soft to hold it). Since Shields numbers are bounded and a run must hold a step (issue 15):
  // 80 ran, 318 refused, 2 numerical failures (explicit grains at 1e308 m/s); the cases of
  // test_hard_dust.toml (dt = 10 ms) are refused as shorter than a step, which they ran before
  // without taking one.
  constexpr int kCases = 400;
  std::vector<std::string> scenes;
  for (const auto& e : fs::directory_iterator(cli::source("assets/scenes")))
    if (e.path().extension() == ".toml") scenes.push_back(e.path().string());
  std::sort(scenes.begin(), scenes.end());
  ASSERT_FALSE(scenes.empty());
  const fs::path root = cli::temp("fuzz", "root");
  fs::remove_all(root);
  fs::create_directories(root / "cache");
  std::mt19937_64 rng(20110901);
  int counts[4] = {0, 0, 0, 0};  // exit 0, 2, 3, other
  const auto start = std::chrono::steady_clock::now();
  for (int n = 0; n < kCases; ++n) {
    const std::string& base = scenes[static_cast<std::size_t>(n) % scenes.size()];
    std::vector<std::string> lines = lines_of(cli::read_text(base));
    std::string what;
    const int mutations = 1 + static_cast<int>(rng() % 2);
    for (int m = 0; m < mutations; ++m) what += "\n  " + mutate(lines, rng);
    const fs::path file = root / "scene.toml";
    std::ofstream(file) << text_of(lines);
    const fs::path out = root / "out";
    // The working folder is root, so an output that escapes the output folder shows up there.
    // A run that hangs is killed (exit -1 then) rather than stalling the suite.
    const cli::Result r = cli::run(
        "run scene.toml --set run.duration=0.002 --no-render -q --bed-cache cache --out out",
        "cd " + root.string() + " && timeout -s KILL 60 ");
    SCOPED_TRACE("case " + std::to_string(n) + " from " + fs::path(base).filename().string() + ":" +
                 what + "\noutput:\n" + r.output);
    // A numerical failure can be right (the scene asks for it) but deserves a look: say which.
    if (r.status == 3)
      std::printf("fuzz case %d (%s):%s\n  -> %s", n, fs::path(base).filename().c_str(),
                  what.c_str(), r.output.c_str());
    const bool known = r.status == 0 || r.status == 2 || r.status == 3;
    ++counts[r.status == 0 ? 0 : r.status == 2 ? 1 : r.status == 3 ? 2 : 3];
    EXPECT_TRUE(known) << "exit status " << r.status;
    if (r.status == 2) EXPECT_FALSE(fs::exists(out)) << "bad input left an output folder";
    std::set<std::string> left = entries(root);
    left.erase("scene.toml");
    left.erase("cache");
    left.erase("out");
    EXPECT_TRUE(left.empty()) << "written outside the output folder: " << *left.begin();
    for (const std::string& name : left) fs::remove_all(root / name);
    fs::remove_all(out);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "fuzz: %d cases in %.1f s: %d ran, %d refused (exit 2), %d numerical failures, %d "
      "other\n",
      kCases, seconds, counts[0], counts[1], counts[2], counts[3]);
  EXPECT_GT(counts[0], 0) << "some mutations must leave a scene that runs";
  EXPECT_GT(counts[1], 0) << "some mutations must be refused";
  fs::remove_all(root);
}

// ---- The command line of `saltation run` -----------------------------------------------------

// A token for the shell: in single quotes, a quote inside written '\''.
std::string shell_quoted(const std::string& token) {
  std::string q = "'";
  for (char c : token) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Values at the edges of what an option can be given: numbers, huge integers, empty and odd text.
const std::vector<std::string> kOptionValues = {"0",
                                                "-1",
                                                "nan",
                                                "inf",
                                                "-inf",
                                                "1e308",
                                                "-1e308",
                                                "1e-308",
                                                "9223372036854775807",
                                                "99999999999999999999",
                                                "",
                                                " ",
                                                "abc",
                                                "1e3",
                                                "0.5",
                                                "\"",
                                                "'",
                                                "true",
                                                "[1]",
                                                "x\"\ny = \"z"};

// Keys whose edge values are refused or cheap: a key that changes the bed (grains.*, run.gravity,
// run.seed, contact.*) would settle a bed anew for each value, seconds apiece, and the scene
// fuzz above covers them; a key that could make a run long (render.fps with --frames at the full
// frame size) is kept to values that cannot.
const std::vector<std::string> kKeys = {"run.duration",
                                        "run.dt",
                                        "run.output_interval",
                                        "wind.shields",
                                        "wind.lift",
                                        "render.t_start",
                                        "render.t_end",
                                        "render.trails",
                                        "render.color_by",
                                        "measure.start",
                                        "measure.blocks",
                                        "trigger.count",
                                        "scene.name",
                                        "run.stop_when_settled",
                                        "nokey",
                                        "wind.shelds",
                                        "",
                                        "grain.x",
                                        "event[0].t"};

const std::vector<std::string> kColorWords = {"speed", "vx", "vy", "height", "VX", "speed "};
const std::vector<std::string> kSizes = {
    "64x32", "16x16", "0x0",   "x",       "64x",
    "x32",   "-2x-2", "65x32", "1e308x2", "99999999999999999999x16",
    "64X32"};
const std::vector<std::string> kFiles = {"t.traj",    "sub/t.traj", ".",    "..", "../t.traj",
                                         "/dev/full", "/dev/null",  "sub/", "",   "t.traj/"};
const std::vector<std::string> kMovies = {"m.mp4", "m.gif", "m.avi",    "../m.mp4", "/tmp/m.mp4",
                                          "",      ".mp4",  "a\"b.mp4", "m.MP4"};
const std::vector<std::string> kStray = {"--frobnicate", "-z",         "--",        "-",
                                         "---",          "--set",      "--fps",     "--out",
                                         "--help",       "extra.toml", "--frames=1"};

template <class Pick>
std::size_t any_of(const std::vector<std::size_t>& from, Pick& pick) {
  return from[pick(from.size())];
}

// The options of `saltation run` that take a value (the others are flags).
bool takes_value(const std::string& token) {
  static const std::set<std::string> kWithValue = {
      "--set", "--out", "--bed-cache", "--fps", "--size", "--color-by", "--movie", "--trajectory"};
  return kWithValue.count(token) > 0;
}

// One mutation of the command line (tokens[0] is "run"); returns what it did. An option the line
// has already (--out, --fps) gets a new value; others go in between two arguments (now and then
// anywhere, between an option and its value too).
std::string mutate_options(std::vector<std::string>& tokens, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  auto any = [&](const std::vector<std::string>& from) { return from[pick(from.size())]; };
  auto set_value = [&](const std::string& option, const std::string& value) {
    const auto it = std::find(tokens.begin(), tokens.end(), option);
    if (it == tokens.end() || it + 1 == tokens.end()) return "nothing (no " + option + ")";
    *(it + 1) = value;
    return option + " " + shell_quoted(value);
  };
  std::vector<std::string> added;
  switch (pick(10)) {
    case 0: {
      const std::string key = any(kKeys);
      added = {"--set", pick(8) == 0 ? key : key + "=" + any(kOptionValues)};
      break;
    }
    case 1:
      return set_value("--fps", any(kOptionValues));
    case 2:
      added = {"--size", pick(3) == 0 ? any(kOptionValues) : any(kSizes)};
      break;
    case 3:
      added = {"--color-by", pick(2) == 0 ? any(kOptionValues) : any(kColorWords)};
      break;
    case 4:
      added = {"--movie", any(kMovies)};
      break;
    case 5:
      added = {"--trajectory", any(kFiles)};
      break;
    case 6:
      added = {any(std::vector<std::string>{"--frames", "--no-render", "-q", "--quiet"})};
      break;
    case 7:
      added = {any(kStray)};
      break;
    case 8: {
      // A token dropped (never the bed cache's: its default is outside root), which leaves an
      // option without its value or a value without its option.
      const std::size_t i = 1 + pick(tokens.size() - 1);
      if (tokens[i] == "--bed-cache" || tokens[i - 1] == "--bed-cache")
        return "nothing (the bed cache stays)";
      const std::string what = "dropped " + shell_quoted(tokens[i]);
      tokens.erase(tokens.begin() + static_cast<long>(i));
      return what;
    }
    default:
      // The same output folder written otherwise, or none.
      return set_value("--out", any(std::vector<std::string>{"out/", "./out", "", "out//"}));
  }
  std::vector<std::size_t> between;  // positions not between an option and its value
  for (std::size_t at = 1; at <= tokens.size(); ++at)
    if (!takes_value(tokens[at - 1])) between.push_back(at);
  const std::size_t at =
      pick(6) == 0 || between.empty() ? 1 + pick(tokens.size()) : any_of(between, pick);
  tokens.insert(tokens.begin() + static_cast<long>(at), added.begin(), added.end());
  std::string what = "added";
  for (const std::string& t : added) what += " " + shell_quoted(t);
  return what + " at " + std::to_string(at);
}

TEST(Fuzz, MutatedRunOptionsEndWithZeroTwoOrThreeAndWriteOnlyTheirOutputFolder) {
  // 250 command lines of one or two mutations: 17 s on the shared two-core machine (three in
  // four are refused by the option parser or the scene reader; the bed comes from the cache).
  // When written: 66 ran, 184 refused, no numerical failure. It found `--out --frames` (and
  // --trajectory -q, ...) taken as a folder or file named after the option
  // (Cli.AnOptionIsNotTakenForTheValueOfTheOptionBeforeIt).
  constexpr int kCases = 250;
  const fs::path root = cli::temp("fuzz", "options");
  fs::remove_all(root);
  fs::create_directories(root / "cache");
  fs::copy_file(cli::source("assets/scenes/test_small_bed.toml"), root / "scene.toml");
  // Two frames due (at 2000 frames/s), should a mutation ask for them.
  const std::vector<std::string> base = {"run",   "scene.toml", "--set", "run.duration=0.001",
                                         "--fps", "2000",       "-q",    "--bed-cache",
                                         "cache", "--out",      "out"};
  std::mt19937_64 rng(20110902);
  int counts[4] = {0, 0, 0, 0};  // exit 0, 2, 3, other
  const auto start = std::chrono::steady_clock::now();
  for (int n = 0; n < kCases; ++n) {
    std::vector<std::string> tokens = base;
    std::string what;
    const int mutations = 1 + static_cast<int>(rng() % 2);
    for (int m = 0; m < mutations; ++m) what += "\n  " + mutate_options(tokens, rng);
    std::string args;
    for (const std::string& t : tokens) args += (args.empty() ? "" : " ") + shell_quoted(t);
    const fs::path out = root / "out";
    // In root, so an output that escapes the output folder shows up there; the bed cache's
    // default is root's too, should --bed-cache be lost.
    const cli::Result r =
        cli::run(args, "cd " + root.string() + " && SALTATION_BED_CACHE=cache timeout -s KILL 60 ");
    SCOPED_TRACE("case " + std::to_string(n) + ":" + what + "\ncommand: saltation " + args +
                 "\noutput:\n" + r.output);
    const bool known = r.status == 0 || r.status == 2 || r.status == 3;
    ++counts[r.status == 0 ? 0 : r.status == 2 ? 1 : r.status == 3 ? 2 : 3];
    EXPECT_TRUE(known) << "exit status " << r.status;
    if (r.status == 2) EXPECT_FALSE(fs::exists(out)) << "bad input left an output folder";
    std::set<std::string> left = entries(root);
    for (const char* mine : {"scene.toml", "cache", "out"}) left.erase(mine);
    EXPECT_TRUE(left.empty()) << "written outside the output folder: " << *left.begin();
    for (const std::string& name : left) fs::remove_all(root / name);
    fs::remove_all(out);
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "fuzz: %d command lines in %.1f s: %d ran, %d refused (exit 2), %d numerical "
      "failures, %d other\n",
      kCases, seconds, counts[0], counts[1], counts[2], counts[3]);
  EXPECT_GT(counts[0], 0) << "some mutations must leave a command that runs";
  EXPECT_GT(counts[1], 0) << "some mutations must be refused";
  fs::remove_all(root);
}

}  // namespace
