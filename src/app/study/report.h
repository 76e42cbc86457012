// The tables of the accuracy study: accuracy.csv (every number of every point) and accuracy.md
// (what was run, the results per knob, the skin, the presets and which setting is the default),
// keeping the notes written by hand below its notes line.
#pragma once

#include <filesystem>
#include <vector>

#include "app/study/grid.h"
#include "app/study/results.h"
#include "app/study/study.h"

namespace saltation::study {

void write_csv(const std::filesystem::path& path, const std::vector<Result>& results);

/// The report of a study made with options `o` in wall_minutes on `jobs` threads.
void write_markdown(const std::filesystem::path& path, const std::vector<Result>& results,
                    const Plan& plan, const StudyOptions& o, double wall_minutes, int jobs);

}  // namespace saltation::study
