// Sweeps as a user meets them (the binary SALTATION_EXE): the reduced plan runs and merges into a
// row per run; a killed sweep restarts without losing or repeating a run; two shards cover every
// run once and merge to bit-identical results; and the fits behind Fig. 3 return known
// parameters, with honest uncertainties, from synthetic data.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "app/cli_harness.h"
#include "app/sweep/figures.h"
#include "app/sweep/sweep.h"
#include "core/model.h"

namespace fs = std::filesystem;
using saltation::sweep::fit_flux;
using saltation::sweep::fit_settling;
using saltation::sweep::flux_law;
using saltation::sweep::settling_law;

namespace {

fs::path temp(const std::string& name) {
  return saltation::testing::cli::temp("sweep", name);
}

// One bed cache (and one sweep of the reduced plan) for the whole test binary, removed at the end.
struct BedCache : ::testing::Environment {
  void TearDown() override {
    fs::remove_all(temp("beds"));
    fs::remove_all(temp("reduced"));
  }
};
const auto* const kBedCacheEnvironment = ::testing::AddGlobalTestEnvironment(new BedCache);

std::string bed_cache() {
  return " --bed-cache " + temp("beds").string();
}

using saltation::testing::cli::read_text;
using saltation::testing::cli::Result;
using saltation::testing::cli::source;
using saltation::testing::cli::spawn;
using saltation::testing::cli::wait_for;

Result run_saltation(const std::string& args) {
  return saltation::testing::cli::run(args);
}

/// results.csv as rows of named cells, keyed by "branch theta seed".
std::map<std::string, std::map<std::string, std::string>> results(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  {
    std::stringstream h(line);
    std::string cell;
    while (std::getline(h, cell, ',')) header.push_back(cell);
  }
  std::map<std::string, std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    std::stringstream l(line);
    std::string cell;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; std::getline(l, cell, ','); ++i)
      if (i < header.size()) row[header[i]] = cell;
    rows[row["branch"] + " " + row["theta"] + " " + row["seed"]] = row;
  }
  return rows;
}

/// Finished run folders (relative, e.g. runs/trigger/theta_0.1/seed_1) of a sweep folder.
std::set<std::string> finished_runs(const fs::path& dir) {
  std::set<std::string> out;
  if (!fs::exists(dir / "runs")) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir / "runs"))
    if (e.path().filename() == "summary.json" &&
        e.path().parent_path().filename().string().find(".tmp-") == std::string::npos)
      out.insert(fs::relative(e.path().parent_path(), dir).string());
  return out;
}

std::vector<fs::path> temporary_runs(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::exists(dir / "runs")) return out;
  for (const auto& e : fs::recursive_directory_iterator(dir / "runs"))
    if (e.is_directory() && e.path().filename().string().find(".tmp-") != std::string::npos)
      out.push_back(e.path());
  return out;
}

const std::vector<std::string> kReducedRuns = {
    "trigger 0.005 1", "trigger 0.02 1", "trigger 0.05 1", "trigger 0.1 1",
    "down 0.005 1",    "down 0.02 1",    "down 0.05 1",    "down 0.1 1"};

// The reduced plan, swept once per test process.
const fs::path& reduced_sweep() {
  static const fs::path dir = [] {
    const fs::path d = temp("reduced");
    fs::remove_all(d);
    const auto start = std::chrono::steady_clock::now();
    const Result r = run_saltation("sweep " + source("assets/plans/reduced.toml") + " --out " +
                                   d.string() + " --jobs 2" + bed_cache());
    const double wall =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::printf("reduced plan: %.1f s wall\n", wall);
    EXPECT_EQ(r.status, 0) << r.output;
    return d;
  }();
  return dir;
}

}  // namespace

TEST(Sweep, ReducedPlanRunsAndMergesARowPerRun) {
  const fs::path& dir = reduced_sweep();
  const auto rows = results(dir / "results.csv");
  ASSERT_EQ(rows.size(), kReducedRuns.size());
  for (const std::string& key : kReducedRuns) {
    ASSERT_TRUE(rows.count(key)) << key;
    const auto& row = rows.at(key);
    EXPECT_EQ(row.at("status"), "ok") << key;
    for (const char* file : {"summary.json", "timeseries.csv", "profiles.csv", "run.json"})
      EXPECT_TRUE(fs::exists(dir / row.at("run") / file)) << key << ": " << file;
    EXPECT_EQ(row.at("t_target"), key.rfind("down", 0) == 0 ? "0.5" : "0") << key;
  }
  EXPECT_TRUE(temporary_runs(dir).empty());
  // Strong wind keeps the flux going; far below onset it stops, and the run says when.
  EXPECT_EQ(rows.at("trigger 0.1 1").at("sustained"), "true");
  EXPECT_GT(std::stod(rows.at("trigger 0.1 1").at("q_tilde")), 0.01);
  EXPECT_EQ(rows.at("trigger 0.005 1").at("settled"), "true");
  EXPECT_GT(std::stod(rows.at("trigger 0.005 1").at("settling_time")), 0.0);
  // A down run starts saltating at theta = 0.1 and ends at its target.
  const std::string ts = read_text(dir / rows.at("down 0.02 1").at("run") / "timeseries.csv");
  std::istringstream lines(ts);
  std::string line, first, last;
  std::getline(lines, line);
  std::getline(lines, first);
  while (std::getline(lines, line))
    if (!line.empty()) last = line;
  EXPECT_NEAR(std::stod(first.substr(first.rfind(',') + 1)), 0.1, 1e-12);
  EXPECT_NEAR(std::stod(last.substr(last.rfind(',') + 1)), 0.02, 1e-12);
  EXPECT_GT(std::stoi(rows.at("down 0.02 1").at("airborne_at_target")), 0);
  // Figures and the CSVs behind them.
  for (const char* f : {"fig3.csv", "fits.csv", "fits.json", "fig2.csv"})
    EXPECT_TRUE(fs::exists(dir / "figures" / f)) << f;
  for (const char* f : {"fig2.png", "fig3a.png", "fig3b.png", "fig3c.png"})
    EXPECT_TRUE(fs::exists(dir / "figures" / f)) << f;
  // A second sweep of a finished folder runs nothing and changes nothing.
  const std::string before = read_text(dir / "results.csv");
  const Result again = run_saltation("sweep " + source("assets/plans/reduced.toml") + " --out " +
                                     dir.string() + bed_cache());
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_NE(again.output.find("ran 0 runs"), std::string::npos) << again.output;
  EXPECT_NE(again.output.find("8 finished before"), std::string::npos) << again.output;
  const auto rows2 = results(dir / "results.csv");
  for (const std::string& key : kReducedRuns)
    EXPECT_EQ(rows2.at(key).at("q_tilde"), rows.at(key).at("q_tilde"));
}

