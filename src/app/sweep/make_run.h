// One run of a sweep, made: claimed (another sweep into the same folder may be making it),
// simulated into its temporary folder, recorded in run.json, and renamed into place when
// complete, so that a folder seed_<n> always holds a finished run. A run that a signal stopped is
// dropped; one that failed is counted. The down branch's runs of one seed share their hold (the
// same seconds at down.from before each ramps to its target): the first keeps its state at the
// hold's end and the others go on from it, with the same outputs bit for bit; the state is also
// kept in DIR/holds/ as soon as it is made, for the sweeps into the folder that come later (a
// restart, a second process). A run under way checkpoints its state beside its folder
// (seed_<n>.checkpoint) every so often and when a signal stops it, and the next sweep into the
// folder goes on from there: a sweep killed, or cut off at the end of a session, loses minutes
// rather than its runs.
#pragma once

#include <atomic>
#include <filesystem>
#include <map>
#include <memory>
#include <mutex>
#include <string>

#include "app/sweep/plan.h"
#include "app/sweep/progress.h"
#include "app/sweep/run_list.h"
#include "core/run.h"

namespace saltation::sweep {

/// A run's checkpoint (beside its folder) and the tag it is written for: the run, the plan and the
/// fingerprint of the plan's scene text.
std::filesystem::path checkpoint_file(const std::filesystem::path& dir, const RunSpec& r);
std::string checkpoint_tag(const Plan& plan, const RunSpec& r);
/// The file of the hold `r` shares (DIR/holds/) and its tag (the plan, the scene and the key).
std::filesystem::path hold_file(const std::filesystem::path& dir, const RunSpec& r);
std::string hold_tag(const Plan& plan, const RunSpec& r);

class RunMaker {
 public:
  /// Runs of `plan` into `dir`, with beds from `bed_cache` ("" : every bed settled anew), told to
  /// the board; a checkpoint every `checkpoint_every` seconds of wall time (0: none, and no
  /// checkpoint or hold file is written or read).
  RunMaker(const Plan& plan, std::filesystem::path dir, std::string bed_cache, bool quiet,
           Board& board, double checkpoint_every);
  /// Makes the run on the worker `slot` (from every worker at once).
  void make(const RunSpec& r, int slot);
  /// Runs that could not be made (an error, not a numerical failure of the simulation).
  int errors() const { return errors_; }

 private:
  const Plan& plan_;
  std::filesystem::path dir_;
  std::string cache_;
  std::string scene_print_;  // the fingerprint of the plan's scene text, kept in run.json
  bool quiet_;
  Board& board_;
  double checkpoint_every_;
  /// The state at the end of the hold `r` shares with the runs of its seed (null: none kept yet),
  /// from memory or from its file (read into a copy of `run`'s world and recorder).
  std::shared_ptr<const RunState> hold_of(const RunSpec& r, const Run& run);
  void keep_hold(const RunSpec& r, RunState state);

  std::mutex holds_mutex_;
  std::map<std::string, std::shared_ptr<const RunState>> holds_;  // by RunSpec::hold_key()
  std::atomic<bool> warned_{false};  // the scene's warnings are said once a sweep
  std::atomic<int> errors_{0};
};

}  // namespace saltation::sweep
