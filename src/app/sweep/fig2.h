// Fig. 2: the flux series q~(t) of chosen runs of a sweep, one panel each (fig2.png, fig2.csv).
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/sweep/figures.h"

namespace saltation::sweep {

/// The runs the options name, or (none named) near the onset of the first branch: the highest
/// theta where a run stopped (the one that took longest) and the lowest where one kept going.
/// Each run's series is read from DIR/<run>/timeseries.csv.
void make_fig2(const std::string& dir, const std::vector<ResultRow>& rows,
               const std::vector<std::string>& branches, const FigureOptions& o,
               const std::filesystem::path& out);

}  // namespace saltation::sweep