TEST(Sweep, KilledSweepRestartsWithoutLosingOrRepeatingARun) {
  const fs::path plan = temp("tiny.toml"), dir = temp("killed"), log = temp("killed.log");
  fs::remove_all(dir);
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1, 0.08, 0.06, 0.04]\nseeds = [1]\nduration = "
                         "0.25\nbranches = [\"trigger\"]\n";
  const std::vector<std::string> args = {
      "sweep",  plan.string(), "--out",       dir.string(),
      "--jobs", "1",           "--bed-cache", temp("beds").string()};
  const pid_t child = spawn(args, log);
  // Kill it as soon as its first run is finished.
  std::set<std::string> done;
  for (int i = 0; i < 6000 && done.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    done = finished_runs(dir);
  }
  ::kill(child, SIGKILL);
  EXPECT_EQ(wait_for(child), -1);  // killed, not exited
  done = finished_runs(dir);
  ASSERT_GE(done.size(), 1u) << read_text(log);
  ASSERT_LT(done.size(), 4u) << "the sweep finished before it was killed";
  std::map<std::string, fs::file_time_type> stamps;
  for (const auto& run : done) stamps[run] = fs::last_write_time(dir / run / "summary.json");
  // A half run is never taken for a finished one.
  const Result merged = run_saltation("merge " + dir.string() + " --no-figures");
  ASSERT_EQ(merged.status, 0) << merged.output;
  EXPECT_EQ(results(dir / "results.csv").size(), done.size());

  const Result restart = run_saltation("sweep " + plan.string() + " --out " + dir.string() +
                                       " --jobs 1" + bed_cache());
  ASSERT_EQ(restart.status, 0) << restart.output;
  EXPECT_NE(restart.output.find(std::to_string(done.size()) + " finished before"),
            std::string::npos)
      << restart.output;
  EXPECT_NE(restart.output.find("ran " + std::to_string(4 - done.size()) + " run"),
            std::string::npos)
      << restart.output;
  EXPECT_EQ(finished_runs(dir).size(), 4u);
  EXPECT_TRUE(temporary_runs(dir).empty());
  for (const auto& [run, stamp] : stamps) {
    EXPECT_EQ(fs::last_write_time(dir / run / "summary.json"), stamp) << run << " was run again";
    nlohmann::json info;
    std::ifstream(dir / run / "run.json") >> info;
    EXPECT_EQ(info["pid"].get<long>(), static_cast<long>(child)) << run;
  }
  EXPECT_EQ(results(dir / "results.csv").size(), 4u);
  fs::remove_all(dir);
  fs::remove(plan);
  fs::remove(log);
}

