// Where a sweep stands before it starts: which runs of the plan are this shard's, which of those
// a sweep into the same folder finished before (a restarted sweep skips them and repeats none),
// and which are still to run. A finished run of another plan, or of another text of the base
// scene, stops the sweep rather than mixing with its runs.
#pragma once

#include <filesystem>
#include <vector>

#include "app/sweep/plan.h"
#include "app/sweep/run_list.h"

namespace saltation::sweep {

struct Survey {
  std::vector<const RunSpec*> mine;  // this shard's runs, in the plan's order
  std::vector<const RunSpec*> todo;  // those not finished yet
  int skipped = 0;                   // finished before
  double planned = 0;                // simulated seconds still to run
};

/// Surveys the runs' folders in `dir` (a damaged one is said, unless quiet, and made again).
/// Returns kExitOk, or kExitBadInput after a message when a finished run is not this plan's.
int survey_runs(const Plan& plan, const std::vector<RunSpec>& runs, const Shard& shard,
                const std::filesystem::path& dir, bool quiet, Survey& survey);

}  // namespace saltation::sweep
