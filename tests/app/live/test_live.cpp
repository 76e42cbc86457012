// `saltation live` as a command: the scene and the script are checked before anything is made
// (errors named by line), the example lessons pass the check, and a session that only runs is
// `saltation run` bit for bit.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <utility>
#include <vector>

#include "app/cli_harness.h"

namespace fs = std::filesystem;

namespace {

using namespace saltation::testing::cli;

fs::path temp(const std::string& name) {
  return saltation::testing::cli::temp("live", name);
}

}  // namespace

TEST(Live, ASessionThatOnlyRunsIsTheRunBitForBit) {
  // One run loop: a live session that switches nothing samples, steps and measures exactly as
  // `saltation run` does over the same time (the window set, since an open-ended session cannot
  // take it as a fraction of a duration).
  const fs::path live = temp("same-live"), run = temp("same-run");
  const std::string sets = " --set measure.start=0.02 --set run.duration=0.05";
  ASSERT_EQ(run_with_input("live " + scene("test_small_bed.toml") + sets +
                               " --no-bed-cache --out " + live.string(),
                           "run 0.05\n")
                .status,
            0);
  ASSERT_EQ(run_with_input("run " + scene("test_small_bed.toml") + sets +
                               " --no-render --no-bed-cache --out " + run.string(),
                           "")
                .status,
            0);
  for (const char* file : {"timeseries.csv", "profiles.csv"}) {
    EXPECT_FALSE(read_text(run / file).empty()) << file;
    EXPECT_EQ(read_text(live / file), read_text(run / file)) << file;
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
    const Streams r =
        run_with_input("live " + scene("test_small_bed.toml") + " --out " + out.string(), script);
    EXPECT_EQ(r.status, 2) << script;
    EXPECT_NE(r.err.find(expect), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(out)) << script;
  }
  // The same from a file, named by its path.
  const fs::path file = temp("lesson.txt");
  std::ofstream(file) << "run 0.1\nfly away\n";
  const Streams r = run_with_input("live " + scene("test_small_bed.toml") + " --script " +
                                       file.string() + " --out " + out.string(),
                                   "");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(file.string() + ":2: unknown command 'fly'"), std::string::npos) << r.err;
  fs::remove(file);
}

TEST(Live, ExampleLessonsParse) {
  const fs::path dir = fs::path(SALTATION_SOURCE_DIR) / "assets" / "lessons";
  int lessons = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() != ".txt") continue;
    ++lessons;
    const Streams r = run_with_input(
        "live " + scene("onset.toml") + " --check --script " + e.path().string(), "");
    EXPECT_EQ(r.status, 0) << e.path() << ": " << r.err;
  }
  EXPECT_GE(lessons, 1);
}
