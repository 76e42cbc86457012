// Checkpoints: a run stopped in the middle and gone on from its checkpoint (once or twice, after
// a hold taken from another run through its file, from a periodic one) writes the outputs of the
// run made in one go, bit for bit; a checkpoint goes back only into the run and the build that
// wrote it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "core/provenance.h"
#include "core/run.h"
#include "scratch.h"

using namespace saltation;
namespace fs = std::filesystem;
using saltation::testing::fresh_dir;
using saltation::testing::read_text;

namespace {

std::string bed_cache() {
  return (fs::temp_directory_path() / "saltation-test-beds").string();
}

// The small bed with every effect that carries state from step to step: trigger grains, lift
// on the exposed caps, the grain-stress feedback, a periodic perturbation (the generator), the
// dilute phase of the neighbour list, profile samples, and a Shields ramp from 0.1 to 0.05
// between 0.12 and 0.16 s.
Scene busy_scene(std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(), {"wind.lift=0.425", "wind.exposure=true",
                             "perturbation.probability=0.2", "perturbation.interval=0.03",
                             "run.dilute_steps=4", "run.duration=0.25", "measure.start=0.05"});
  Scene s =
      load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/test_small_bed.toml", sets);
  Event e;
  e.kind = EventKind::kShields;
  e.t = 0.12;
  e.t_end = 0.16;
  e.shields = 0.05;
  s.events.push_back(e);
  return s;
}

// A run of busy_scene() that checkpoints to `file` and is stopped at time t (or runs to its end).
nlohmann::json run_stopped_at(double t, const fs::path& file, const fs::path& out,
                              const std::string& restore_from = "") {
  saltation::Run run(busy_scene(), RunOptions{bed_cache()});
  run.checkpoint_to(file.string(), "busy", 3600);
  if (!restore_from.empty()) EXPECT_EQ(run.restore_checkpoint(restore_from, "busy"), "");
  run.stop_when([&] { return run.world().time() >= t; });
  return run.execute(out.string());
}

// The summary but for what says how the run was made in pieces (wall time, speed, restarts).
nlohmann::json physics_of(nlohmann::json summary) {
  for (const char* k : {"wall_seconds", "particle_steps_per_second", "checkpoint_restarts"})
    summary.erase(k);
  return summary;
}

void expect_same_outputs(const fs::path& a, const fs::path& b) {
  for (const char* f : {"timeseries.csv", "profiles.csv"})
    EXPECT_EQ(read_text(a / f), read_text(b / f)) << f;
}

}  // namespace

TEST(Checkpoint, ARunGoneOnFromItsCheckpointsIsBitIdenticalToItsRunInOneGo) {
  const fs::path full = fresh_dir("ck-full"), first = fresh_dir("ck-1"), second = fresh_dir("ck-2"),
                 last = fresh_dir("ck-3");
  const fs::path file = full.parent_path() / "ck-busy.checkpoint",
                 file2 = full.parent_path() / "ck-busy2.checkpoint";
  saltation::Run whole(busy_scene(), RunOptions{bed_cache()});
  const nlohmann::json s_full = whole.execute(full.string());
  ASSERT_GT(s_full["perturbations"].get<int>(), 2);

  // Stopped in the hold, then in the ramp (the second piece checkpoints to another file), then
  // to the end.
  const nlohmann::json s1 = run_stopped_at(0.07, file, first);
  EXPECT_EQ(s1["status"], "interrupted");
  ASSERT_TRUE(fs::exists(file));
  saltation::Run piece(busy_scene(), RunOptions{bed_cache()});
  ASSERT_EQ(piece.restore_checkpoint(file.string(), "busy"), "");
  EXPECT_NEAR(piece.world().time(), 0.07, 64 * piece.model().dt) << "stopped within 64 steps";
  piece.checkpoint_to(file2.string(), "busy", 3600);
  piece.stop_when([&] { return piece.world().time() >= 0.14; });
  EXPECT_EQ(piece.execute(second.string())["status"], "interrupted");

  const nlohmann::json s3 = run_stopped_at(1.0, file, last, file2.string());
  expect_same_outputs(full, last);
  EXPECT_EQ(physics_of(s_full), physics_of(s3));
  ASSERT_EQ(s3["checkpoint_restarts"].size(), 2u);
  EXPECT_NEAR(s3["checkpoint_restarts"][0]["t"].get<double>(), 0.07, 64 * whole.model().dt);
  EXPECT_NEAR(s3["checkpoint_restarts"][1]["t"].get<double>(), 0.14, 64 * whole.model().dt);
  EXPECT_FALSE(s_full.contains("checkpoint_restarts"));
  // The pieces' wall times add up: each piece took some.
  EXPECT_GT(s3["wall_seconds"].get<double>(), s1["wall_seconds"].get<double>());
  for (const auto& p : {full, first, second, last}) fs::remove_all(p);
  fs::remove(file), fs::remove(file2);
}