// Ctrl-C killed a sweep where it stood (its half runs left for the next start to clear, nothing
// said). Now SIGINT or SIGTERM stop it between steps: the finished runs stay, the run under way is
// checkpointed, not recorded as finished, the sweep says what it kept and exits 128 + the signal,
// and the same command resumes, the stopped run from its checkpoint. Started with SIGHUP ignored
// (nohup), it stays ignored.
TEST(Sweep, InterruptedSweepKeepsItsFinishedRunsAndResumes) {
  const fs::path plan = temp("interrupted.toml"), dir = temp("interrupted"),
                 log = temp("interrupted.log");
  fs::remove_all(dir);
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1, 0.08, 0.06]\nseeds = [1]\nduration = 0.5\n"
                         "branches = [\"trigger\"]\nstop_when_settled = false\n";
  const std::vector<std::string> args = {
      "sweep",  plan.string(), "--out",       dir.string(),
      "--jobs", "1",           "--bed-cache", temp("beds").string()};
  // Signalled with the first run finished and the second under way: one to keep, one to drop, one
  // to go.
  struct sigaction ignore {
  }, previous{};
  ignore.sa_handler = SIG_IGN;
  ::sigaction(SIGHUP, &ignore, &previous);  // the child inherits it, as under nohup
  const pid_t child = spawn(args, log);
  ::sigaction(SIGHUP, &previous, nullptr);
  std::set<std::string> done;
  for (int i = 0; i < 30000 && done.empty(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
    done = finished_runs(dir);
  }
  ASSERT_EQ(done.size(), 1u) << read_text(log);
  for (int i = 0; i < 3000 && temporary_runs(dir).empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(temporary_runs(dir).size(), 1u) << read_text(log);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // well into its steps
  // A hang-up it handled would make the SIGINT after it a second signal: an exit at once,
  // without the report checked below.
  ::kill(child, SIGHUP);
  ::kill(child, SIGINT);
  const int status = wait_for(child);
  const std::string output = read_text(log);
  EXPECT_EQ(status, 128 + SIGINT) << output;
  EXPECT_NE(output.find("SIGINT: kept 1 finished run of 3 in " + dir.string()), std::string::npos)
      << output;
  EXPECT_NE(output.find("1 stopped under way: runs/trigger/theta_0.08/seed_1 (checkpointed)"),
            std::string::npos)
      << output;
  EXPECT_TRUE(fs::exists(dir / "runs/trigger/theta_0.08/seed_1.checkpoint"));
  const Result list =
      run_saltation("sweep " + plan.string() + " --out " + dir.string() + " --list" + bed_cache());
  EXPECT_NE(list.output.find("runs/trigger/theta_0.08/seed_1  0.5 s (checkpointed at t = "),
            std::string::npos)
      << list.output;
  EXPECT_EQ(finished_runs(dir), done);
  EXPECT_TRUE(temporary_runs(dir).empty());
  EXPECT_FALSE(fs::exists(dir / "results.csv")) << "an interrupted sweep does not merge";

  const Result restart = run_saltation("sweep " + plan.string() + " --out " + dir.string() +
                                       " --jobs 1" + bed_cache());
  ASSERT_EQ(restart.status, 0) << restart.output;
  EXPECT_NE(restart.output.find("ran 2 runs (0 failed), 1 finished before"), std::string::npos)
      << restart.output;
  EXPECT_EQ(finished_runs(dir).size(), 3u);
  EXPECT_EQ(results(dir / "results.csv").size(), 3u);
  nlohmann::json summary;
  std::ifstream(dir / "runs/trigger/theta_0.08/seed_1/summary.json") >> summary;
  EXPECT_EQ(summary["checkpoint_restarts"].size(), 1u) << "it went on from its checkpoint";
  EXPECT_FALSE(fs::exists(dir / "runs/trigger/theta_0.08/seed_1.checkpoint")) << "served";
  fs::remove_all(dir);
  fs::remove(plan), fs::remove(log);
}

// A sweep killed outright (SIGKILL: the end of a session, a machine that went down) in the middle
// of a run: the next start goes on from the run's last periodic checkpoint, and the run's
// outputs are those of the same run made in one go.
TEST(Sweep, ARunKilledInTheMiddleGoesOnFromItsCheckpointWithTheOutputsOfARunInOneGo) {
  const fs::path plan = temp("checkpointed.toml"), dir = temp("checkpointed"),
                 whole = temp("checkpointed-whole"), log = temp("checkpointed.log");
  for (const auto& d : {dir, whole}) fs::remove_all(d);
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1]\nseeds = [1]\nduration = 1.0\n"
                         "branches = [\"trigger\"]\nstop_when_settled = false\n";
  const std::string sweep = "sweep " + plan.string() + " --jobs 1" + bed_cache();
  const Result in_one_go = run_saltation(sweep + " --out " + whole.string());
  ASSERT_EQ(in_one_go.status, 0) << in_one_go.output;

  const std::string run = "runs/trigger/theta_0.1/seed_1";
  const pid_t child = spawn({"sweep", plan.string(), "--out", dir.string(), "--jobs", "1",
                             "--bed-cache", temp("beds").string(), "--checkpoint-every", "0.05"},
                            log);
  for (int i = 0; i < 30000 && !fs::exists(dir / (run + ".checkpoint")); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ::kill(child, SIGKILL);
  EXPECT_EQ(wait_for(child), -1);
  ASSERT_TRUE(finished_runs(dir).empty()) << "the run ended before it was killed";
  ASSERT_TRUE(fs::exists(dir / (run + ".checkpoint"))) << read_text(log);

  const Result restart = run_saltation(sweep + " --out " + dir.string());
  ASSERT_EQ(restart.status, 0) << restart.output;
  for (const char* f : {"timeseries.csv", "profiles.csv"})
    EXPECT_EQ(read_text(dir / run / f), read_text(whole / run / f)) << f;
  nlohmann::json summary;
  std::ifstream(dir / run / "summary.json") >> summary;
  ASSERT_EQ(summary["checkpoint_restarts"].size(), 1u);
  EXPECT_GT(summary["checkpoint_restarts"][0]["t"].get<double>(), 0.0);
  EXPECT_LT(summary["checkpoint_restarts"][0]["t"].get<double>(), 1.0);
  EXPECT_FALSE(fs::exists(dir / (run + ".checkpoint"))) << "a finished run's checkpoint is gone";
  for (const auto& d : {dir, whole}) fs::remove_all(d);
  fs::remove(plan), fs::remove(log);
}

TEST(Sweep, TwoShardsCoverEveryRunOnceAndMergeToTheSameResults) {
  const fs::path& full = reduced_sweep();
  const fs::path a = temp("shard0"), b = temp("shard1"), merged = temp("merged");
  for (const auto& d : {a, b, merged}) fs::remove_all(d);
  const std::string plan = source("assets/plans/reduced.toml");
  // Both at once, sharing the bed cache.
  const pid_t p0 = spawn({"sweep", plan, "--shard", "0/2", "--jobs", "1", "--out", a.string(),
                          "--bed-cache", temp("beds").string()},
                         temp("s0.log"));
  const pid_t p1 = spawn({"sweep", plan, "--shard", "1/2", "--jobs", "1", "--out", b.string(),
                          "--bed-cache", temp("beds").string()},
                         temp("s1.log"));
  ASSERT_EQ(wait_for(p0), 0) << read_text(temp("s0.log"));
  ASSERT_EQ(wait_for(p1), 0) << read_text(temp("s1.log"));
  const auto ra = finished_runs(a), rb = finished_runs(b);
  EXPECT_EQ(ra.size() + rb.size(), kReducedRuns.size());
  for (const auto& run : ra) EXPECT_FALSE(rb.count(run)) << run << " ran in both shards";
  std::set<std::string> all(ra);
  all.insert(rb.begin(), rb.end());
  EXPECT_EQ(all, finished_runs(full));
  EXPECT_FALSE(fs::exists(a / "results.csv")) << "a shard alone does not merge";

  const Result r =
      run_saltation("merge " + a.string() + " " + b.string() + " --out " + merged.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto m = results(merged / "results.csv"), f = results(full / "results.csv");
  ASSERT_EQ(m.size(), f.size());
  for (const auto& [key, row] : f) {
    ASSERT_TRUE(m.count(key)) << key;
    for (const char* col :
         {"q_tilde", "error", "settled", "settling_time", "t_end", "steps", "q_tilde_at_target"})
      EXPECT_EQ(m.at(key).at(col), row.at(col)) << key << ": " << col;
    EXPECT_TRUE(fs::exists(merged / m.at(key).at("run") / "timeseries.csv")) << m.at(key).at("run");
  }
  EXPECT_TRUE(fs::exists(merged / "figures" / "fits.json"));
  // Merging a folder with itself counts each run once.
  const Result twice = run_saltation("merge " + a.string() + " " + a.string() + " --out " +
                                     merged.string() + " --no-figures");
  EXPECT_NE(twice.output.find("found twice"), std::string::npos) << twice.output;
  EXPECT_EQ(results(merged / "results.csv").size(), ra.size());
  for (const auto& d : {a, b, merged}) fs::remove_all(d);
  fs::remove(temp("s0.log"));
  fs::remove(temp("s1.log"));
}

/// The tiny plan of the tests below: 4 runs of 0.25 s of the small bed.
fs::path tiny_plan(const std::string& name) {
  const fs::path plan = temp(name + ".toml");
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1, 0.08, 0.06, 0.04]\nseeds = [1]\nduration = "
                         "0.25\nbranches = [\"trigger\"]\n";
  return plan;
}

/// Run folders with a whole record, set-aside copies not counted.
std::set<std::string> kept_runs(const fs::path& dir) {
  std::set<std::string> out;
  for (const std::string& run : finished_runs(dir))
    if (run.find(".damaged-") == std::string::npos) out.insert(run);
  return out;
}

void cut_in_half(const fs::path& file) {
  const std::string text = read_text(file);
  std::ofstream(file) << text.substr(0, text.size() / 2);
}

// A finished run whose record is damaged was once counted as finished but missing from
// results.csv (summary.json cut short), rerun at every restart with its result dropped
// (summary.json deleted), or called "a finished run of another plan" (run.json cut short). Each
// is now said, made again, and the damaged folder set aside, not deleted.
TEST(Sweep, DamagedRecordsAreMadeAgainAndSetAside) {
  const fs::path plan = tiny_plan("damaged"), dir = temp("damaged");
  fs::remove_all(dir);
  const std::string sweep =
      "sweep " + plan.string() + " --out " + dir.string() + " --jobs 2" + bed_cache();
  const Result first = run_saltation(sweep);
  ASSERT_EQ(first.status, 0) << first.output;
  const std::set<std::string> runs = kept_runs(dir);
  ASSERT_EQ(runs.size(), 4u);
  auto run = runs.begin();
  const fs::path cut_summary = dir / *run++, lost_summary = dir / *run++, cut_info = dir / *run++;
  cut_in_half(cut_summary / "summary.json");
  fs::remove(lost_summary / "summary.json");
  cut_in_half(cut_info / "run.json");

  const Result merged = run_saltation("merge " + dir.string() + " --no-figures");
  EXPECT_EQ(merged.status, 0) << merged.output;
  EXPECT_NE(merged.output.find(cut_summary.string() + ": summary.json is damaged"),
            std::string::npos)
      << merged.output;
  EXPECT_EQ(results(dir / "results.csv").size(), 1u);

  const Result again = run_saltation(sweep);
  ASSERT_EQ(again.status, 0) << again.output;
  for (const std::string& said : {cut_summary.string() + ": summary.json is damaged",
                                  lost_summary.string() + ": summary.json is missing",
                                  cut_info.string() + ": run.json is damaged",
                                  std::string("ran 3 runs"), std::string("1 finished before")})
    EXPECT_NE(again.output.find(said), std::string::npos) << said << "\n" << again.output;
  EXPECT_EQ(kept_runs(dir), runs);
  EXPECT_EQ(results(dir / "results.csv").size(), 4u);
  for (const fs::path& damaged : {cut_summary, lost_summary, cut_info})
    EXPECT_TRUE(fs::exists(damaged.string() + ".damaged-1")) << damaged;
  fs::remove_all(dir);
  fs::remove(plan);
}

// Two sweeps into one folder once both made every run. They now share the runs: each run is made
// once, by one of them, and both end with the whole plan merged.
TEST(Sweep, TwoSweepsIntoOneFolderShareTheRuns) {
  const fs::path plan = tiny_plan("shared"), dir = temp("shared");
  fs::remove_all(dir);
  const std::vector<std::string> args = {
      "sweep",  plan.string(), "--out",       dir.string(),
      "--jobs", "1",           "--bed-cache", temp("beds").string()};
  const fs::path log_a = temp("shared_a.log"), log_b = temp("shared_b.log");
  const pid_t a = spawn(args, log_a), b = spawn(args, log_b);
  const int status_a = wait_for(a), status_b = wait_for(b);
  const std::string out_a = read_text(log_a), out_b = read_text(log_b);
  ASSERT_EQ(status_a, 0) << out_a;
  ASSERT_EQ(status_b, 0) << out_b;
  auto ran = [](const std::string& log) {
    const auto at = log.find(": ran ");
    return at == std::string::npos ? -1 : std::stoi(log.substr(at + 6));
  };
  EXPECT_EQ(ran(out_a) + ran(out_b), 4) << out_a << "\n" << out_b;
  EXPECT_EQ(kept_runs(dir).size(), 4u);
  EXPECT_EQ(results(dir / "results.csv").size(), 4u);
  for (const std::string& run : kept_runs(dir)) {
    nlohmann::json info;
    std::ifstream(dir / run / "run.json") >> info;
    const long pid = info["pid"].get<long>();
    EXPECT_TRUE(pid == a || pid == b) << run;
  }
  fs::remove_all(dir);
  fs::remove(plan), fs::remove(log_a), fs::remove(log_b);
}

TEST(Sweep, BadPlansAndShardsAreRefused) {
  const fs::path plan = temp("bad.toml"), dir = temp("bad-out");
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1]\nduration = 0.1\nbranchs = [\"trigger\"]\n";
  Result r = run_saltation("sweep " + plan.string() + " --out " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(plan.string() + ":5: plan.branchs: unknown key"), std::string::npos)
      << r.output;
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1]\nduration = 0.1\nbranches = [\"trigger\"]\nset = "
                         "[\"wind.shelds=1\"]\n";
  r = run_saltation("sweep " + plan.string() + " --out " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("did you mean wind.shields"), std::string::npos) << r.output;
  // A shard index past the count, no index, a count past an int, trailing text.
  for (const char* shard : {"2/2", "/2", "0/4294967297", "1/2x", "-1/2"}) {
    r = run_saltation("sweep " + source("assets/plans/reduced.toml") + " --shard " + shard +
                      " --out " + dir.string());
    EXPECT_EQ(r.status, 2) << shard << "\n" << r.output;
    EXPECT_NE(r.output.find("--shard"), std::string::npos) << r.output;
  }
  EXPECT_FALSE(fs::exists(dir));
  // Merging a folder that is no sweep (a typo) is refused, and makes no folder.
  r = run_saltation("merge " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no sweep folder"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir));
  fs::remove(plan);
}

// A plan's Shields numbers keep to the scene's bound for wind.shields, named by the plan's key
// (they became --set wind.shields of every run, and 1e308 a numerical failure).
TEST(Sweep, PlanShieldsPastTheScenesBoundAreRefusedNamingThePlansKey) {
  const fs::path plan = temp("big_theta.toml"), dir = temp("big_theta-out");
  const std::string head = "[plan]\nscene = \"" + source("assets/scenes/test_small_bed.toml") +
                           "\"\nduration = 0.1\nbranches = [\"trigger\", \"down\"]\n";
  std::ofstream(plan) << head << "shields = [0.1, 1e308]\n";
  Result r = run_saltation("sweep " + plan.string() + " --out " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(plan.string() + ":5: plan.shields: must be <= 10 (got 1e+308)"),
            std::string::npos)
      << r.output;
  std::ofstream(plan) << head << "shields = [0.1]\n[down]\nfrom = 11\n";
  r = run_saltation("sweep " + plan.string() + " --out " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(plan.string() + ":7: down.from: must be <= 10 (got 11)"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir));
  fs::remove(plan);
}

// The runs of a sweep use the scene as it was when the plan was read: an edit of the file while
// the sweep runs (a key that binary does not know, a changed value) touches none of them. It
// once failed 39 of 44 runs of a 13-hour sweep.
TEST(Sweep, RunsUseTheSceneAsReadWithThePlan) {
  const fs::path scene = temp("frozen_scene.toml"), plan = temp("frozen_plan.toml");
  fs::copy_file(source("assets/scenes/test_small_bed.toml"), scene,
                fs::copy_options::overwrite_existing);
  std::ofstream(plan) << "[plan]\nscene = \"" << scene.string()
                      << "\"\nshields = [0.1]\nduration = 0.1\nbranches = [\"trigger\"]\n";
  const saltation::sweep::Plan p = saltation::sweep::load_plan(plan.string());
  const auto runs = saltation::sweep::expand(p, {});
  ASSERT_FALSE(runs.empty());
  const saltation::Scene before = saltation::sweep::scene_for(p, runs[0]);
  std::ofstream(scene, std::ios::app) << "\n[render]\nno_such_key = 1\n";
  const saltation::Scene after = saltation::sweep::scene_for(p, runs[0]);
  EXPECT_EQ(after.grains.count, before.grains.count);
  EXPECT_FALSE(after.render.enabled);
  // A plan read now sees the edit, and says so.
  EXPECT_THROW(saltation::sweep::scene_for(saltation::sweep::load_plan(plan.string()), runs[0]),
               saltation::SceneError);
  fs::remove(scene);
  fs::remove(plan);
}

// A sweep resumed over an edited base scene refuses to mix its runs with the old ones; one
// resumed over the same text reuses them.
TEST(Sweep, ResumedOverAnEditedSceneRefusesTheRunsMadeFromTheOldOne) {
  const fs::path scene = temp("edited_scene.toml"), plan = temp("edited_plan.toml");
  const fs::path out = temp("edited_out");
  fs::copy_file(source("assets/scenes/test_small_bed.toml"), scene,
                fs::copy_options::overwrite_existing);
  std::ofstream(plan) << "[plan]\nscene = \"" << scene.string()
                      << "\"\nshields = [0.1]\nseeds = [1]\nduration = 0.02\n"
                         "branches = [\"trigger\"]\n";
  const std::string sweep = "sweep " + plan.string() + " --jobs 1 --out " + out.string();
  Result r = run_saltation(sweep);
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_saltation(sweep);
  EXPECT_EQ(r.status, 0) << r.output;  // the same text: the finished run is reused

  std::ofstream(scene, std::ios::app) << "\n# an edit between sessions\n";
  r = run_saltation(sweep);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("another text of the base scene"), std::string::npos) << r.output;
  fs::remove_all(out);
  fs::remove(scene);
  fs::remove(plan);
}

// Every committed plan (the ones docs/reproduction.md quotes) parses, and so do the scene and the
// overrides of each of its runs: --list loads them all without running anything.
TEST(Sweep, EveryCommittedPlanLists) {
  int plans = 0;
  for (const auto& entry : fs::directory_iterator(source("assets/plans"))) {
    if (entry.path().extension() != ".toml") continue;
    ++plans;
    const fs::path out = temp("list-" + entry.path().stem().string());
    const Result r =
        run_saltation("sweep " + entry.path().string() + " --list --out " + out.string());
    EXPECT_EQ(r.status, 0) << entry.path() << "\n" << r.output;
    EXPECT_NE(r.output.find("runs (0 finished)"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out / "results.csv")) << "--list must not run anything";
    fs::remove_all(out);
  }
  EXPECT_GE(plans, 10);
}

// --list plans time from particle-steps, the grains times the steps of each run still to run: a
// box with twice the grains costs twice as much, and the figure is the scene's own dt and grains.
TEST(Sweep, ListPlansTheTimeFromTheGrainsAndStepsOfEachRun) {
  const fs::path plan = temp("list_cost_plan.toml"), out = temp("list_cost_out");
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.05, 0.1]\nseeds = [1]\nduration = 0.5\n"
                         "branches = [\"trigger\"]\n";
  // The particle-steps --list prints, at a rate of 1e6 per second.
  const auto listed = [&](const std::string& sets) {
    const Result r =
        run_saltation("sweep " + plan.string() + " --list --rate 1e6 --out " + out.string() + sets);
    EXPECT_EQ(r.status, 0) << r.output;
    const std::string key = "still to run, ";
    const std::size_t at = r.output.find(key);
    EXPECT_NE(at, std::string::npos) << r.output;
    EXPECT_NE(r.output.find("at 1e+06 particle-steps/s"), std::string::npos) << r.output;
    return at == std::string::npos ? 0.0 : std::stod(r.output.substr(at + key.size()));
  };
  const saltation::sweep::Plan p = saltation::sweep::load_plan(plan.string());
  using saltation::sweep::expand;
  const auto runs = expand(p, {});
  ASSERT_EQ(runs.size(), 2u);
  const saltation::Scene scene = saltation::sweep::scene_for(p, runs[0]);
  const double grains = scene.grains.count + static_cast<double>(scene.trigger.count) +
                        static_cast<double>(scene.grains.explicit_grains.size());
  const double dt = saltation::resolve_model(scene).dt;
  const double one = listed("");
  EXPECT_NEAR(one, 2 * grains * runs[0].duration / dt, 0.005 * one);  // printed to 3 digits
  const double twice = listed(" --set grains.count=" + std::to_string(2 * scene.grains.count) +
                              " --set trigger.count=" + std::to_string(2 * scene.trigger.count));
  EXPECT_NEAR(twice / one, 2.0, 0.01);
  // Down runs of one seed share their hold: the second target's run costs its steps after it.
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.05, 0.1]\nseeds = [1]\nduration = 0.5\n"
                         "branches = [\"down\"]\n[down]\nfrom = 0.1\nhold = 0.3\nramp = 0.2\n";
  const auto down = expand(saltation::sweep::load_plan(plan.string()), {});
  ASSERT_EQ(down.size(), 2u);
  ASSERT_EQ(down[0].hold_key(), down[1].hold_key());
  EXPECT_DOUBLE_EQ(down[0].hold_end(), 0.29);
  const double shared = listed("");
  EXPECT_NEAR(shared, grains * (2 * down[0].duration - down[0].hold_end()) / dt, 0.005 * shared);
  const Result bad = run_saltation("sweep " + plan.string() + " --list --rate 0");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("--rate"), std::string::npos) << bad.output;
  fs::remove(plan);
}

