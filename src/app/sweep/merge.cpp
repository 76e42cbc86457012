#include "app/sweep/merge.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <map>
#include <tuple>

#include "app/sweep/plan.h"
#include "app/sweep/run_folder.h"
#include "core/atomic_file.h"
#include "core/output.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

namespace {

ResultRow row_of(const fs::path& run_dir, const nlohmann::json& info, const nlohmann::json& s,
                 const fs::path& out) {
  ResultRow r;
  r.branch = info.at("branch").get<std::string>();
  r.theta = info.at("theta").get<double>();
  r.seed = info.at("seed").get<std::uint64_t>();
  r.t_target = json_number(info, "t_target", 0);
  r.q_tilde_at_target = json_number(info, "q_tilde_at_target");
  r.airborne_at_target = static_cast<int>(json_number(info, "airborne_at_target", -1));
  r.status = s.value("status", "ok");
  const auto& sat = s.at("saturated_flux");
  r.q_tilde = json_number(sat, "q_tilde");
  r.error = json_number(sat, "error");
  r.window_start = json_number(sat, "t_start");
  r.window_end = json_number(sat, "t_end");
  r.settled = s.value("settled", false);
  r.settling_time = r.settled ? json_number(s, "settling_time") - r.t_target : kNaN;
  r.flowing_fraction = json_number(info, "flowing_fraction");
  r.sustained = r.status == "ok" && !r.settled && !(r.flowing_fraction < 0.5);
  r.t_end = json_number(s, "t_end");
  r.steps = s.value("steps", 0L);
  r.wall_seconds = json_number(s, "wall_seconds");
  r.particle_steps_per_second = json_number(s, "particle_steps_per_second");
  const auto& par = s.at("parameters");
  r.n_grains = par.value("N", 0);
  r.width = json_number(par, "width") / json_number(par, "d_mean");
  r.perturbations = s.value("perturbations", 0);
  r.commit = s.value("commit", "");
  r.build_type = s.value("build_type", "");
  r.run = fs::absolute(run_dir)
              .lexically_normal()
              .lexically_relative(fs::absolute(out).lexically_normal())
              .string();
  // The lifetime at the target and the live flux: as the run recorded it, else from its time
  // series (runs of older versions recorded neither, nor stop_flux: theirs was the default;
  // merge_runs then records it in run.json).
  const RunLifetime life =
      info.contains("lifetime") && info["lifetime"].is_object()
          ? lifetime_of(info["lifetime"])
          : run_lifetime(read_timeseries((run_dir / "timeseries.csv").string()), r.t_target,
                         json_number(par, "stop_flux", MeasureSection{}.stop_flux));
  r.lifetime = life.lifetime;
  r.lifetime_censored = life.censored;
  r.live_q_tilde = life.live_q;
  r.live_error = life.live_error;
  r.live_seconds = life.live_seconds;
  r.airborne_mean = life.airborne;
  return r;
}

}  // namespace

std::vector<ResultRow> merge_runs(const std::vector<std::string>& dirs, const std::string& out,
                                  bool quiet) {
  std::map<std::tuple<int, std::string, double, std::uint64_t>, ResultRow> rows;
  int duplicates = 0;
  auto rank = [](const std::string& b) {
    const auto it = std::find(kBranches.begin(), kBranches.end(), b);
    return static_cast<int>(it - kBranches.begin());
  };
  for (const std::string& dir : dirs) {
    const fs::path runs = fs::path(dir) / "runs";
    std::error_code ec;
    if (!fs::is_directory(runs, ec)) {
      std::fprintf(stderr, "saltation merge: %s has no runs/ folder\n", dir.c_str());
      continue;
    }
    for (const auto& b : fs::directory_iterator(runs))
      for (const auto& t : fs::directory_iterator(b.path()))
        for (const auto& s : fs::directory_iterator(t.path())) {
          if (!s.is_directory() || is_temporary(s.path()) || is_set_aside(s.path())) continue;
          auto info = read_json(s.path() / "run.json");
          const auto summary = read_json(s.path() / "summary.json");
          if (!info || !summary) {
            const RunRecord record = read_record(s.path());
            if (record.state == RunRecord::kDamaged && !is_set_aside(s.path()))
              std::fprintf(stderr,
                           "saltation merge: %s: %s (skipped; `saltation sweep` makes it again)\n",
                           s.path().c_str(), record.why.c_str());
            continue;
          }
          ResultRow r;
          try {
            r = row_of(s.path(), *info, *summary, out);
            if (!info->contains("lifetime")) {
              // Recorded once, so that run.json and summary.json alone can be kept and merged.
              RunLifetime l;
              l.lifetime = r.lifetime, l.censored = r.lifetime_censored;
              l.live_q = r.live_q_tilde, l.live_error = r.live_error;
              l.live_seconds = r.live_seconds, l.airborne = r.airborne_mean;
              (*info)["lifetime"] = lifetime_json(l);
              try {
                write_file_atomically((s.path() / "run.json").string(), info->dump(2) + '\n');
              } catch (const std::runtime_error& e) {  // a read-only copy still merges
                std::fprintf(stderr, "saltation merge: warning: %s\n", e.what());
              }
            }
          } catch (const std::exception& e) {
            std::fprintf(stderr, "saltation merge: %s: %s (skipped)\n", s.path().c_str(), e.what());
            continue;
          }
          const auto key = std::make_tuple(rank(r.branch), r.branch, r.theta, r.seed);
          const auto it = rows.find(key);
          if (it != rows.end()) {
            ++duplicates;
            if (shortest(it->second.q_tilde) != shortest(r.q_tilde))
              std::fprintf(stderr,
                           "saltation merge: %s and %s are the same run with different q~ (%s, "
                           "%s); keeping the first\n",
                           it->second.run.c_str(), r.run.c_str(),
                           shortest(it->second.q_tilde).c_str(), shortest(r.q_tilde).c_str());
            continue;
          }
          rows.emplace(key, std::move(r));
        }
  }
  std::vector<ResultRow> list;
  for (auto& [k, r] : rows) list.push_back(std::move(r));
  fs::create_directories(out);
  write_results((fs::path(out) / "results.csv").string(), list);
  // The plan's figure choices travel with the results.
  if (!fs::exists(fs::path(out) / "sweep.json"))
    for (const std::string& dir : dirs)
      if (fs::exists(fs::path(dir) / "sweep.json")) {
        std::error_code ec;
        fs::copy_file(fs::path(dir) / "sweep.json", fs::path(out) / "sweep.json", ec);
        break;
      }
  if (!quiet)
    std::fprintf(stderr, "saltation merge: %zu runs%s -> %s\n", list.size(),
                 duplicates ? (" (" + std::to_string(duplicates) + " found twice)").c_str() : "",
                 (fs::path(out) / "results.csv").c_str());
  return list;
}

}  // namespace saltation::sweep
