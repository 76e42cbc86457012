// A run's folder on disk: what it holds (nothing, a finished run, a damaged one), damaged ones
// moved aside rather than deleted, the leftovers of killed sweeps of this host removed (those of
// other hosts and live processes kept), and the records of run.json read back.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli_harness.h"
#include "app/sweep/run_folder.h"

namespace fs = std::filesystem;
using namespace saltation::sweep;
using saltation::testing::cli::temp;

TEST(RunFolder, ARecordIsAbsentFinishedOrDamaged) {
  const fs::path dir = temp("run-folder", "record"), run = dir / "seed_1";
  EXPECT_EQ(read_record(run).state, RunRecord::kAbsent);
  fs::create_directories(run);
  RunRecord r = read_record(run);
  EXPECT_EQ(r.state, RunRecord::kDamaged);
  EXPECT_EQ(r.why, "summary.json is missing");
  std::ofstream(run / "summary.json") << "{}";
  EXPECT_EQ(read_record(run).why, "run.json is missing");
  std::ofstream(run / "run.json") << "{\"branch\": ";  // cut short
  EXPECT_EQ(read_record(run).why, "run.json is damaged");
  EXPECT_FALSE(read_json(run / "run.json"));
  std::ofstream(run / "run.json") << "{\"branch\": \"down\"}";
  r = read_record(run);
  EXPECT_EQ(r.state, RunRecord::kFinished);
  ASSERT_TRUE(r.info);
  EXPECT_EQ(r.info->at("branch"), "down");
  fs::remove_all(dir);
}

TEST(RunFolder, DamagedFoldersAreSetAsideNumbered) {
  const fs::path dir = temp("run-folder", "aside"), run = dir / "seed_1";
  fs::create_directories(run);
  const fs::path first = set_aside(run);
  EXPECT_EQ(first, fs::path(run.string() + ".damaged-1"));
  EXPECT_FALSE(fs::exists(run));
  fs::create_directories(run);
  EXPECT_EQ(set_aside(run), fs::path(run.string() + ".damaged-2"));
  EXPECT_TRUE(is_set_aside(first));
  EXPECT_FALSE(is_set_aside(run));
  EXPECT_TRUE(is_temporary(run.string() + temporary_suffix()));
  EXPECT_FALSE(is_temporary(run));
  fs::remove_all(dir);
}

TEST(RunFolder, LeftoversOfGoneProcessesOfThisHostAreRemoved) {
  const fs::path dir = temp("run-folder", "stale"), run = dir / "seed_1";
  const std::string suffix = temporary_suffix();
  ASSERT_EQ(suffix.rfind(".tmp-" + std::to_string(::getpid()) + "@", 0), 0u) << suffix;
  const std::string host = suffix.substr(suffix.find('@'));
  // A process that is gone: a child that has ended and been waited for.
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);
  const fs::path mine = run.string() + suffix;
  const fs::path gone = run.string() + ".tmp-" + std::to_string(child) + host;
  const fs::path alive = run.string() + ".tmp-1" + host;  // init lives on
  const fs::path elsewhere = run.string() + ".tmp-" + std::to_string(child) + "@another-host";
  const fs::path other_run = (dir / "seed_2").string() + ".tmp-" + std::to_string(child) + host;
  for (const fs::path& p : {mine, gone, alive, elsewhere, other_run}) fs::create_directories(p);
  // A checkpoint's temporary file, of a process killed while it wrote it, and of one alive.
  const fs::path checkpoint = run.string() + ".checkpoint",
                 torn = checkpoint.string() + ".tmp-" + std::to_string(child),
                 writing = checkpoint.string() + ".tmp-1";
  for (const fs::path& p : {checkpoint, torn, writing}) std::ofstream(p) << "bytes";
  remove_stale(run);
  EXPECT_FALSE(fs::exists(mine));
  EXPECT_FALSE(fs::exists(gone));
  EXPECT_TRUE(fs::exists(alive));
  EXPECT_TRUE(fs::exists(elsewhere));
  EXPECT_TRUE(fs::exists(other_run));
  EXPECT_FALSE(fs::exists(torn));
  EXPECT_TRUE(fs::exists(writing));
  EXPECT_TRUE(fs::exists(checkpoint)) << "the checkpoint itself is the next start's";
  fs::remove_all(dir);
}

TEST(RunFolder, NumbersAndTheLifetimeRecordReadBack) {
  const nlohmann::json j = {{"a", 1.5}, {"b", "text"}};
  EXPECT_EQ(json_number(j, "a"), 1.5);
  EXPECT_TRUE(std::isnan(json_number(j, "b")));
  EXPECT_EQ(json_number(j, "c", 7), 7);
  RunLifetime l;
  l.lifetime = 2.5, l.censored = true, l.live_q = 0.01, l.live_error = 0.002;
  l.live_seconds = 1.75, l.airborne = 3.5;
  const RunLifetime back = lifetime_of(lifetime_json(l));
  EXPECT_EQ(back.lifetime, 2.5);
  EXPECT_TRUE(back.censored);
  EXPECT_EQ(back.live_q, 0.01);
  EXPECT_EQ(back.live_error, 0.002);
  EXPECT_EQ(back.live_seconds, 1.75);
  EXPECT_EQ(back.airborne, 3.5);
  // A record of an older version, with fewer keys.
  const RunLifetime old = lifetime_of({{"lifetime", 1.0}});
  EXPECT_FALSE(old.censored);
  EXPECT_TRUE(std::isnan(old.live_q));
  EXPECT_EQ(old.live_seconds, 0);
}
