#include "app/sweep/plan.h"

#include <toml++/toml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "app/sweep/run_list.h"
#include "core/scene.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

namespace {

// The values of a plan's keys, checked: a bad one is a PlanError that names file:line: key.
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

}  // namespace saltation::sweep
