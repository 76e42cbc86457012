// The runs of a plan: their fixed order and folders, the overrides that make each branch's scene,
// what identifies a run, and a shard's share of them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/cli_harness.h"
#include "app/sweep/run_list.h"

namespace fs = std::filesystem;
using namespace saltation::sweep;
using saltation::testing::cli::source;
using saltation::testing::cli::temp;

namespace {

bool has(const std::vector<std::string>& sets, const std::string& s) {
  return std::find(sets.begin(), sets.end(), s) != sets.end();
}

}  // namespace

TEST(RunList, ShardsAreIOfNWithNothingElse) {
  Shard s;
  EXPECT_TRUE(parse_shard("", s));
  EXPECT_EQ(s.index, 0);
  EXPECT_EQ(s.count, 1);
  EXPECT_TRUE(parse_shard("1/3", s));
  EXPECT_EQ(s.index, 1);
  EXPECT_EQ(s.count, 3);
  EXPECT_TRUE(parse_shard("0/1000000", s));
  for (const char* bad :
       {"2/2", "/2", "1/", "0/0", "3", "0/4294967297", "1/2x", "-1/2", "0/1000001"})
    EXPECT_FALSE(parse_shard(bad, s)) << bad;
}

TEST(RunList, FoldersNameThetaByItsShortestText) {
  EXPECT_EQ(theta_folder(0.05), "theta_0.05");
  EXPECT_EQ(theta_folder(0.1 + 0.2), "theta_0.30000000000000004");
}

TEST(RunList, RunsGoByBranchThenThetaThenSeed) {
  const fs::path plan = temp("run-list", "plan.toml");
  std::ofstream(plan) << "[plan]\nscene = \"" << source("assets/scenes/test_small_bed.toml")
                      << "\"\nshields = [0.1, 0.05]\nseeds = 2\nduration = 1.0\n"
                         "branches = [\"trigger\", \"down\", \"restart\"]\n"
                         "[down]\nfrom = 0.2\nhold = 0.5\nramp = 0.25\n[restart]\nat = 0.1\n";
  const Plan p = load_plan(plan.string());
  const std::vector<RunSpec> runs = expand(p, {"grains.count=100"});
  ASSERT_EQ(runs.size(), 12u);
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(runs[i].index, static_cast<int>(i));
  EXPECT_EQ(runs[0].rel, "runs/trigger/theta_0.1/seed_1");
  EXPECT_EQ(runs[1].rel, "runs/trigger/theta_0.1/seed_2");
  EXPECT_EQ(runs[2].rel, "runs/trigger/theta_0.05/seed_1");
  EXPECT_EQ(runs[4].rel, "runs/down/theta_0.1/seed_1");
  // trigger: the target from the start; the command line's overrides come with every run.
  EXPECT_EQ(runs[0].t_target, 0);
  EXPECT_EQ(runs[0].duration, 1.0);
  EXPECT_TRUE(has(runs[0].sets, "grains.count=100"));
  EXPECT_TRUE(has(runs[0].sets, "wind.shields=0.1"));
  EXPECT_TRUE(has(runs[0].sets, "run.stop_when_settled=true"));
  EXPECT_EQ(runs[0].sets.back(), "render.enabled=false");
  EXPECT_FALSE(runs[0].identity().contains("perturb"));
  // down: from theta 0.2, held, then ramped to the target.
  const RunSpec& down = runs[6];
  EXPECT_EQ(down.theta, 0.05);
  EXPECT_TRUE(has(down.sets, "wind.shields=0.2"));
  EXPECT_EQ(down.t_target, 0.75);
  EXPECT_EQ(down.duration, 1.75);
  EXPECT_TRUE(down.ramp);
  const saltation::Scene scene = scene_for(p, down);
  ASSERT_FALSE(scene.events.empty());
  EXPECT_EQ(scene.events.front().t, 0.5);
  EXPECT_EQ(scene.events.front().shields, 0.05);
  // The down runs of a seed share their hold (down: runs 4-7, theta 0.1 and 0.05, seeds 1, 2).
  EXPECT_EQ(runs[4].hold_key(), down.hold_key());
  EXPECT_NE(runs[5].hold_key(), down.hold_key()) << "another seed";
  EXPECT_EQ(runs[5].hold_key(), runs[7].hold_key());
  EXPECT_DOUBLE_EQ(down.hold_end(), 0.49);
  EXPECT_EQ(runs[0].hold_key(), "") << "a trigger run holds nothing";
  // restart: no trigger grains, one perturbation at restart.at.
  const RunSpec& restart = runs[8];
  EXPECT_EQ(restart.hold_key(), "");
  EXPECT_EQ(restart.branch, "restart");
  EXPECT_TRUE(has(restart.sets, "trigger.count=0"));
  EXPECT_EQ(restart.perturb_at, 0.1);
  EXPECT_TRUE(restart.identity().contains("perturb"));
  fs::remove(plan);
}
