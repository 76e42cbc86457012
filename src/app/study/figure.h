// The figure of the accuracy study, accuracy.png: four panels of error against cost (flux, wind
// profile, restitution, energy drift), a line per knob through its values with the default
// among them, the reference and the presets, and the Pareto front ringed.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "app/study/grid.h"
#include "app/study/results.h"

namespace saltation::study {

/// Draws the figure of the results into `path`; `scene` describes the scene in the title.
/// Throws std::runtime_error when the PNG cannot be written.
void write_figure(const std::filesystem::path& path, const std::vector<Result>& results,
                  const Result& ref, const Plan& plan, const std::string& scene,
                  const std::string& subtitle);

}  // namespace saltation::study
