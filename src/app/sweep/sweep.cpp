#include "app/sweep/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <toml++/toml.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <thread>

#include "app/live/terminal.h"
#include "app/util/work_pool.h"
#include "core/atomic_file.h"
#include "core/bed.h"
#include "core/errors.h"
#include "core/model.h"
#include "core/output.h"
#include "core/provenance.h"
#include "core/run.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

namespace {

const std::vector<std::string> kBranches = {"trigger", "perturbation", "lift", "down", "restart"};

std::string shortest(double v) {
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// ---------------------------------------------------------------------------------------------
// Plan files.

struct PlanReader {
  std::string path;
  std::string at(const toml::node& n, const std::string& key) const {
    return path + ":" + std::to_string(n.source().begin.line) + ": " + key;
  }
  [[noreturn]] void fail(const toml::node& n, const std::string& key,
                         const std::string& what) const {
    throw PlanError{at(n, key) + ": " + what};
  }
  double real(const toml::node& n, const std::string& key, double lo, bool strict) const {
    double v;
    if (const auto* f = n.as_floating_point())
      v = f->get();
    else if (const auto* i = n.as_integer())
      v = static_cast<double>(i->get());
    else
      fail(n, key, "expected a number");
    if (!std::isfinite(v) || (strict ? !(v > lo) : !(v >= lo)))
      fail(n, key,
           std::string("must be ") + (strict ? "> " : ">= ") + shortest(lo) + " (got " +
               shortest(v) + ")");
    return v;
  }
  // A Shields number of a run: within the scene's bound for wind.shields (kMaxShields).
  double shields(const toml::node& n, const std::string& key, bool strict) const {
    const double v = real(n, key, 0, strict);
    if (v > kMaxShields)
      fail(n, key, "must be <= " + shortest(kMaxShields) + " (got " + shortest(v) + ")");
    return v;
  }
  std::uint64_t seed(const toml::node& n, const std::string& key) const {
    const auto* i = n.as_integer();
    if (!i || i->get() < 0) fail(n, key, "expected an integer >= 0");
    return static_cast<std::uint64_t>(i->get());
  }
  std::string text(const toml::node& n, const std::string& key) const {
    const auto* s = n.as_string();
    if (!s) fail(n, key, "expected a string");
    return s->get();
  }
  bool boolean(const toml::node& n, const std::string& key) const {
    const auto* b = n.as_boolean();
    if (!b) fail(n, key, "expected true or false");
    return b->get();
  }
  const toml::array& array(const toml::node& n, const std::string& key) const {
    const auto* a = n.as_array();
    if (!a) fail(n, key, "expected an array");
    return *a;
  }
  const toml::table& table(const toml::node& n, const std::string& key) const {
    const auto* t = n.as_table();
    if (!t) fail(n, key, "expected a table [" + key + "]");
    return *t;
  }
  [[noreturn]] void unknown(const toml::node& n, const std::string& key,
                            const std::string& allowed) const {
    fail(n, key, "unknown key (" + allowed + ")");
  }
};

}  // namespace

Plan load_plan(const std::string& path) {
  std::error_code ec;
  if (!fs::exists(path, ec) || fs::is_directory(path, ec))
    throw PlanError{path + ": no such plan file"};
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw PlanError{path + ":" + std::to_string(e.source().begin.line) +
                    ": invalid TOML: " + std::string(e.description())};
  }
  PlanReader r{path};
  Plan p;
  p.path = path;
  p.name = fs::path(path).stem().string();
  bool have_shields = false, have_duration = false, have_scene = false;
  for (auto&& [k, node] : root) {
    const std::string table(k.str());
    if (table == "plan") {
      for (auto&& [kk, v] : r.table(node, table)) {
        const std::string key = "plan." + std::string(kk.str());
        const std::string leaf(kk.str());
        if (leaf == "name") {
          p.name = r.text(v, key);
          if (p.name.empty() || p.name.find_first_of("/\\") != std::string::npos)
            r.fail(v, key, "must be a name without / or \\");
        } else if (leaf == "scene") {
          p.scene = r.text(v, key);
          have_scene = true;
          if (fs::path(p.scene).is_relative())
            p.scene = (fs::path(path).parent_path() / p.scene).lexically_normal().string();
        } else if (leaf == "shields") {
          for (const auto& e : r.array(v, key)) p.shields.push_back(r.shields(e, key, true));
          have_shields = true;
        } else if (leaf == "seeds") {
          if (const auto* n = v.as_integer()) {
            if (n->get() < 1) r.fail(v, key, "a count of seeds must be >= 1");
            for (std::int64_t s = 1; s <= n->get(); ++s)
              p.seeds.push_back(static_cast<std::uint64_t>(s));
          } else {
            for (const auto& e : r.array(v, key)) p.seeds.push_back(r.seed(e, key));
          }
        } else if (leaf == "duration") {
          p.duration = r.real(v, key, 0, true);
          have_duration = true;
        } else if (leaf == "measure_start") {
          p.measure_start = r.real(v, key, 0, false);
        } else if (leaf == "branches") {
          p.branches.clear();
          for (const auto& e : r.array(v, key)) {
            const std::string b = r.text(e, key);
            if (std::find(kBranches.begin(), kBranches.end(), b) == kBranches.end())
              r.fail(e, key,
                     "unknown branch \"" + b + "\" (trigger, perturbation, lift, down, restart)");
            if (std::find(p.branches.begin(), p.branches.end(), b) != p.branches.end())
              r.fail(e, key, "branch \"" + b + "\" twice");
            p.branches.push_back(b);
          }
        } else if (leaf == "stop_when_settled") {
          p.stop_when_settled = r.boolean(v, key);
        } else if (leaf == "set") {
          for (const auto& e : r.array(v, key)) p.sets.push_back(r.text(e, key));
        } else {
          r.unknown(v, key,
                    "[plan] keys: name, scene, shields, seeds, duration, measure_start, branches, "
                    "stop_when_settled, set");
        }
      }
    } else if (table == "perturbation") {
      for (auto&& [kk, v] : r.table(node, table)) {
        const std::string key = table + "." + std::string(kk.str());
        if (kk.str() == "probability") {
          p.perturbation_probability = r.real(v, key, 0, true);
          if (p.perturbation_probability > 1) r.fail(v, key, "must be <= 1");
        } else if (kk.str() == "interval") {
          p.perturbation_interval = r.real(v, key, 0, true);
        } else {
          r.unknown(v, key, "[perturbation] keys: probability, interval");
        }
      }
    } else if (table == "lift") {
      for (auto&& [kk, v] : r.table(node, table)) {
        const std::string key = table + "." + std::string(kk.str());
        if (kk.str() == "coefficient")
          p.lift = r.real(v, key, 0, true);
        else
          r.unknown(v, key, "[lift] keys: coefficient");
      }
    } else if (table == "down") {
      for (auto&& [kk, v] : r.table(node, table)) {
        const std::string key = table + "." + std::string(kk.str());
        if (kk.str() == "from")
          p.down_from = r.shields(v, key, true);
        else if (kk.str() == "hold")
          p.down_hold = r.real(v, key, 0, true);
        else if (kk.str() == "ramp")
          p.down_ramp = r.real(v, key, 0, false);
        else
          r.unknown(v, key, "[down] keys: from, hold, ramp");
      }
    } else if (table == "restart") {
      for (auto&& [kk, v] : r.table(node, table)) {
        const std::string key = table + "." + std::string(kk.str());
        if (kk.str() == "at") {
          p.restart_at = r.real(v, key, 0, true);
        } else if (kk.str() == "probability") {
          p.restart_probability = r.real(v, key, 0, true);
          if (p.restart_probability > 1) r.fail(v, key, "must be <= 1");
        } else {
          r.unknown(v, key, "[restart] keys: at, probability");
        }
      }
    } else if (table == "figures") {
      for (auto&& [kk, v] : r.table(node, table)) {
        const std::string key = table + "." + std::string(kk.str());
        if (kk.str() == "zoom") {
          const auto& a = r.array(v, key);
          if (a.size() != 2) r.fail(v, key, "expected [theta_min, theta_max]");
          p.zoom_min = r.real(*a.get(0), key, 0, false);
          p.zoom_max = r.real(*a.get(1), key, 0, false);
          if (!(p.zoom_max > p.zoom_min)) r.fail(v, key, "theta_max must be > theta_min");
        } else if (kk.str() == "fig2") {
          const auto& a = r.array(v, key);
          if (!a.is_array_of_tables()) r.fail(v, key, "expected [[figures.fig2]] tables");
          for (const auto& e : a) {
            Fig2Pick pick;
            bool b = false, t = false;
            for (auto&& [ek, ev] : *e.as_table()) {
              const std::string ekey = key + "." + std::string(ek.str());
              if (ek.str() == "branch")
                pick.branch = r.text(ev, ekey), b = true;
              else if (ek.str() == "theta")
                pick.theta = r.real(ev, ekey, 0, true), t = true;
              else if (ek.str() == "seed")
                pick.seed = r.seed(ev, ekey);
              else
                r.unknown(ev, ekey, "keys: branch, theta, seed");
            }
            if (!b || !t) r.fail(e, key, "needs branch and theta (and seed, default 0)");
            p.fig2.push_back(pick);
          }
        } else {
          r.unknown(v, key, "[figures] keys: zoom, fig2");
        }
      }
    } else {
      r.unknown(node, table,
                "tables: [plan], [perturbation], [lift], [down], [restart], [figures]");
    }
  }
  if (!have_scene) throw PlanError{path + ": plan.scene: missing (the base scene file)"};
  if (std::ifstream in(p.scene); in) {
    std::ostringstream text;
    text << in.rdbuf();
    p.scene_text = text.str();
  }
  if (!have_shields || p.shields.empty())
    throw PlanError{path + ": plan.shields: missing (the target Shields numbers)"};
  if (!have_duration)
    throw PlanError{path + ": plan.duration: missing (s at each target Shields number)"};
  if (p.seeds.empty()) p.seeds = {1};
  if (p.branches.empty()) throw PlanError{path + ": plan.branches: empty"};
  std::set<std::string> labels;
  for (double t : p.shields)
    if (!labels.insert(theta_folder(t)).second)
      throw PlanError{path + ": plan.shields: " + shortest(t) + " twice"};
  std::set<std::uint64_t> seeds(p.seeds.begin(), p.seeds.end());
  if (seeds.size() != p.seeds.size()) throw PlanError{path + ": plan.seeds: a seed twice"};
  return p;
}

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