TEST(Checkpoint, APeriodicCheckpointOfARunResumedFromAHoldFileGoesOnAsTheRunInOneGo) {
  const fs::path full = fresh_dir("ckh-full"), other = fresh_dir("ckh-other"),
                 resumed = fresh_dir("ckh-res"), last = fresh_dir("ckh-last");
  const fs::path file = full.parent_path() / "ckh.checkpoint",
                 hold = full.parent_path() / "ckh.state";
  saltation::Run whole(busy_scene(), RunOptions{bed_cache()});
  const nlohmann::json s_full = whole.execute(full.string());

  // The hold from a run that ramps elsewhere, through its file; the run resumed from it
  // checkpoints at every chance (every 64 steps) to its end, so its last checkpoint is a few
  // steps before the end.
  Scene elsewhere = busy_scene();
  elsewhere.events.back().shields = 0.02;
  saltation::Run holder(elsewhere, RunOptions{bed_cache()});
  double kept_at = -1, world_then = -1;  // told at once, while the run goes on
  holder.keep_state_at(0.1, [&](const RunState& s) {
    kept_at = s.world.time();
    world_then = holder.world().time();
  });
  holder.execute(other.string());
  ASSERT_TRUE(holder.kept_state().has_value());
  EXPECT_NEAR(kept_at, 0.1, 0.5 * holder.model().dt);
  EXPECT_EQ(world_then, kept_at) << "told when kept, not when the run ended";
  holder.kept_state()->origin = "the 0.02 run";
  save_state(*holder.kept_state(), hold.string(), "hold");
  saltation::Run from_hold(busy_scene(), RunOptions{bed_cache()});
  RunState state{from_hold.world(), from_hold.recorder(), 0, 0, 0, ""};
  EXPECT_NE(load_state(hold.string(), "another hold", state).find("not of another hold"),
            std::string::npos);
  EXPECT_EQ(state.world.time(), 0.0) << "a refused file leaves the state as it was";
  ASSERT_EQ(load_state(hold.string(), "hold", state), "");
  EXPECT_EQ(state.origin, "the 0.02 run");
  EXPECT_EQ(state.world.steps(), holder.kept_state()->world.steps());
  from_hold.resume(state);
  from_hold.checkpoint_to(file.string(), "busy", 1e-9);
  const nlohmann::json s_hold = from_hold.execute(resumed.string());
  expect_same_outputs(full, resumed);

  saltation::Run after(busy_scene(), RunOptions{bed_cache()});
  ASSERT_EQ(after.restore_checkpoint(file.string(), "busy"), "");
  EXPECT_GT(after.world().time(), 0.2);
  const nlohmann::json s_last = after.execute(last.string());
  expect_same_outputs(full, last);
  nlohmann::json a = physics_of(s_full), b = physics_of(s_last);
  EXPECT_EQ(b["resumed_from"]["state_of"], "the 0.02 run") << "the hold is still said";
  EXPECT_EQ(b["resumed_from"], s_hold["resumed_from"]);
  b.erase("resumed_from");
  EXPECT_EQ(a, b);
  for (const auto& p : {full, other, resumed, last}) fs::remove_all(p);
  fs::remove(file), fs::remove(hold);
}

