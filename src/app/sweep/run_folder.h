// A run's folder on disk, DIR/runs/<branch>/theta_<x>/seed_<n>/: what it holds (nothing, a
// finished run, or a damaged one), the temporary folder a run is made in
// (seed_<n>.tmp-<pid>@<host>, renamed when complete), the leftovers of killed sweeps, and the
// records of run.json that merge reads back.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "app/analysis/lifetime.h"
#include "app/sweep/results.h"

namespace saltation::sweep {

/// A run's temporary folder (seed_<n>.tmp-...): a run under way, or the leftover of a killed one.
bool is_temporary(const std::filesystem::path& p);

/// The JSON file, or nothing when it is missing or not whole.
std::optional<nlohmann::json> read_json(const std::filesystem::path& p);

/// What a run's folder holds: nothing yet, a finished run (run.json and summary.json both whole),
/// or something else (a record missing, cut short or changed), which is made again.
struct RunRecord {
  enum State { kAbsent, kFinished, kDamaged } state = kAbsent;
  std::string why;                     // kDamaged: what is wrong
  std::optional<nlohmann::json> info;  // kFinished: run.json
};

RunRecord read_record(const std::filesystem::path& final_dir);

/// A folder set_aside() moved out of the way (<folder>.damaged-<n>).
bool is_set_aside(const std::filesystem::path& p);

/// Moves a run folder that is not a finished run aside (<folder>.damaged-<n>), so that the run
/// can be made again and nothing is deleted; returns where it went.
std::filesystem::path set_aside(const std::filesystem::path& final_dir);

/// The suffix of this process's temporary run folders: .tmp-<pid>@<host>.
std::string temporary_suffix();

/// Leftovers of interrupted runs: seed_<n>.tmp-<pid>@<host> of a process of this host that is gone
/// (or of this process), and seed_<n>.checkpoint.tmp-<pid> of a process killed while it wrote the
/// checkpoint (the caller holds the run's claim). Folders of other hosts are left alone (and
/// ignored by merge).
void remove_stale(const std::filesystem::path& final_dir);

/// A number of a JSON object, or `fallback` when the key is missing or not a number.
double json_number(const nlohmann::json& j, const char* key, double fallback = kNaN);

/// The lifetime record of run.json, and back.
nlohmann::json lifetime_json(const RunLifetime& l);
RunLifetime lifetime_of(const nlohmann::json& j);

}  // namespace saltation::sweep
