// A seeded fuzz test of the scene reader and what follows it: the shipped scenes, each mutated a
// few times over (a line deleted or duplicated, a character replaced, a number replaced by an edge
// value), run for 2 ms by the program. Whatever the input, the program must end with 0 (ran),
// 2 (bad input) or 3 (numerical failure), never crash, hang or throw past main; on 2 it must
// leave no output folder; and it must write nothing but the output folder and the bed cache.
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
  // soft to hold it).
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

}  // namespace
