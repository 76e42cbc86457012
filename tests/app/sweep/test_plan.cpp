// A plan file read and checked: its defaults, and errors that name the file, line and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/cli_harness.h"
#include "app/sweep/plan.h"

namespace fs = std::filesystem;
using namespace saltation::sweep;
using saltation::testing::cli::source;
using saltation::testing::cli::temp;

namespace {

// The message of the PlanError that reading `text` as a plan throws ("" when none).
std::string error_of(const fs::path& plan, const std::string& text) {
  std::ofstream(plan) << text;
  try {
    load_plan(plan.string());
  } catch (const PlanError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(SweepPlan, DefaultsAndTheScenesText) {
  const fs::path dir = temp("plan", "defaults");
  fs::create_directories(dir);
  fs::copy_file(source("assets/scenes/test_small_bed.toml"), dir / "bed.toml");
  std::ofstream(dir / "mine.toml") << "[plan]\nscene = \"bed.toml\"\nshields = [0.1]\nseeds = 3\n"
                                      "duration = 1\n";
  const Plan p = load_plan((dir / "mine.toml").string());
  EXPECT_EQ(p.name, "mine");  // the file's stem
  EXPECT_EQ(fs::path(p.scene), (dir / "bed.toml").lexically_normal());
  EXPECT_EQ(p.scene_text, saltation::testing::cli::read_text(dir / "bed.toml"));
  EXPECT_EQ(p.seeds, (std::vector<std::uint64_t>{1, 2, 3}));
  EXPECT_EQ(p.branches, (std::vector<std::string>{"trigger", "perturbation", "lift", "down"}));
  EXPECT_EQ(p.perturbation_probability, 0.2);
  fs::remove_all(dir);
}

TEST(SweepPlan, ErrorsNameTheFileTheLineAndTheKey) {
  const fs::path plan = temp("plan", "bad.toml");
  const std::string head =
      "[plan]\nscene = \"" + source("assets/scenes/test_small_bed.toml") + "\"\nduration = 1\n";
  try {
    load_plan(temp("plan", "none.toml").string());
    ADD_FAILURE() << "no error";
  } catch (const PlanError& e) {
    EXPECT_NE(std::string(e.what()).find("no such plan file"), std::string::npos) << e.what();
  }
  EXPECT_EQ(error_of(plan, head + "shields = [0.1, 0.1]\n"),
            plan.string() + ": plan.shields: 0.1 twice");
  EXPECT_EQ(error_of(plan, head + "shields = [0.1]\nseeds = [1, 1]\n"),
            plan.string() + ": plan.seeds: a seed twice");
  EXPECT_EQ(error_of(plan, head + "shields = [0.1]\nbranches = [\"up\"]\n"),
            plan.string() +
                ":5: plan.branches: unknown branch \"up\" (trigger, perturbation, lift, down, "
                "restart)");
  EXPECT_EQ(error_of(plan, head + "shields = [0.1]\n[perturbation]\nprobability = 2\n"),
            plan.string() + ":6: perturbation.probability: must be <= 1");
  EXPECT_EQ(error_of(plan, "[plan]\nshields = [0.1]\nduration = 1\n"),
            plan.string() + ": plan.scene: missing (the base scene file)");
  EXPECT_EQ(error_of(plan, head), plan.string() +
                                      ": plan.shields: missing (the target Shields "
                                      "numbers)");
  fs::remove(plan);
}