// scripts/reproduce-quick.sh (the command behind docs/reproduction.md) is valid bash and runs
// committed plans only: each name in its plans=(...) list is a file of assets/plans/.
TEST(Sweep, ReproduceScriptRunsCommittedPlans) {
  const std::string script = source("scripts/reproduce-quick.sh");
  EXPECT_EQ(std::system(("bash -n " + script).c_str()), 0);
  std::ifstream in(script);
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  const auto open = text.find("plans=(");
  ASSERT_NE(open, std::string::npos);
  const auto close = text.find(')', open);
  std::istringstream names(text.substr(open + 7, close - open - 7));
  int n = 0;
  for (std::string name; names >> name; ++n)
    EXPECT_TRUE(fs::exists(source("assets/plans/" + name + ".toml"))) << name;
  EXPECT_GE(n, 10);
}

// ---------------------------------------------------------------------------------------------
// Fits.

TEST(Fit, FiguresCommandFitsSyntheticResults) {
  // A results.csv as a sweep would merge it: 4 seeds per theta, the paper's laws plus noise.
  const fs::path dir = temp("synthetic");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::mt19937_64 rng(3);
  std::normal_distribution<double> gauss(0, 1);
  std::ofstream csv(dir / "results.csv");
  csv.precision(17);
  csv << "branch,theta,seed,status,sustained,q_tilde,error,settled,settling_time\n";
  const double q0 = 0.01, a = 1.52, tc = 0.048, t0 = 0.524, p = 1.5;
  for (double t :
       {0.030, 0.034, 0.038, 0.041, 0.043, 0.045, 0.046, 0.05, 0.06, 0.07, 0.08, 0.09, 0.1, 0.12}) {
    for (int seed = 1; seed <= 4; ++seed) {
      if (t > tc)
        csv << "trigger," << t << ',' << seed << ",ok,true,"
            << flux_law(t, q0, a, tc) + 3e-4 * gauss(rng) << ",3e-4,false,nan\n";
      else
        csv << "trigger," << t << ',' << seed << ",ok,false,0,0,true,"
            << settling_law(t, t0, tc, p) * (1 + 0.1 * gauss(rng)) << '\n';
    }
  }
  // Just below theta_c two of four runs were still going at the end: the two that settled, early
  // (0.3 s where the law gives ~170 s), say nothing of the mean, so they stay out of the fit.
  csv << "trigger,0.047,1,ok,false,0,0,true,0.3\ntrigger,0.047,2,ok,false,0,0,true,0.31\n"
         "trigger,0.047,3,ok,false,0.002,3e-4,false,nan\ntrigger,0.047,4,ok,false,0.002,3e-4,"
         "false,nan\n";
  csv.close();
  const Result r = run_saltation("figures " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json fits;
  std::ifstream(dir / "figures" / "fits.json") >> fits;
  auto check = [&](const char* fig, const char* name, double truth) {
    const auto& par = fits[fig]["trigger"]["parameters"][name];
    const double v = par["value"].get<double>(), u = par["uncertainty"].get<double>();
    EXPECT_TRUE(std::isfinite(u) && u > 0) << fig << " " << name;
    EXPECT_NEAR(v, truth, 3.5 * u) << fig << " " << name << " = " << v << " +- " << u;
    EXPECT_LT(u, 0.5 * std::abs(truth)) << fig << " " << name;
  };
  ASSERT_TRUE(fits["fig3a"]["trigger"]["ok"].get<bool>()) << fits.dump(2);
  check("fig3a", "q0", q0);
  check("fig3a", "A", a);
  check("fig3a", "theta_c", tc);
  // With data above theta_c only, q~0 and theta_c trade off against each other: the covariance
  // says so (a jump found higher comes with a higher onset).
  const auto& cov = fits["fig3a"]["trigger"]["covariance"];
  EXPECT_GT(cov[0][2].get<double>() / std::sqrt(cov[0][0].get<double>() * cov[2][2].get<double>()),
            0.9);
  ASSERT_TRUE(fits["fig3c"]["trigger"]["ok"].get<bool>()) << fits.dump(2);
  check("fig3c", "t0", t0);
  check("fig3c", "theta_c", tc);
  check("fig3c", "p", p);
  EXPECT_EQ(fits["fig3c"]["trigger"]["points"].get<int>(), 7);  // 0.030 ... 0.046, not 0.047
  {
    std::ifstream in(dir / "figures" / "fig3.csv");
    std::string line;
    bool seen = false;
    while (std::getline(in, line))
      if (line.rfind("trigger,0.047,", 0) == 0) {
        EXPECT_EQ(line.substr(line.rfind(',') + 1), "false") << line;
        seen = true;
      } else if (line.rfind("trigger,0.03,", 0) == 0) {
        EXPECT_EQ(line.substr(line.rfind(',') + 1), "true") << line;
      }
    EXPECT_TRUE(seen);
  }
  EXPECT_EQ(fits["thresholds"]["trigger"]["highest_theta_with_a_stopped_run"].get<double>(), 0.047);
  EXPECT_EQ(fits["thresholds"]["trigger"]["lowest_theta_with_a_sustained_run"].get<double>(), 0.05);
  if (r.output.find("without the renderer") == std::string::npos)
    for (const char* f : {"fig3a.png", "fig3b.png", "fig3c.png"})
      EXPECT_TRUE(fs::exists(dir / "figures" / f)) << f;
  fs::remove_all(dir);
}

TEST(Sweep, ARunKeptAsRunJsonAndSummaryAloneMergesWithItsLifetime) {
  // What scripts/keep-runs.sh commits: no time series, the lifetime recorded in run.json.
  const fs::path dir = temp("compact");
  fs::remove_all(dir);
  const fs::path run = dir / "runs" / "down" / "theta_0.005" / "seed_1";
  fs::create_directories(run);
  const nlohmann::json info = {{"branch", "down"},
                               {"theta", 0.005},
                               {"seed", 1},
                               {"t_target", 5.0},
                               {"flowing_fraction", 1.0},
                               {"lifetime",
                                {{"lifetime", 7.25},
                                 {"censored", false},
                                 {"live_q_tilde", 0.0011},
                                 {"live_error", 4e-5},
                                 {"live_seconds", 6.25},
                                 {"airborne", 5.5}}}};
  std::ofstream(run / "run.json") << info.dump(2);
  const nlohmann::json summary = {
      {"status", "ok"},
      {"settled", true},
      {"settling_time", 12.25},
      {"t_end", 12.75},
      {"saturated_flux", {{"q_tilde", 0.001}, {"error", 5e-5}, {"t_start", 7.0}, {"t_end", 12.7}}},
      {"parameters", {{"N", 1000}, {"width", 0.1}, {"d_mean", 0.0002}}}};
  std::ofstream(run / "summary.json") << summary.dump(2);
  const auto rows = saltation::sweep::merge_runs({dir.string()}, dir.string(), true);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_DOUBLE_EQ(rows[0].lifetime, 7.25);
  EXPECT_FALSE(rows[0].lifetime_censored);
  EXPECT_DOUBLE_EQ(rows[0].live_q_tilde, 0.0011);
  EXPECT_DOUBLE_EQ(rows[0].live_seconds, 6.25);
  EXPECT_DOUBLE_EQ(rows[0].airborne_mean, 5.5);
  EXPECT_DOUBLE_EQ(rows[0].width, 500);
  // The results file reads back the same.
  const auto back = saltation::sweep::read_results((dir / "results.csv").string());
  ASSERT_EQ(back.size(), 1u);
  EXPECT_DOUBLE_EQ(back[0].lifetime, 7.25);
  EXPECT_DOUBLE_EQ(back[0].live_error, 4e-5);
  fs::remove_all(dir);
}

TEST(Sweep, MergeRecordsTheLifetimeOfAnOlderRunInItsRunJson) {
  // A run of an earlier version: no lifetime in run.json, a time series that stops at t = 9 s.
  const fs::path dir = temp("older");
  fs::remove_all(dir);
  const fs::path run = dir / "runs" / "down" / "theta_0.005" / "seed_1";
  fs::create_directories(run);
  std::ofstream(run / "run.json") << nlohmann::json{
      {"branch", "down"},
      {"theta", 0.005},
      {"seed", 1},
      {"t_target", 4.0}}.dump();
  std::ofstream(run / "summary.json")
      << nlohmann::json{{"status", "ok"},
                        {"saturated_flux", {{"q_tilde", 0.001}, {"error", 5e-5}}},
                        {"parameters", {{"N", 500}, {"width", 0.05}, {"d_mean", 0.0002}}}}
             .dump();
  {
    std::ofstream ts(run / "timeseries.csv");
    ts << "t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta\n";
    for (int k = 0; k <= 950; ++k) {
      const double t = k * 0.01;
      const bool alive = t < 9.0 - 1e-9;
      ts << t << ",0," << (alive ? 0.002 : 0.0) << ",0," << (alive ? 4 : 0) << ",0,0,0.005\n";
    }
  }
  const auto rows = saltation::sweep::merge_runs({dir.string()}, dir.string(), true);
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_NEAR(rows[0].lifetime, 5.0, 1e-9);
  EXPECT_NEAR(rows[0].live_q_tilde, 0.002, 1e-12);
  nlohmann::json info;
  std::ifstream(run / "run.json") >> info;
  ASSERT_TRUE(info.contains("lifetime"));
  EXPECT_NEAR(info["lifetime"]["lifetime"].get<double>(), 5.0, 1e-9);
  fs::remove_all(dir);
}

TEST(Sweep, RestartBranchPerturbsABedAtRestOnce) {
  using namespace saltation::sweep;
  const Plan plan = load_plan(source("assets/plans/restart_w250.toml"));
  const std::vector<RunSpec> runs = expand(plan, {});
  ASSERT_FALSE(runs.empty());
  const RunSpec& r = runs.front();
  EXPECT_EQ(r.branch, "restart");
  EXPECT_DOUBLE_EQ(r.t_target, 0.2);
  EXPECT_NE(std::find(r.sets.begin(), r.sets.end(), "trigger.count=0"), r.sets.end());
  EXPECT_NE(std::find(r.sets.begin(), r.sets.end(), "perturbation.probability=0"), r.sets.end());
  const saltation::Scene scene = scene_for(plan, r);
  int perturbs = 0;
  for (const saltation::Event& e : scene.events)
    if (e.kind == saltation::EventKind::kPerturb) {
      ++perturbs;
      EXPECT_DOUBLE_EQ(e.t, 0.2);
      EXPECT_DOUBLE_EQ(e.probability, 0.2);
    }
  EXPECT_EQ(perturbs, 1);
  EXPECT_EQ(scene.trigger.count, 0);
  EXPECT_TRUE(r.identity().contains("perturb"));
  // The other branches keep the identity their finished runs have on disk.
  for (const RunSpec& q : expand(load_plan(source("assets/plans/quick.toml")), {}))
    EXPECT_FALSE(q.identity().contains("perturb")) << q.rel;
}

TEST(Sweep, DownRunsOfASeedShareTheirHoldAndGiveTheOutputsOfRunsMadeInFull) {
  // Two targets and two seeds with one job: the second target's runs go on from the states the
  // first's kept at the end of their hold. Each must match its run made in full by a sweep of
  // that target alone, bit for bit.
  auto plan = [](const std::string& name, const std::string& shields,
                 const std::string& seeds = "[1, 2]") {
    const fs::path p = temp(name + ".toml");
    std::ofstream(p) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                     << "\"\nshields = " << shields << "\nseeds = " << seeds
                     << "\nduration = 0.15\nmeasure_start = 0.05\n"
                        "branches = [\"down\"]\nset = [\"wind.lift=0.425\", "
                        "\"perturbation.probability=0.2\", \"perturbation.interval=0.03\"]\n"
                        "[down]\nfrom = 0.1\nhold = 0.2\nramp = 0.05\n";
    return p;
  };
  const fs::path shared = temp("holds-shared"), alone = temp("holds-alone");
  for (const auto& d : {shared, alone}) fs::remove_all(d);
  const Result a = run_saltation("sweep " + plan("holds2", "[0.02, 0.05]").string() + " --out " +
                                 shared.string() + " --jobs 1 --no-merge" + bed_cache());
  ASSERT_EQ(a.status, 0) << a.output;
  const Result b = run_saltation("sweep " + plan("holds1", "[0.05]").string() + " --out " +
                                 alone.string() + " --jobs 1 --no-merge" + bed_cache());
  ASSERT_EQ(b.status, 0) << b.output;
  for (const char* seed : {"seed_1", "seed_2"}) {
    const std::string first = "runs/down/theta_0.02/" + std::string(seed);
    const std::string run = "runs/down/theta_0.05/" + std::string(seed);
    auto summary = [](const fs::path& f) { return nlohmann::json::parse(read_text(f)); };
    nlohmann::json resumed = summary(shared / run / "summary.json");
    nlohmann::json full = summary(alone / run / "summary.json");
    ASSERT_TRUE(resumed.contains("resumed_from")) << seed;
    EXPECT_EQ(resumed["resumed_from"]["state_of"], first);
    EXPECT_NEAR(resumed["resumed_from"]["t"].get<double>(), 0.19, 1e-4);
    EXPECT_FALSE(full.contains("resumed_from"));
    EXPECT_FALSE(summary(shared / first / "summary.json").contains("resumed_from"));
    for (const char* f : {"timeseries.csv", "profiles.csv"})
      EXPECT_EQ(read_text(shared / run / f), read_text(alone / run / f)) << seed << " " << f;
    for (auto* j : {&resumed, &full})
      for (const char* k : {"wall_seconds", "particle_steps_per_second", "resumed_from"})
        j->erase(k);
    EXPECT_EQ(resumed, full) << seed;
  }
  EXPECT_NE(read_text(shared / "runs/down/theta_0.05/seed_1/timeseries.csv"),
            read_text(shared / "runs/down/theta_0.05/seed_2/timeseries.csv"))
      << "each seed has a hold of its own";
  EXPECT_FALSE(fs::exists(shared / "holds")) << "the plan is finished: its hold files are gone";

  // Through its file, to a later process: shard 0 makes the 0.02 run of seed 1 (and its hold),
  // shard 1 the 0.05 run from that hold.
  const fs::path shards = temp("holds-shards");
  fs::remove_all(shards);
  const std::string two = "sweep " + plan("holds-seed1", "[0.02, 0.05]", "[1]").string() +
                          " --out " + shards.string() + " --jobs 1 --no-merge" + bed_cache();
  // --list counts a hold on disk as made: the 0.05 run then costs its steps after the hold only.
  auto planned_steps = [&] {
    const Result list = run_saltation(two + " --shard 1/2 --list");
    const std::size_t at = list.output.find(" still to run, ");
    EXPECT_NE(at, std::string::npos) << list.output;
    return std::stod(list.output.substr(at + 15));
  };
  const double before = planned_steps();
  const Result s0 = run_saltation(two + " --shard 0/2");
  ASSERT_EQ(s0.status, 0) << s0.output;
  // The down run lasts hold + ramp + duration = 0.4 s; its hold ends at 0.19 s.
  EXPECT_NEAR(planned_steps() / before, (0.4 - 0.19) / 0.4, 0.01);
  ASSERT_TRUE(fs::is_directory(shards / "holds"));
  EXPECT_EQ(std::distance(fs::directory_iterator(shards / "holds"), fs::directory_iterator()), 1);
  const Result s1 = run_saltation(two + " --shard 1/2");
  ASSERT_EQ(s1.status, 0) << s1.output;
  const std::string run = "runs/down/theta_0.05/seed_1";
  const nlohmann::json resumed = nlohmann::json::parse(read_text(shards / run / "summary.json"));
  EXPECT_EQ(resumed["resumed_from"]["state_of"], "runs/down/theta_0.02/seed_1");
  for (const char* f : {"timeseries.csv", "profiles.csv"})
    EXPECT_EQ(read_text(shards / run / f), read_text(alone / run / f)) << f;
  EXPECT_FALSE(fs::exists(shards / "holds")) << "the plan is finished: its hold files are gone";
  for (const auto& d : {shared, alone, shards}) fs::remove_all(d);
}

TEST(Sweep, FiguresNeverOverwriteCommittedFilesUnlessAsked) {
  // docs/reproduction/onset_250/figures is committed; its runs' folders are not, so a redraw
  // there would replace the figures with fewer rows.
  const std::string committed = source("docs/reproduction/onset_250");
  if (!saltation::sweep::holds_committed_files(committed + "/figures"))
    GTEST_SKIP() << "not a git checkout";
  const fs::path fits = fs::path(committed) / "figures" / "fits.json";
  const auto before = fs::last_write_time(fits);
  Result r = run_saltation("figures " + committed + " --no-png");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("holds committed files"), std::string::npos) << r.output;
  EXPECT_EQ(fs::last_write_time(fits), before);
  // Elsewhere, from the committed results alone: Fig. 3 and, from the lifetimes, Fig. 3c's law.
  const fs::path out = temp("redraw");
  fs::remove_all(out);
  r = run_saltation("figures " + source("docs/reproduction/lifetime_w250") + " --no-png --out " +
                    out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(out / "fig3.csv"));
  nlohmann::json j;
  std::ifstream(out / "fits.json") >> j;
  ASSERT_TRUE(j.contains("fig3c_lifetimes")) << j.dump(2);
  EXPECT_GT(j["fig3c_lifetimes"]["down"]["runs"].get<int>(), 0);
  fs::remove_all(out);
}

