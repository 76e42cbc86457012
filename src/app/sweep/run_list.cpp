#include "app/sweep/run_list.h"

#include <algorithm>
#include <charconv>
#include <system_error>

#include "core/text.h"

namespace saltation::sweep {

std::string theta_folder(double theta) {
  return "theta_" + shortest(theta);
}

nlohmann::json RunSpec::identity() const {
  nlohmann::json id = {{"version", SALTATION_VERSION},
                       {"branch", branch},
                       {"theta", theta},
                       {"seed", seed},
                       {"sets", sets},
                       {"t_target", t_target},
                       {"duration", duration},
                       {"ramp", ramp ? nlohmann::json{ramp_t0, ramp_t1} : nlohmann::json(nullptr)}};
  // Only where there is one, so that runs of the other branches keep the identity they had.
  if (perturb_at >= 0) id["perturb"] = {perturb_at, perturb_probability};
  return id;
}

std::string RunSpec::hold_key() const {
  if (!ramp || hold_end() <= 0) return "";
  // Every override (seed, down.from, duration, ...) and when the ramp starts.
  std::string key = shortest(ramp_t0);
  for (const std::string& s : sets) key += "\n" + s;
  return key;
}

bool shares_hold(const RunSpec& run, const Scene& scene) {
  return !run.hold_key().empty() && !scene.output.grains;
}

namespace {

/// The plan's base scene with overrides, from the text read with the plan (the file when the
/// plan was made in code without it).
Scene plan_scene(const Plan& plan, const std::vector<std::string>& sets) {
  if (plan.scene_text.empty()) return load_scene(plan.scene, sets);
  return parse_scene(plan.scene_text, plan.scene, sets);
}

}  // namespace

std::vector<RunSpec> expand(const Plan& plan, const std::vector<std::string>& extra_sets) {
  std::vector<std::string> common = plan.sets;
  common.insert(common.end(), extra_sets.begin(), extra_sets.end());
  const Scene base = plan_scene(plan, common);
  const double rel_start = plan.measure_start >= 0 ? plan.measure_start
                           : (base.measure.start >= 0 && base.measure.start < plan.duration)
                               ? base.measure.start
                               : 0.4 * plan.duration;
  if (rel_start >= plan.duration)
    throw SceneError{plan.path + ": plan.measure_start: must be < plan.duration = " +
                     shortest(plan.duration) + " s"};
  const bool restart =
      std::find(plan.branches.begin(), plan.branches.end(), "restart") != plan.branches.end();
  if (restart && plan.restart_at >= base.run.settle_window)
    throw SceneError{plan.path + ": restart.at: must be < run.settle_window = " +
                     shortest(base.run.settle_window) +
                     " s (a bed at rest longer than that counts as settled and the run ends)"};
  std::vector<RunSpec> runs;
  int index = 0;
  for (const std::string& branch : plan.branches) {
    for (double theta : plan.shields) {
      for (std::uint64_t seed : plan.seeds) {
        RunSpec r;
        r.index = index++;
        r.branch = branch;
        r.theta = theta;
        r.seed = seed;
        r.rel = "runs/" + branch + "/" + theta_folder(theta) + "/seed_" + std::to_string(seed);
        r.sets = common;
        const bool perturb = branch == "perturbation", lift = branch == "lift";
        r.sets.push_back("perturbation.probability=" +
                         shortest(perturb ? plan.perturbation_probability : 0.0));
        if (perturb && plan.perturbation_interval > 0)
          r.sets.push_back("perturbation.interval=" + shortest(plan.perturbation_interval));
        r.sets.push_back("wind.lift=" + shortest(lift ? plan.lift : 0.0));
        const bool can_stop = branch == "trigger" || branch == "down" || branch == "restart";
        r.sets.push_back(std::string("run.stop_when_settled=") +
                         (can_stop && plan.stop_when_settled ? "true" : "false"));
        if (branch == "down") {
          r.t_target = plan.down_hold + plan.down_ramp;
          r.ramp = true;
          r.ramp_t0 = plan.down_hold;
          r.ramp_t1 = plan.down_ramp > 0 ? plan.down_hold + plan.down_ramp : -1;
          r.sets.push_back("wind.shields=" + shortest(plan.down_from));
        } else {
          r.sets.push_back("wind.shields=" + shortest(theta));
        }
        if (branch == "restart") {
          r.sets.push_back("trigger.count=0");
          r.t_target = r.perturb_at = plan.restart_at;
          r.perturb_probability = plan.restart_probability;
        }
        r.duration = r.t_target + plan.duration;
        r.sets.push_back("run.seed=" + std::to_string(seed));
        r.sets.push_back("run.duration=" + shortest(r.duration));
        r.sets.push_back("measure.start=" + shortest(r.t_target + rel_start));
        r.sets.push_back("render.enabled=false");
        runs.push_back(std::move(r));
      }
    }
  }
  return runs;
}

Scene scene_for(const Plan& plan, const RunSpec& run) {
  Scene s = plan_scene(plan, run.sets);
  if (run.ramp) {
    Event e;
    e.kind = EventKind::kShields;
    e.t = run.ramp_t0;
    e.t_end = run.ramp_t1;
    e.shields = run.theta;
    s.events.push_back(e);
  }
  if (run.perturb_at >= 0) {
    Event e;
    e.kind = EventKind::kPerturb;
    e.t = run.perturb_at;
    e.probability = run.perturb_probability;
    s.events.push_back(e);
  }
  std::stable_sort(s.events.begin(), s.events.end(),
                   [](const Event& a, const Event& b) { return a.t < b.t; });
  return s;
}

bool parse_shard(const std::string& text, Shard& s) {
  if (text.empty()) return true;
  // Digits on both sides, all of them: "/2" is no shard, and 4294967297 is no int.
  constexpr long kMostShards = 1'000'000;
  const auto slash = text.find('/');
  if (slash == std::string::npos) return false;
  long i = -1, n = -1;
  const char* begin = text.data();
  const char* end = begin + text.size();
  const auto [i_end, i_error] = std::from_chars(begin, begin + slash, i);
  const auto [n_end, n_error] = std::from_chars(begin + slash + 1, end, n);
  if (i_error != std::errc() || i_end != begin + slash || n_error != std::errc() || n_end != end)
    return false;
  if (n < 1 || n > kMostShards || i < 0 || i >= n) return false;
  s = {static_cast<int>(i), static_cast<int>(n)};
  return true;
}

}  // namespace saltation::sweep
