// `saltation merge`: the finished runs of one or more sweep folders gathered into a row each of
// results.csv (the same run found twice counts once).
#pragma once

#include <string>
#include <vector>

#include "app/sweep/results.h"

namespace saltation::sweep {

/// Gathers the finished runs of the sweep folders into out/results.csv; returns the rows.
std::vector<ResultRow> merge_runs(const std::vector<std::string>& dirs, const std::string& out,
                                  bool quiet);

}  // namespace saltation::sweep