// scripts/width-table.py (docs/reproduction.md's lifetime-against-width table): the exact
// conditional test against a value derived by hand, and the stratified test's size on synthetic
// copies of a design (with one lifetime for both boxes it may say p < 0.05 in at most ~5%).
TEST(Sweep, WidthTableTestsDeathRatesExactlyAndHoldsItsSize) {
  const fs::path narrow = temp("width-narrow"), wide = temp("width-wide");
  const auto write = [](const fs::path& dir, const std::string& rows) {
    fs::create_directories(dir);
    std::ofstream(dir / "results.csv") << "branch,theta,status,width,lifetime,lifetime_censored\n"
                                       << rows;
  };
  // theta 0.005: the narrow box's 4 runs die after 0.25 s each (4 deaths in 1 s), the wide box's
  // 4 live to the cap of 0.75 s (none in 3 s). One rate: each of the 4 deaths falls in the narrow
  // box with probability 1/4, all 4 with (1/4)^4 = 0.0039.
  write(narrow,
        "down,0.005,ok,250,0.25,false\ndown,0.005,ok,250,0.25,false\n"
        "down,0.005,ok,250,0.25,false\ndown,0.005,ok,250,0.25,false\n");
  write(wide,
        "down,0.005,ok,500,0.75,true\ndown,0.005,ok,500,0.75,true\n"
        "down,0.005,ok,500,0.75,true\ndown,0.005,ok,500,0.75,true\n");
  const std::string script = source("scripts/width-table.py");
  Result r = saltation::testing::cli::run_command("python3 " + script + " " + wide.string() + " " +
                                                  narrow.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("| 0.005 | 4/4, 1.0, 0.25 | 0/4, 3.0, — | 0.0039 |"), std::string::npos)
      << r.output;

  // Three theta with lifetimes of both kinds, up to a cap of 20 s.
  std::string n, w;
  for (const char* theta : {"0.004", "0.0045", "0.005"}) {
    for (const char* t : {"0.3", "0.5", "1.2", "2.0"})
      n += std::string("down,") + theta + ",ok,250," + t + ",false\n";
    for (const char* t : {"0.8,false", "3.0,false", "20,true", "5.0,false"})
      w += std::string("down,") + theta + ",ok,500," + t + "\n";
  }
  write(narrow, n);
  write(wide, w);
  r = saltation::testing::cli::run_command("python3 " + script + " " + narrow.string() + " " +
                                           wide.string() + " --synthetic 400");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto hits = [&](const std::string& name) {
    const std::size_t at = r.output.find(name + ": p < 0.05 in ");
    EXPECT_NE(at, std::string::npos) << r.output;
    return at == std::string::npos ? -1 : std::stoi(r.output.substr(at + name.size() + 15));
  };
  const int size = hits("one lifetime for both boxes (the pooled τ)");
  const int power = hits("each box at its own τ");
  EXPECT_GE(size, 0);
  EXPECT_LE(size, 24) << "6% of 400: the test says 'faster' too often when the rates are equal";
  EXPECT_GT(power, 4 * size) << r.output;
  fs::remove_all(narrow);
  fs::remove_all(wide);
}

TEST(Sweep, RedrawScriptDrawsFromTheCommittedResultsAlone) {
  const fs::path out = temp("redraw-all");
  fs::remove_all(out);
  const std::string cmd = "SALTATION=" + std::string(SALTATION_EXE) + " " +
                          source("scripts/redraw-figures.sh") + " " + out.string() +
                          " > /dev/null 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_TRUE(fs::exists(out / "onset_250" / "fits.json"));
  EXPECT_TRUE(fs::exists(out / "lifetime_w250" / "fig3.csv"));
  EXPECT_TRUE(fs::exists(out / "lifetime" / "compare.json"));
  fs::remove_all(out);
}