TEST(Checkpoint, ACheckpointGoesBackOnlyIntoTheRunAndTheBuildThatWroteIt) {
  const fs::path out = fresh_dir("ck-refuse"), full = fresh_dir("ck-refuse-full");
  const fs::path file = out.parent_path() / "ck-refuse.checkpoint";
  run_stopped_at(0.03, file, out);
  const std::string bytes = read_text(file);
  // What `sweep --list` reads of it: who wrote it, for which run, and how far it got.
  const auto header = read_state_header(file.string());
  ASSERT_TRUE(header.has_value());
  EXPECT_EQ(header->commit, provenance().commit);
  EXPECT_EQ(header->build_type, provenance().build_type);
  EXPECT_EQ(header->tag, "busy");
  EXPECT_NEAR(header->t, 0.03, 0.002);
  EXPECT_FALSE(read_state_header((out / "absent").string()).has_value());
  auto why_not = [&](const std::string& text, const std::string& tag = "busy") {
    const fs::path f = out.parent_path() / "ck-edited.checkpoint";
    std::ofstream(f, std::ios::binary) << text;
    saltation::Run run(busy_scene(), RunOptions{bed_cache()});
    const std::string why = run.restore_checkpoint(f.string(), tag);
    EXPECT_EQ(run.world().time(), 0.0) << "a refused checkpoint leaves the run at its start";
    fs::remove(f);
    return why;
  };
  EXPECT_NE(why_not(bytes, "another run").find("is the checkpoint of busy, not of another run"),
            std::string::npos);
  // The commit is the first thing after the first line (its length, then its characters).
  std::string other_build = bytes;
  const std::size_t commit_at = bytes.find('\n') + 1 + 8;
  ASSERT_EQ(bytes.compare(commit_at, provenance().commit.size(), provenance().commit), 0);
  other_build[commit_at] = other_build[commit_at] == 'x' ? 'y' : 'x';
  EXPECT_NE(why_not(other_build).find("was written by build"), std::string::npos);
  EXPECT_NE(why_not(bytes.substr(0, bytes.size() / 2)).find("damaged: "), std::string::npos);
  EXPECT_NE(why_not(bytes + "more").find("its end is not where it should be"), std::string::npos);
  EXPECT_NE(why_not("not a checkpoint").find("is no checkpoint of this kind"), std::string::npos);
  {
    saltation::Run run(busy_scene(), RunOptions{bed_cache()});
    EXPECT_NE(run.restore_checkpoint((out / "absent").string(), "busy").find("no checkpoint at"),
              std::string::npos);
  }

  // A run that grains.csv or frames record from its start cannot go on from a checkpoint.
  saltation::Run grains(busy_scene({"output.grains=true"}), RunOptions{bed_cache()});
  EXPECT_THROW(grains.checkpoint_to(file.string(), "busy", 60), std::logic_error);
  saltation::Run run(busy_scene(), RunOptions{bed_cache()});
  EXPECT_THROW(run.checkpoint_to(file.string(), "busy", 0), std::invalid_argument);
  fs::remove_all(out), fs::remove_all(full);
  fs::remove(file);
}

TEST(Checkpoint, ACheckpointThatCannotBeWrittenCostsTheRunNothingButAWarning) {
  const fs::path out = fresh_dir("ck-unwritable"), full = fresh_dir("ck-unwritable-full");
  saltation::Run whole(busy_scene({"run.duration=0.06"}), RunOptions{bed_cache()});
  whole.execute(full.string());
  saltation::Run run(busy_scene({"run.duration=0.06"}), RunOptions{bed_cache()});
  run.checkpoint_to((out / "no such folder" / "run.checkpoint").string(), "busy", 1e-9);
  const nlohmann::json s = run.execute(out.string());
  EXPECT_EQ(s["status"], "ok");
  expect_same_outputs(full, out);
  int said = 0;
  for (const auto& w : s["warnings"])
    said += w.get<std::string>().rfind(
                "a checkpoint was not written (the run went on): cannot "
                "write ",
                0) == 0;
  EXPECT_EQ(said, 1) << "said once, not at every try: " << s["warnings"];
  fs::remove_all(out), fs::remove_all(full);
}