/// The plan's base scene with overrides, from the text read with the plan (the file when the
/// plan was made in code without it).
Scene plan_scene(const Plan& plan, const std::vector<std::string>& sets) {
  if (plan.scene_text.empty()) return load_scene(plan.scene, sets);
  return parse_scene(plan.scene_text, plan.scene, sets);
}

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

// ---------------------------------------------------------------------------------------------
// Merge.

namespace {

bool is_temporary(const fs::path& p) {
  return p.filename().string().find(".tmp-") != std::string::npos;
}

std::optional<nlohmann::json> read_json(const fs::path& p) {
  std::ifstream in(p);
  if (!in) return std::nullopt;
  try {
    nlohmann::json j;
    in >> j;
    return j;
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

/// What a run's folder holds: nothing yet, a finished run (run.json and summary.json both whole),
/// or something else (a record missing, cut short or changed), which is made again.
struct RunRecord {
  enum State { kAbsent, kFinished, kDamaged } state = kAbsent;
  std::string why;                     // kDamaged: what is wrong
  std::optional<nlohmann::json> info;  // kFinished: run.json
};

RunRecord read_record(const fs::path& final_dir) {
  std::error_code ec;
  if (!fs::exists(final_dir, ec)) return {};
  auto info = read_json(final_dir / "run.json");
  const auto summary = read_json(final_dir / "summary.json");
  if (info && summary) return {RunRecord::kFinished, "", std::move(info)};
  const char* file = !summary ? "summary.json" : "run.json";
  return {RunRecord::kDamaged,
          std::string(file) + (fs::exists(final_dir / file, ec) ? " is damaged" : " is missing"),
          std::nullopt};
}

bool is_set_aside(const fs::path& p) {
  return p.filename().string().find(".damaged-") != std::string::npos;
}

/// Moves a run folder that is not a finished run aside (<folder>.damaged-<n>), so that the run
/// can be made again and nothing is deleted; returns where it went.
fs::path set_aside(const fs::path& final_dir) {
  for (int n = 1;; ++n) {
    const fs::path aside = final_dir.string() + ".damaged-" + std::to_string(n);
    std::error_code ec;
    if (fs::exists(aside, ec)) continue;
    fs::rename(final_dir, aside, ec);
    if (ec)
      throw std::runtime_error("cannot move " + final_dir.string() + " aside: " + ec.message());
    return aside;
  }
}

double num(const nlohmann::json& j, const char* key, double fallback = kNaN) {
  return j.contains(key) && j[key].is_number() ? j[key].get<double>() : fallback;
}

nlohmann::json lifetime_json(const RunLifetime& l) {
  return {{"lifetime", l.lifetime},         {"censored", l.censored},
          {"live_q_tilde", l.live_q},       {"live_error", l.live_error},
          {"live_seconds", l.live_seconds}, {"airborne", l.airborne}};
}

RunLifetime lifetime_of(const nlohmann::json& j) {
  RunLifetime l;
  l.lifetime = num(j, "lifetime");
  l.censored = j.value("censored", false);
  l.live_q = num(j, "live_q_tilde");
  l.live_error = num(j, "live_error");
  l.live_seconds = num(j, "live_seconds", 0);
  l.airborne = num(j, "airborne");
  return l;
}

ResultRow row_of(const fs::path& run_dir, const nlohmann::json& info, const nlohmann::json& s,
                 const fs::path& out) {
  ResultRow r;
  r.branch = info.at("branch").get<std::string>();
  r.theta = info.at("theta").get<double>();
  r.seed = info.at("seed").get<std::uint64_t>();
  r.t_target = num(info, "t_target", 0);
  r.q_tilde_at_target = num(info, "q_tilde_at_target");
  r.airborne_at_target = static_cast<int>(num(info, "airborne_at_target", -1));
  r.status = s.value("status", "ok");
  const auto& sat = s.at("saturated_flux");
  r.q_tilde = num(sat, "q_tilde");
  r.error = num(sat, "error");
  r.window_start = num(sat, "t_start");
  r.window_end = num(sat, "t_end");
  r.settled = s.value("settled", false);
  r.settling_time = r.settled ? num(s, "settling_time") - r.t_target : kNaN;
  r.flowing_fraction = num(info, "flowing_fraction");
  r.sustained = r.status == "ok" && !r.settled && !(r.flowing_fraction < 0.5);
  r.t_end = num(s, "t_end");
  r.steps = s.value("steps", 0L);
  r.wall_seconds = num(s, "wall_seconds");
  r.particle_steps_per_second = num(s, "particle_steps_per_second");
  const auto& par = s.at("parameters");
  r.n_grains = par.value("N", 0);
  r.width = num(par, "width") / num(par, "d_mean");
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
                         num(par, "stop_flux", MeasureSection{}.stop_flux));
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
            if (format_double(it->second.q_tilde) != format_double(r.q_tilde))
              std::fprintf(stderr,
                           "saltation merge: %s and %s are the same run with different q~ (%s, "
                           "%s); keeping the first\n",
                           it->second.run.c_str(), r.run.c_str(),
                           format_double(it->second.q_tilde).c_str(),
                           format_double(r.q_tilde).c_str());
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

// ---------------------------------------------------------------------------------------------
// Running a sweep.

namespace {

std::string duration_text(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

// An exclusive lock on a bed of the cache, across threads and processes: the first run that needs
// a bed settles and stores it while the others wait, then they read it. (Two writers of one bed
// would share the cache's temporary file.)
class BedLock {
 public:
  BedLock(const std::string& cache, const Scene& scene) {
    if (cache.empty() || scene.grains.count == 0) return;
    std::error_code ec;
    fs::create_directories(cache, ec);
    const std::string name =
        "bed-" + fingerprint_hex(bed_key(scene, resolve_model(scene))) + ".lock";
    fd_ = ::open((fs::path(cache) / name).c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    if (fd_ >= 0) ::flock(fd_, LOCK_EX);
  }
  ~BedLock() {
    if (fd_ >= 0) ::close(fd_);  // releases the lock
  }
  BedLock(const BedLock&) = delete;
  BedLock& operator=(const BedLock&) = delete;

 private:
  int fd_ = -1;
};

// A run's claim, across processes: two sweeps into one folder share its runs instead of both
// making every one. A lock (flock) on <run folder>.lock, held while the run is made; the kernel
// lets it go when the process ends, however it ends.
class RunClaim {
 public:
  explicit RunClaim(const fs::path& final_dir) {
    std::error_code ec;
    fs::create_directories(final_dir.parent_path(), ec);
    fd_ = ::open((final_dir.string() + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    held_ = fd_ >= 0 && ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
  }
  ~RunClaim() {
    if (fd_ >= 0) ::close(fd_);
  }
  RunClaim(const RunClaim&) = delete;
  RunClaim& operator=(const RunClaim&) = delete;
  /// False: another process is making this run.
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

// The suffix of this process's temporary run folders: .tmp-<pid>@<host>.
std::string temporary_suffix() {
  char host[256] = {0};
  if (::gethostname(host, sizeof host - 1) != 0) host[0] = 0;
  return ".tmp-" + std::to_string(::getpid()) + "@" + host;
}

// Leftovers of interrupted runs: seed_<n>.tmp-<pid>@<host> of a process of this host that is gone
// (or of this process). Those of other hosts are left alone (and ignored by merge).
void remove_stale(const fs::path& final_dir) {
  std::error_code ec;
  const fs::path parent = final_dir.parent_path();
  if (!fs::is_directory(parent, ec)) return;
  const std::string prefix = final_dir.filename().string() + ".tmp-";
  const std::string mine = temporary_suffix();
  const std::string host = mine.substr(mine.find('@'));
  for (const auto& e : fs::directory_iterator(parent, ec)) {
    const std::string name = e.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const auto at = name.find('@', prefix.size());
    if (at == std::string::npos || name.substr(at) != host) continue;
    const long pid = std::strtol(name.c_str() + prefix.size(), nullptr, 10);
    const bool alive =
        pid > 0 && pid != ::getpid() && (::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM);
    if (!alive) fs::remove_all(e.path(), ec);
  }
}

struct Shard {
  int index = 0, count = 1;
};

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

/// The shared state of a sweep's workers, and its progress line.
class Board {
 public:
  Board(std::string name, int total, int skipped, int jobs, bool tty, bool quiet)
      : name_(std::move(name)),
        total_(total),
        skipped_(skipped),
        jobs_(jobs),
        tty_(tty),
        quiet_(quiet),
        start_(std::chrono::steady_clock::now()) {}

  struct Slot {
    bool busy = false;
    double t = 0, duration = 0;
    std::chrono::steady_clock::time_point start;
  };

  void set_planned(double seconds) { planned_left_ = seconds; }
  void started(int slot, double duration) {
    std::lock_guard lock(mutex_);
    slots_.resize(std::max<std::size_t>(slots_.size(), static_cast<std::size_t>(slot) + 1));
    slots_[slot] = {true, 0, duration, std::chrono::steady_clock::now()};
    planned_left_ -= duration;
  }
  void progress(int slot, double t) {
    std::lock_guard lock(mutex_);
    slots_[slot].t = t;
  }
  void finished(int slot, const std::string& line, double sim, double wall, bool failed) {
    std::lock_guard lock(mutex_);
    slots_[slot].busy = false;
    ++done_;
    failed_ += failed;
    sim_done_ += sim;
    wall_done_ += wall;
    if (!quiet_) {
      if (tty_) std::fputs("\r\033[K", stderr);
      std::fprintf(stderr, "  %s\n", line.c_str());
      print_locked();
    }
  }
  /// The run was another process's (a second sweep into the same folder): not run here.
  void left_to_another(int slot, const std::string& line) {
    std::lock_guard lock(mutex_);
    slots_[slot].busy = false;
    ++others_;
    if (!quiet_) {
      if (tty_) std::fputs("\r\033[K", stderr);
      std::fprintf(stderr, "  %s\n", line.c_str());
    }
  }
  /// The run was stopped by a signal before its end: not kept (a restart makes it again).
  void abandoned(int slot, const std::string& line) {
    std::lock_guard lock(mutex_);
    slots_[slot].busy = false;
    abandoned_.push_back(line);
    if (!quiet_) {
      if (tty_) std::fputs("\r\033[K", stderr);
      std::fprintf(stderr, "  %s: stopped before its end, not kept\n", line.c_str());
    }
  }
  void print() {
    std::lock_guard lock(mutex_);
    if (!quiet_) print_locked();
  }
  int done() const { return done_; }
  const std::vector<std::string>& abandoned() const { return abandoned_; }
  int others() const { return others_; }
  int failed() const { return failed_; }
  bool tty() const { return tty_; }

 private:
  void print_locked() {
    const auto now = std::chrono::steady_clock::now();
    const double elapsed = std::chrono::duration<double>(now - start_).count();
    int running = 0;
    double sim = sim_done_, wall = wall_done_, left = planned_left_;
    for (const Slot& s : slots_) {
      if (!s.busy) continue;
      ++running;
      sim += s.t;
      wall += std::chrono::duration<double>(now - s.start).count();
      left += std::max(0.0, s.duration - s.t);
    }
    const int to_go = total_ - skipped_ - done_ - others_ - running;
    const double rate = sim > 0 ? wall / sim : kNaN;  // wall s per simulated s, per run
    const int lanes = std::max(1, std::min(jobs_, to_go + running));
    const double eta = running + to_go == 0 ? 0 : rate * left / lanes;
    std::fprintf(
        stderr, "%ssweep %s: %d/%d done%s, %d running, %d left; %s elapsed, about %s left%s",
        tty_ ? "\r\033[K" : "", name_.c_str(), done_ + skipped_, total_,
        skipped_ ? (" (" + std::to_string(skipped_) + " before)").c_str() : "", running, to_go,
        duration_text(elapsed).c_str(), duration_text(eta).c_str(), tty_ ? "" : "\n");
    std::fflush(stderr);
  }

  std::mutex mutex_;
  std::string name_;
  int total_, skipped_, jobs_;
  bool tty_, quiet_;
  std::chrono::steady_clock::time_point start_;
  std::vector<Slot> slots_;
  int done_ = 0, failed_ = 0, others_ = 0;
  std::vector<std::string> abandoned_;  // runs a signal stopped
  double sim_done_ = 0, wall_done_ = 0, planned_left_ = 0;
};

std::string run_line(const RunSpec& r, const nlohmann::json& s) {
  char buf[512];
  const auto& sat = s["saturated_flux"];
  std::string what;
  if (s.value("status", "ok") != "ok")
    what = "FAILED: " + s.value("error", std::string("?"));
  else if (s.value("settled", false))
    what = "the flux stopped at t = " +
           shortest(std::round((s["settling_time"].get<double>() - r.t_target) * 1000) / 1000) +
           " s";
  else
    what = "kept going";
  std::snprintf(buf, sizeof buf, "%s theta=%s seed=%llu: q~ = %.4g +- %.2g, %s (%.1f s)",
                r.branch.c_str(), shortest(r.theta).c_str(),
                static_cast<unsigned long long>(r.seed), num(sat, "q_tilde"), num(sat, "error"),
                what.c_str(), num(s, "wall_seconds"));
  return buf;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The subcommands.

SweepCommands::SweepCommands(CLI::App& app) {
  bed_cache_ = default_bed_cache();
  sweep_ = app.add_subcommand(
      "sweep", "Run a plan's sweep over Shields numbers, branches and seeds (Fig. 2-3)");
  sweep_->add_option("plan", plan_, "Plan file (TOML), e.g. assets/plans/reduced.toml")->required();
  sweep_->add_option("--out", out_, "Sweep folder (default: out/sweep/<plan name>/)");
  sweep_->add_option("-j,--jobs", jobs_,
                     "Runs at a time, one per thread (default: hardware threads)");
  sweep_->add_option("--shard", shard_,
                     "i/N: take runs i, i+N, i+2N, ... of the plan (0 <= i < N)");
  sweep_->add_option("--set", sets_,
                     "Override a scene key in every run, after the plan's own (repeatable)");
  sweep_->add_option(
      "--bed-cache", bed_cache_,
      "Folder of settled beds (default: $SALTATION_BED_CACHE or ~/.cache/saltation/beds)");
  sweep_->add_flag("--no-bed-cache", no_bed_cache_, "Settle every bed anew");
  sweep_->add_flag("--list", list_,
                   "List the runs (and which are finished) and the planned time; run nothing");
  sweep_->add_option(
      "--speed", speed_,
      "For --list: wall seconds per simulated second of one run (default 8, the 500-grain scene)");
  sweep_->add_flag("--no-merge", no_merge_,
                   "Do not merge and draw the figures when the whole plan is finished");
  sweep_->add_flag("-q,--quiet", quiet_, "Print only errors");

  merge_ = app.add_subcommand(
      "merge", "Gather the finished runs of sweep folders into results.csv and draw the figures");
  merge_->add_option("dirs", dirs_, "Sweep folders (the same run found twice counts once)")
      ->required();
  merge_->add_option("--out", merge_out_,
                     "Folder of results.csv and figures/ (default: the first sweep folder)");
  merge_->add_flag("--no-figures", no_figures_, "Only write results.csv");
  merge_->add_flag("--no-png", no_png_, "Figures: the CSVs and fits only, no PNGs");
  merge_->add_flag("-q,--quiet", quiet_, "Print only errors");

  figures_ = app.add_subcommand(
      "figures", "Draw Fig. 2, 3a, 3b, 3c (PNG + CSV) and the fits from DIR/results.csv");
  figures_->add_option("dir", figures_dir_, "Folder with results.csv (a merged sweep)")->required();
  figures_->add_option("--out", figures_out_, "Folder of the figures (default: DIR/figures)");
  figures_->add_flag("--force", force_,
                     "Write into a folder that holds committed files (default: refuse)");
  figures_->add_flag("--no-png", no_png_, "The CSVs and fits only, no PNGs");
  figures_->add_flag("-q,--quiet", quiet_, "Print only errors");
}

int SweepCommands::execute() const {
  if (sweep_->parsed()) return sweep();
  if (merge_->parsed()) return merge();
  if (figures_->parsed()) return figures();
  return -1;
}

int SweepCommands::figures() const {
  FigureOptions o = figure_options(figures_dir_);
  o.png = !no_png_;
  o.quiet = quiet_;
  o.out = figures_out_.empty() ? (fs::path(figures_dir_) / "figures").string() : figures_out_;
  // A redraw from the committed results (whose run folders are not committed) would replace the
  // committed figures with fewer rows: only when asked.
  if (!force_ && holds_committed_files(o.out)) {
    std::fprintf(stderr,
                 "saltation figures: %s holds committed files; draw elsewhere with --out OUT, or "
                 "replace them with --force\n",
                 o.out.c_str());
    return kExitBadInput;
  }
  return make_figures(figures_dir_, o);
}

int SweepCommands::merge() const {
  const std::string out = merge_out_.empty() ? dirs_.front() : merge_out_;
  // Nothing to merge is a mistake (a typo in a folder), not an empty result: no folder is made.
  std::error_code ec;
  if (std::none_of(dirs_.begin(), dirs_.end(), [&](const std::string& d) {
        return fs::is_directory(fs::path(d) / "runs", ec);
      })) {
    std::fprintf(stderr, "saltation merge: no sweep folder among %s (none has a runs/ folder)\n",
                 dirs_.size() == 1 ? dirs_.front().c_str() : "the folders given");
    return kExitBadInput;
  }
  try {
    merge_runs(dirs_, out, quiet_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation merge: %s\n", e.what());
    return exit_status(e);
  }
  if (no_figures_) return 0;
  FigureOptions o = figure_options(out);
  o.png = !no_png_;
  o.quiet = quiet_;
  return make_figures(out, o);
}

int SweepCommands::sweep() const {
  Plan plan;
  std::vector<RunSpec> runs;
  Shard shard;
  if (!parse_shard(shard_, shard)) {
    std::fprintf(stderr,
                 "saltation sweep: --shard: expected i/N with 0 <= i < N <= 1000000 (got %s)\n",
                 shard_.c_str());
    return kExitBadInput;
  }
  try {
    plan = load_plan(plan_);
    runs = expand(plan, sets_);
    // Every run's scene must be good before anything starts.
    for (const RunSpec& r : runs) resolve_model(scene_for(plan, r));
  } catch (const InputError& e) {  // the plan, or a run's scene
    std::fprintf(stderr, "saltation sweep: %s\n", e.what());
    return kExitBadInput;
  }
  const fs::path dir = out_.empty() ? fs::path("out") / "sweep" / plan.name : fs::path(out_);
  const std::string cache = no_bed_cache_ ? "" : bed_cache_;

  // Which runs are this shard's, and which of those are finished.
  std::vector<const RunSpec*> mine, todo;
  double planned = 0;
  int skipped = 0, unfingerprinted = 0;
  const std::string scene_print = fingerprint_hex(plan.scene_text);
  for (const RunSpec& r : runs) {
    if (r.index % shard.count != shard.index) continue;
    mine.push_back(&r);
    const fs::path final_dir = dir / r.rel;
    const RunRecord record = read_record(final_dir);
    if (record.state == RunRecord::kDamaged && !quiet_)
      std::fprintf(stderr, "saltation sweep: %s: %s; it is made again (the folder is set aside)\n",
                   final_dir.c_str(), record.why.c_str());
    if (record.state == RunRecord::kFinished) {
      const auto& info = record.info;
      if (!info->contains("identity") || (*info)["identity"] != r.identity()) {
        std::fprintf(
            stderr,
            "saltation sweep: %s holds a finished run of another plan (its run.json differs); "
            "use another --out, or remove it\n",
            final_dir.c_str());
        return kExitBadInput;
      }
      // The same plan over an edited base scene (a resumed sweep reads the scene anew): its
      // runs would mix with the old ones without a word.
      const std::string made_from = info->value("scene_fingerprint", "");
      if (made_from.empty()) {
        ++unfingerprinted;
      } else if (made_from != scene_print) {
        std::fprintf(stderr,
                     "saltation sweep: %s was made from another text of the base scene %s "
                     "(fingerprint %s, now %s): the scene changed since; restore it, use another "
                     "--out, or remove the run\n",
                     final_dir.c_str(), plan.scene.c_str(), made_from.c_str(), scene_print.c_str());
        return kExitBadInput;
      }
      ++skipped;
    } else {
      todo.push_back(&r);
      planned += r.duration;
    }
  }
  if (unfingerprinted > 0 && !quiet_)
    std::fprintf(stderr,
                 "saltation sweep: warning: %d finished runs in %s carry no fingerprint of the "
                 "base scene they were made from (made before it was recorded); they are reused "
                 "as they are\n",
                 unfingerprinted, dir.c_str());
  if (list_) {
    double total = 0;
    for (const RunSpec* r : mine) {
      const bool done = std::find(todo.begin(), todo.end(), r) == todo.end();
      std::printf("%4d  %-8s %s  %s s\n", r->index, done ? "finished" : "to run", r->rel.c_str(),
                  shortest(r->duration).c_str());
      total += r->duration;
    }
    const int jobs = jobs_ > 0 ? jobs_ : std::max(1u, std::thread::hardware_concurrency());
    std::printf(
        "%zu runs (%d finished), %.6g simulated seconds (%.6g still to run); at %g wall s per "
        "simulated s: "
        "%s on one core, %s on %d\n",
        mine.size(), skipped, total, planned, speed_, duration_text(planned * speed_).c_str(),
        duration_text(planned * speed_ / jobs).c_str(), jobs);
    return 0;
  }

  std::error_code ec;
  fs::create_directories(dir / "runs", ec);
  if (ec) {
    std::fprintf(stderr, "saltation sweep: cannot create %s: %s\n", dir.c_str(),
                 ec.message().c_str());
    return kExitFailure;
  }
  {
    nlohmann::json sj;
    sj["plan"] = fs::absolute(plan.path).lexically_normal().string();
    sj["name"] = plan.name;
    sj["scene"] = fs::absolute(plan.scene).lexically_normal().string();
    sj["runs"] = runs.size();
    sj["branches"] = plan.branches;
    sj["shields"] = plan.shields;
    sj["seeds"] = plan.seeds;
    sj["duration"] = plan.duration;
    sj["sets"] = sets_;
    sj["fig2"] = nlohmann::json::array();
    for (const Fig2Pick& p : plan.fig2)
      sj["fig2"].push_back({{"branch", p.branch}, {"theta", p.theta}, {"seed", p.seed}});
    if (std::isfinite(plan.zoom_min)) sj["zoom"] = {plan.zoom_min, plan.zoom_max};
    write_file_atomically((dir / "sweep.json").string(), sj.dump(2) + "\n");
    std::ifstream in(plan.path);
    std::stringstream text;
    text << in.rdbuf();
    write_file_atomically((dir / "plan.toml").string(), text.str());
  }

  const int jobs = std::max(
      1,
      std::min<int>(
          jobs_ > 0 ? jobs_ : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
          static_cast<int>(todo.size())));
  const bool tty = isatty(STDERR_FILENO) && !quiet_;
  if (!quiet_) {
    std::fprintf(
        stderr,
        "saltation sweep %s: %zu runs in %s%s; %d finished before, %zu to run on %d thread%s\n",
        plan.name.c_str(), mine.size(), dir.c_str(),
        shard.count > 1 ? (" (shard " + shard_ + " of " + std::to_string(runs.size()) + ")").c_str()
                        : "",
        skipped, todo.size(), jobs, jobs == 1 ? "" : "s");
  }
  // Ctrl-C or SIGTERM ends the sweep between steps: finished runs stay, runs under way are
  // stopped and dropped (a restart makes them again); a second one leaves at once.
  term::install_signal_handlers();
  Board board(plan.name, static_cast<int>(mine.size()), skipped, jobs, tty, quiet_);
  board.set_planned(planned);
  std::atomic<bool> warned{false};
  std::atomic<int> errors{0};
  auto run_one = [&](std::size_t k, int slot) {
    if (term::pending_signal() != 0) return;  // no new run once a signal asked the sweep to end
    const RunSpec& r = *todo[k];
    const fs::path final_dir = dir / r.rel;
    const fs::path tmp = final_dir.string() + temporary_suffix();
    board.started(slot, r.duration);
    try {
      const RunClaim claim(final_dir);
      if (!claim.held() || read_record(final_dir).state == RunRecord::kFinished) {
        board.left_to_another(slot, r.rel + ": made by another sweep into this folder");
        return;
      }
      remove_stale(final_dir);
      fs::remove_all(tmp);
      fs::create_directories(tmp);
      const Scene scene = scene_for(plan, r);
      std::unique_ptr<Run> run;
      {
        BedLock lock(cache, scene);
        RunOptions opt;
        opt.bed_cache = cache;
        run = std::make_unique<Run>(scene, opt);
      }
      if (!quiet_ && !run->warnings().empty() && !warned.exchange(true))
        for (const auto& w : run->warnings())
          std::fprintf(stderr, "saltation sweep: warning: %s\n", w.c_str());
      run->stop_when([] { return term::pending_signal() != 0; });
      const nlohmann::json summary =
          run->execute(tmp.string(), {}, [&](const Progress& p) { board.progress(slot, p.t); });
      if (run->interrupted()) {  // half a run is no finished run
        fs::remove_all(tmp);
        board.abandoned(slot, r.rel);
        return;
      }
      // What the run was, and its state when the target theta was reached.
      nlohmann::json info = {{"identity", r.identity()},
                             {"branch", r.branch},
                             {"theta", r.theta},
                             {"seed", r.seed},
                             {"index", r.index},
                             {"t_target", r.t_target},
                             {"plan", plan.name},
                             {"scene", fs::absolute(plan.scene).lexically_normal().string()},
                             {"scene_fingerprint", scene_print},
                             {"pid", ::getpid()}};
      for (const Sample& s : run->recorder().samples())
        if (s.t + 0.5 * run->model().dt >= r.t_target) {
          info["q_tilde_at_target"] = s.q_tilde;
          info["airborne_at_target"] = s.airborne;
          break;
        }
      // How much of the stationary window the flux flowed: lift keeps a grain or two hopping
      // on a bed at rest (never "stopped"), perturbations make short bursts; neither is
      // saltation.
      int window = 0, flowing = 0;
      for (const Sample& s : run->recorder().samples())
        if (s.t + 0.5 * run->model().dt >= run->recorder().window_start()) {
          ++window;
          flowing += std::abs(s.q_tilde) >= run->model().measure.stop_flux;
        }
      info["flowing_fraction"] = window > 0 ? static_cast<double>(flowing) / window : kNaN;
      // The lifetime at the target and the live flux, so that run.json and summary.json alone
      // are a finished run (the time series need not be kept to merge it).
      info["lifetime"] = lifetime_json(
          run_lifetime(run->recorder().samples(), r.t_target, run->model().measure.stop_flux));
      write_file_atomically((tmp / "run.json").string(), info.dump(2) + "\n");
      // What is in the way is no finished run (this process holds the claim, and found none):
      // a damaged one, set aside rather than deleted.
      if (std::error_code in_the_way; fs::exists(final_dir, in_the_way)) {
        const fs::path aside = set_aside(final_dir);
        if (!quiet_)
          std::fprintf(stderr, "saltation sweep: %s set aside as %s\n", final_dir.c_str(),
                       aside.filename().c_str());
      }
      std::error_code rename_error;
      fs::rename(tmp, final_dir, rename_error);
      if (rename_error)
        throw std::runtime_error("cannot move the finished run into " + final_dir.string() + ": " +
                                 rename_error.message());
      board.finished(slot, run_line(r, summary), summary.value("t_end", 0.0),
                     summary.value("wall_seconds", 0.0), run->failed());
    } catch (const std::exception& e) {
      ++errors;
      std::error_code ignore;
      fs::remove_all(tmp, ignore);
      board.finished(slot, r.rel + ": " + e.what(), 0, 0, true);
    }
  };
  // The board is printed every second on a terminal, else every minute, while the runs go on.
  const auto every = tty ? std::chrono::seconds(1) : std::chrono::seconds(60);
  run_jobs(todo.size(), jobs, run_one, Ticker{every, [&] { board.print(); }});
  if (tty) std::fputc('\n', stderr);
  if (const int signal = term::pending_signal()) {
    // Said even with --quiet: what the folder holds now, and how to go on.
    int finished = 0;
    for (const RunSpec* r : mine)
      finished += read_record(dir / r->rel).state == RunRecord::kFinished;
    std::fprintf(stderr,
                 "saltation sweep %s: %s: kept %d finished run%s of %zu in %s; %zu stopped under "
                 "way and dropped%s; the same command resumes\n",
                 plan.name.c_str(), term::signal_name(signal).c_str(), finished,
                 finished == 1 ? "" : "s", mine.size(), dir.c_str(), board.abandoned().size(),
                 board.abandoned().empty() ? "" : (" (" + join(board.abandoned()) + ")").c_str());
    return 128 + signal;
  }
  // The runs are over: from here (merge, figures, all written atomically) a signal ends the
  // process as it would have without the handlers.
  for (const int s : {SIGINT, SIGTERM}) std::signal(s, SIG_DFL);
  if (!quiet_)
    std::fprintf(stderr, "saltation sweep %s: ran %d run%s (%d failed), %d finished before%s\n",
                 plan.name.c_str(), board.done(), board.done() == 1 ? "" : "s", board.failed(),
                 skipped,
                 board.others() > 0
                     ? (", " + std::to_string(board.others()) + " made by another sweep").c_str()
                     : "");

  // The whole plan finished (not just this shard's part): merge and draw.
  int finished = 0;
  for (const RunSpec& r : runs) finished += fs::exists(dir / r.rel / "summary.json");
  if (finished == static_cast<int>(runs.size()) && !no_merge_) {
    try {
      merge_runs({dir.string()}, dir.string(), quiet_);
      FigureOptions o = figure_options(dir.string());
      o.quiet = quiet_;
      make_figures(dir.string(), o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "saltation sweep: merge: %s\n", e.what());
    }
  } else if (!quiet_ && finished < static_cast<int>(runs.size())) {
    std::fprintf(
        stderr,
        "saltation sweep: %d of %zu runs of the plan are finished in %s; merge the shards with "
        "`saltation merge DIR...`\n",
        finished, runs.size(), dir.c_str());
  }
  if (errors > 0) return kExitFailure;
  return board.failed() > 0 ? kExitNumerical : kExitOk;
}

}  // namespace saltation::sweep
