#include "app/sweep/compare.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "app/plot/plot.h"
#include "app/sweep/compare_panels.h"
#include "core/errors.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

using plot::Figure;
using plot::Marker;
using plot::Panel;
using plot::Series;

namespace {

const char* const kVerdictRule =
    "n = q0 / sigma(q0), both from the fit of q~ = q~0 + A (theta - theta_c) theta^(1/2) to the "
    "sustained points; n >= 2: \"q~0 > 0 at n σ\" (a jump by this fit); |n| < 2: \"q~0 "
    "consistent with 0 (no jump resolved by this fit)\"; n <= -2: \"q~0 < 0 at |n| σ\" (the law "
    "does not describe the points). q~0 and theta_c are strongly correlated when the data lie "
    "above "
    "theta_c only: read the verdict with the thresholds taken off the runs.";

// Keys of summary.json "parameters" that change from run to run of one sweep: never a label.
const std::set<std::string> kPerRun = {"theta", "theta_final", "u_star", "seed"};

std::string text(const nlohmann::json& v) {
  if (v.is_string()) return v.get<std::string>();
  if (v.is_number()) return format("%.4g", v.get<double>());
  return v.dump();
}

// 1e4, 2.5e5: how the scenes write a stiffness ("%g" would give 10000 next to 1e+05).
std::string scientific(double v) {
  if (!(std::abs(v) >= 1e4) || !std::isfinite(v)) return format("%.4g", v);
  const int e = static_cast<int>(std::floor(std::log10(std::abs(v))));
  return format("%.4g", v / std::pow(10.0, e)) + "e" + std::to_string(e);
}

double number(const nlohmann::json& p, const char* key) {
  const auto it = p.find(key);
  return it != p.end() && it->is_number() ? it->get<double>() : kNaN;
}

// What a folder's runs were, in the words of a legend. The inputs a sweep varies come first;
// quantities derived from them (k, gamma, t_c, the wall restitution, ...) follow a change of
// k_hat or the restitution, so they name a folder only when no input differs.
struct LabelKey {
  std::string key;
  std::function<std::string(const nlohmann::json&)> format;  // "" when the run does not say
};

const std::vector<LabelKey>& primary_keys() {
  auto in_d = [](const char* key, const char* word) {
    return [key, word](const nlohmann::json& p) {
      const double v = number(p, key) / number(p, "d_mean");
      return std::isfinite(v) ? std::string(word) + " " + format("%.4g", v) + " D" : std::string();
    };
  };
  auto plain = [](const char* key, std::string before, std::string after) {
    return [key, before, after](const nlohmann::json& p) {
      const auto it = p.find(key);
      return it == p.end() ? std::string() : before + text(*it) + after;
    };
  };
  static const std::vector<LabelKey> kKeys = {
      {"width", in_d("width", "width")},
      {"height", in_d("height", "height")},
      {"N", plain("N", "", " grains")},
      {"d_mean",
       [](const nlohmann::json& p) {
         const double d = number(p, "d_mean");
         return std::isfinite(d) ? "D " + format("%.4g", d * 1e6) + " µm" : std::string();
       }},
      {"restitution",
       [](const nlohmann::json& p) {
         const double e = number(p, "restitution");
         return std::isfinite(e) ? "restitution " + format("%.3g", e) : std::string();
       }},
      {"k_hat",
       [](const nlohmann::json& p) {
         const double k = number(p, "k_hat");
         return std::isfinite(k) ? "k_hat " + scientific(k) : std::string();
       }},
      {"damping", plain("damping", "damping ", "")},
      {"contact_mass", plain("contact_mass", "contact mass ", "")},
      {"floor", plain("floor", "", " floor")},
      {"dt_over_t_c", plain("dt_over_t_c", "dt ", " t_c")},
  };
  return kKeys;
}

std::string folder_name(const std::string& dir) {
  fs::path p = fs::path(dir).lexically_normal();
  if (p.filename().empty()) p = p.parent_path();  // "a/b/" normalizes to "a/b/"
  std::string name = p.filename().string();
  if (name.empty() || name == "." || name == "..") {
    std::error_code ec;
    name = fs::weakly_canonical(fs::absolute(dir), ec).filename().string();
  }
  return name.empty() ? dir : name;
}

// A CSV cell: quoted when it holds a comma, a quote or a line break (labels join with ", ").
std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

// A folder's saturated flux against the first folder's at each theta where both have sustained
// runs: the difference, its error (the two errors in quadrature) and the difference in units of
// it. The invariance check of the paper (same theta and Re, another grain size) and the
// one-at-a-time sensitivity sweeps read this.
struct Versus {
  double theta, ratio, difference, error, sigmas;
};

std::vector<Versus> against(const Folder& f, const Folder& first) {
  std::vector<Versus> out;
  for (const Cell& c : f.cells) {
    if (c.sustained == 0) continue;
    for (const Cell& b : first.cells) {
      if (b.theta != c.theta || b.sustained == 0) continue;
      const double e = std::hypot(c.q_err, b.q_err), d = c.q_mean - b.q_mean;
      out.push_back({c.theta, c.q_mean / b.q_mean, d, e, e > 0 ? d / e : kNaN});
    }
  }
  return out;
}

nlohmann::json value_json(const FitResult& f, Eigen::Index k) {
  if (f.p.size() <= k) return {{"value", nullptr}, {"uncertainty", nullptr}};
  return {{"value", f.p(k)}, {"uncertainty", f.sigma.size() > k ? f.sigma(k) : kNaN}};
}

// Parameter k of a fit and its uncertainty as two CSV cells (empty when there is no fit).
std::string value_cells(const FitResult& f, Eigen::Index k) {
  if (f.p.size() <= k) return ",";
  return shortest(f.p(k)) + "," + shortest(f.sigma.size() > k ? f.sigma(k) : kNaN);
}

double chi2_per_dof(const FitResult& f) {
  return f.p.size() > 0 && f.dof > 0 ? f.chi2 / f.dof : kNaN;
}

int bad_input(const std::string& message) {
  std::fprintf(stderr, "saltation compare: %s\n", message.c_str());
  return kExitBadInput;
}

}  // namespace

std::string jump_verdict(double q0, double sigma) {
  if (!std::isfinite(q0)) return "no fit";
  if (!std::isfinite(sigma) || !(sigma > 0))
    return "q~0 = " + format("%.3g", q0) + " without an uncertainty (no scatter about the fit)";
  const double n = q0 / sigma;
  if (n >= kJumpSigmas) return "q~0 > 0 at " + format("%.1f", n) + " σ";
  if (n <= -kJumpSigmas)
    return "q~0 < 0 at " + format("%.1f", -n) + " σ (the flux law does not describe these points)";
  return "q~0 consistent with 0 (no jump resolved by this fit)";
}

std::vector<std::string> default_labels(const std::vector<nlohmann::json>& parameters,
                                        const std::vector<std::string>& names) {
  const std::size_t n = names.size();
  std::vector<std::size_t> with;  // folders that have parameters
  for (std::size_t i = 0; i < n; ++i)
    if (i < parameters.size() && parameters[i].is_object()) with.push_back(i);
  std::vector<std::vector<std::string>> parts(n);
  // The values of one key in every folder that has parameters; true when they are all there and
  // not all alike.
  auto differs = [&](const std::function<std::string(const nlohmann::json&)>& format,
                     std::vector<std::string>& values) {
    values.clear();
    for (std::size_t i : with) {
      values.push_back(format(parameters[i]));
      if (values.back().empty()) return false;
    }
    return std::any_of(values.begin(), values.end(),
                       [&](const std::string& v) { return v != values.front(); });
  };
  // Sweeps that each vary one thing from a common baseline name only what they changed; the
  // baseline (which shares every value with the majority) is named by all of them.
  std::vector<std::vector<std::string>> all(n);
  auto add = [&](const std::vector<std::string>& values) {
    std::map<std::string, std::size_t> count;
    for (const std::string& v : values) ++count[v];
    std::string mode;
    for (const auto& [v, c] : count)
      if (2 * c > values.size()) mode = v;
    for (std::size_t j = 0; j < with.size(); ++j) {
      all[with[j]].push_back(values[j]);
      if (values[j] != mode) parts[with[j]].push_back(values[j]);
    }
  };
  if (with.size() >= 2) {
    std::vector<std::string> values;
    bool any = false;
    for (const LabelKey& k : primary_keys()) {
      if (!differs(k.format, values)) continue;
      any = true;
      add(values);
    }
    if (!any) {
      // No input differs: name the folders by the first few other keys that do.
      std::set<std::string> skip = kPerRun;
      for (const LabelKey& k : primary_keys()) skip.insert(k.key);
      int used = 0;
      for (const auto& [key, value] : parameters[with.front()].items()) {
        if (skip.count(key) || used == 3) continue;
        const std::string name = key;
        if (!differs(
                [&name](const nlohmann::json& p) {
                  const auto it = p.find(name);
                  return it == p.end() ? std::string() : name + " " + text(*it);
                },
                values))
          continue;
        ++used;
        add(values);
      }
    }
  }
  for (std::size_t i = 0; i < n; ++i)
    if (parts[i].empty()) parts[i] = all[i];
  std::vector<std::string> labels(n);
  for (std::size_t i = 0; i < n; ++i)
    labels[i] = parts[i].empty() ? names[i] : join(parts[i], ", ");
  // A legend whose entries repeat says nothing: add the folder's name to those.
  std::map<std::string, int> count;
  for (const std::string& l : labels) ++count[l];
  for (std::size_t i = 0; i < n; ++i)
    if (count[labels[i]] > 1 && labels[i] != names[i]) labels[i] += " (" + names[i] + ")";
  return labels;
}

namespace {

// Reads DIR/results.csv into `f` (the cells of `branch`) and the branches the folder has; "" or
// what is wrong with the folder.
std::string read_folder(const std::string& dir, const std::string& branch, Folder& f,
                        std::vector<std::string>& branches) {
  f.dir = dir;
  f.name = folder_name(dir);
  const fs::path csv = fs::path(dir) / "results.csv";
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return dir + ": no such folder";
  if (!fs::is_regular_file(csv, ec))
    return dir + ": no results.csv (a merged sweep folder has one: saltation merge " + dir + ")";
  std::vector<ResultRow> rows;
  try {
    rows = read_results(csv.string());
  } catch (const std::exception& e) {
    return e.what();
  }
  if (rows.empty()) return csv.string() + ": no runs";
  for (const ResultRow& r : rows) {
    if (std::find(branches.begin(), branches.end(), r.branch) == branches.end())
      branches.push_back(r.branch);
    if (r.branch != branch) continue;
    ++f.runs;
    if (f.first_run.empty()) f.first_run = r.run;
    if (std::isnan(f.width) && r.width > 0) f.width = r.width;
    f.builds.insert(r.commit.empty() ? "unrecorded" : r.commit + " " + r.build_type);
  }
  for (const Cell& c : aggregate(rows))
    if (c.branch == branch) f.cells.push_back(c);
  return "";
}

// Labels: the user's, else what differs between the folders' first runs.
void label_folders(std::vector<Folder>& folders, const CompareOptions& o) {
  std::vector<nlohmann::json> parameters;
  std::vector<std::string> names;
  for (Folder& f : folders) {
    const fs::path summary = fs::path(f.dir) / f.first_run / "summary.json";
    std::ifstream in(summary);
    if (in) {
      try {
        nlohmann::json j;
        in >> j;
        if (j.contains("parameters") && j["parameters"].is_object()) f.parameters = j["parameters"];
      } catch (const std::exception& e) {
        if (!o.quiet)
          std::fprintf(stderr, "saltation compare: %s: %s (labelled by its folder's name)\n",
                       summary.c_str(), e.what());
      }
    }
    parameters.push_back(f.parameters);
    names.push_back(f.name);
  }
  const std::vector<std::string> labels = default_labels(parameters, names);
  for (std::size_t i = 0; i < folders.size(); ++i) {
    Folder& f = folders[i];
    if (i < o.labels.size()) {
      f.label = o.labels[i];
      f.label_source = "--label";
    } else {
      f.label = labels[i];
      f.label_source = labels[i] == f.name ? "folder name" : "parameters";
    }
  }
}

// Fits, thresholds, verdicts: the functions behind `saltation figures`.
void fit_folder(Folder& f, const std::string& branch) {
  f.fit = fit_branch_flux(f.cells, branch, &f.points);
  f.thr = thresholds(f.cells, branch);
  f.jump = jump_at_onset(f.cells, branch);
  f.live = live_onset(live_points(f.cells, branch));
  for (const Cell& c : f.cells)
    if (c.theta == f.thr.lowest_sustained) f.onset_q = c.q_mean, f.onset_q_err = c.q_err;
  if (f.fit.ok) {
    const double s = f.fit.sigma.size() > 0 ? f.fit.sigma(0) : kNaN;
    f.sigmas = s > 0 ? f.fit.p(0) / s : kNaN;
    f.verdict = jump_verdict(f.fit.p(0), s);
  } else {
    f.verdict = "no fit: " + f.fit.message;
    // Said even with --quiet: a row without a fit is easy to miss in a table.
    std::fprintf(stderr, "saltation compare: %s (%s): no fit of the %s branch: %s\n",
                 f.label.c_str(), f.dir.c_str(), branch.c_str(), f.fit.message.c_str());
  }
}

// The finite-size test: the flux where saltation stops, box by box (folders of one width
// each; with one width there is nothing to test).
std::vector<BoxOnset> box_onsets(const std::vector<Folder>& folders) {
  std::vector<BoxOnset> boxes;
  std::set<double> box_widths;
  for (const Folder& f : folders)
    if (f.live.verdict == OnsetVerdict::kMeasured && std::isfinite(f.width) &&
        box_widths.insert(f.width).second)
      boxes.push_back({f.width, f.live.q_stop, f.live.q_stop_error, f.live.grid_spread});
  return boxes;
}

// Per folder and theta: the cells, against the first folder, the live flux and the lifetimes.
void write_compare_csv(const fs::path& path, const std::vector<Folder>& folders,
                       const std::string& branch) {
  std::ofstream csv(path);
  csv << "label,folder,branch,theta,runs,sustained,q_tilde_mean,q_tilde_error,"
         "ratio_to_first,difference_to_first,difference_error,difference_sigmas,width,"
         "live_q_tilde,live_error,live_runs,live_seconds,airborne,lifetime_runs,deaths,"
         "exposure,tau,tau_lo,tau_hi,km_median\n";
  for (const Folder& f : folders) {
    const std::vector<Versus> vs = against(f, folders.front());
    for (const Cell& c : f.cells) {
      Versus v{c.theta, kNaN, kNaN, kNaN, kNaN};
      for (const Versus& x : vs)
        if (x.theta == c.theta) v = x;
      csv << csv_cell(f.label) << ',' << csv_cell(f.dir) << ',' << branch << ','
          << shortest(c.theta) << ',' << c.runs << ',' << c.sustained << ',' << shortest(c.q_mean)
          << ',' << shortest(c.q_err) << ',' << shortest(v.ratio) << ',' << shortest(v.difference)
          << ',' << shortest(v.error) << ',' << shortest(v.sigmas) << ',' << shortest(f.width)
          << ',' << shortest(c.live.mean) << ',' << shortest(c.live.error) << ',' << c.live.runs
          << ',' << shortest(c.live.seconds) << ',' << shortest(c.live.airborne) << ','
          << c.lifetimes.runs << ',' << c.lifetimes.deaths << ',' << shortest(c.lifetimes.exposure)
          << ',' << shortest(c.lifetimes.tau) << ',' << shortest(c.lifetimes.tau_lo) << ','
          << shortest(c.lifetimes.tau_hi) << ',' << shortest(c.lifetimes.km_median) << '\n';
    }
  }
}

// Per folder: the fit, the thresholds, the verdicts.
void write_compare_fits_csv(const fs::path& path, const std::vector<Folder>& folders,
                            const std::string& branch) {
  std::ofstream csv(path);
  csv << "label,folder,branch,runs,points,ok,theta_c,theta_c_error,q0,q0_error,A,A_error,"
         "chi2_per_dof,dof,highest_theta_stopped,lowest_theta_sustained,q0_sigmas,verdict,"
         "message,lowest_theta_all_sustained,q_tilde_at_onset,q_tilde_at_onset_error,"
         "highest_theta_all_stopped,jump_q0,jump_q0_error,jump_verdict\n";
  for (const Folder& f : folders)
    csv << csv_cell(f.label) << ',' << csv_cell(f.dir) << ',' << branch << ',' << f.runs << ','
        << f.points << ',' << (f.fit.ok ? "true" : "false") << ',' << value_cells(f.fit, 2) << ','
        << value_cells(f.fit, 0) << ',' << value_cells(f.fit, 1) << ','
        << shortest(chi2_per_dof(f.fit)) << ',' << (f.fit.p.size() > 0 ? f.fit.dof : 0) << ','
        << shortest(f.thr.highest_stopped) << ',' << shortest(f.thr.lowest_sustained) << ','
        << shortest(f.sigmas) << ',' << csv_cell(f.verdict) << ',' << csv_cell(f.fit.message) << ','
        << shortest(f.thr.lowest_all_sustained) << ',' << shortest(f.onset_q) << ','
        << shortest(f.onset_q_err) << ',' << shortest(f.thr.highest_all_stopped) << ','
        << shortest(f.jump.ok ? f.jump.lo.p(0) : kNaN) << ','
        << shortest(f.jump.ok ? f.jump.lo.sigma(0) : kNaN) << ','
        << csv_cell(jump_at_onset_verdict(f.jump)) << '\n';
}

nlohmann::json folder_json(const Folder& f, const Folder& first) {
  nlohmann::json e;
  e["label"] = f.label;
  e["label_from"] = f.label_source;
  e["folder"] = f.dir;
  e["runs"] = f.runs;
  e["points"] = f.points;
  nlohmann::json fit;
  fit["ok"] = f.fit.ok;
  if (!f.fit.message.empty()) fit["message"] = f.fit.message;
  fit["theta_c"] = value_json(f.fit, 2);
  fit["q0"] = value_json(f.fit, 0);
  fit["A"] = value_json(f.fit, 1);
  fit["chi2"] = f.fit.p.size() > 0 ? f.fit.chi2 : kNaN;
  fit["dof"] = f.fit.p.size() > 0 ? f.fit.dof : 0;
  fit["chi2_per_dof"] = chi2_per_dof(f.fit);
  e["fit"] = fit;
  e["thresholds"] = {
      {"highest_theta_with_a_stopped_run", f.thr.highest_stopped},
      {"lowest_theta_with_a_sustained_run", f.thr.lowest_sustained},
      {"lowest_theta_from_which_all_runs_were_sustained", f.thr.lowest_all_sustained}};
  e["onset"] = {
      {"theta", f.thr.lowest_sustained},
      {"q_tilde", f.onset_q},
      {"error", f.onset_q_err},
      {"meaning", "mean q~ of the sustained seeds at the lowest theta with a sustained run"}};
  if (&f != &first) {
    // The flux against the first folder's, theta by theta, and in one number: chi2 of the
    // differences over the common theta (about 1 per theta when the two agree).
    nlohmann::json list = nlohmann::json::array();
    double chi2 = 0;
    int n = 0;
    for (const Versus& v : against(f, first)) {
      list.push_back({{"theta", v.theta},
                      {"ratio", v.ratio},
                      {"difference", v.difference},
                      {"error", v.error},
                      {"sigmas", v.sigmas}});
      if (std::isfinite(v.sigmas)) chi2 += v.sigmas * v.sigmas, ++n;
    }
    e["against_first"] = {{"folder", first.dir},
                          {"thetas", list},
                          {"chi2", chi2},
                          {"n", n},
                          {"chi2_per_theta", n > 0 ? chi2 / n : kNaN}};
  }
  e["jump_at_onset"] = jump_json(f.jump);
  e["width"] = f.width;
  e["builds"] = f.builds;
  e["live_onset"] = live_onset_json(f.live);
  nlohmann::json life = nlohmann::json::array();
  for (const Cell& c : f.cells) {
    if (c.lifetimes.runs == 0) continue;
    const Survival& sv = c.lifetimes;
    life.push_back(
        {{"theta", c.theta},
         {"runs", sv.runs},
         {"deaths", sv.deaths},
         {"exposure", sv.exposure},
         {"tau", std::isinf(sv.tau) ? nlohmann::json("inf") : nlohmann::json(sv.tau)},
         {"tau_95",
          {sv.tau_lo, std::isinf(sv.tau_hi) ? nlohmann::json("inf") : nlohmann::json(sv.tau_hi)}},
         {"km_median", sv.km_median},
         {"longest", sv.longest},
         {"live_q_tilde", c.live.mean},
         {"live_error", c.live.error},
         {"live_runs", c.live.runs},
         {"airborne", c.live.airborne}});
  }
  e["lifetimes"] = life;
  e["q0_sigmas"] = f.sigmas;
  e["jump"] =
      std::isfinite(f.sigmas) ? nlohmann::json(f.sigmas >= kJumpSigmas) : nlohmann::json(nullptr);
  e["verdict"] = f.verdict;
  e["first_run"] = f.first_run;
  e["parameters"] = f.parameters;
  return e;
}

void write_compare_json(const fs::path& path, const std::vector<Folder>& folders,
                        const std::string& branch, const FiniteSizeOnset& finite) {
  nlohmann::json j;
  j["branch"] = branch;
  j["verdict_rule"] = kVerdictRule;
  j["jump_sigmas"] = kJumpSigmas;
  j["uncertainties"] = "1 sigma from the covariance (J^T W J)^-1 scaled by chi2/dof";
  j["finite_size"] = finite_size_json(finite);
  j["folders"] = nlohmann::json::array();
  for (const Folder& f : folders) j["folders"].push_back(folder_json(f, folders.front()));
  std::ofstream(path) << j.dump(2) << '\n';
}

// compare.png (the flux, and its onset region) and lifetimes.png (the live flux, the lifetimes).
void draw_compare(const fs::path& out, const std::vector<Folder>& folders,
                  const CompareOptions& o) {
  Figure fig;
  fig.width = 1400;  // room for the labels in the legend and the caption
  fig.panels.push_back(compare_panel(folders, o.branch));
  if (auto onset = onset_panel(folders, o.branch)) fig.panels.push_back(std::move(*onset));
  // Room for the caption lines under the panels (all panels are one height).
  std::size_t notes = 0;
  for (const Panel& p : fig.panels) notes = std::max(notes, p.notes.size());
  fig.panel_height += 25 * static_cast<int>(notes);
  const std::string err = plot::write_png(fig, (out / "compare.png").string());
  if (!err.empty() && !o.quiet)
    std::fprintf(stderr, "saltation compare: compare.png: %s\n", err.c_str());
  Figure life;
  life.width = 1400;
  if (auto p = live_panel(folders)) life.panels.push_back(std::move(*p));
  if (auto p = lifetime_panel(folders)) life.panels.push_back(std::move(*p));
  if (!life.panels.empty()) {
    life.panel_height += 50;
    const std::string e = plot::write_png(life, (out / "lifetimes.png").string());
    if (!e.empty() && !o.quiet)
      std::fprintf(stderr, "saltation compare: lifetimes.png: %s\n", e.c_str());
  }
}

void print_summary(const std::vector<Folder>& folders, std::size_t boxes,
                   const FiniteSizeOnset& finite, const fs::path& out) {
  for (const Folder& f : folders) {
    if (!f.fit.ok) continue;
    std::fprintf(stderr, "saltation compare: %s: theta_c = %s, q~0 = %s; %s\n", f.label.c_str(),
                 format_plus_minus(f.fit.p(2), f.fit.sigma(2)).c_str(),
                 format_plus_minus(f.fit.p(0), f.fit.sigma(0)).c_str(), f.verdict.c_str());
  }
  for (const Folder& f : folders)
    if (f.live.verdict != OnsetVerdict::kCannotTell ||
        f.live.message != "no theta with a live flux")
      std::fprintf(stderr, "saltation compare: %s: %s\n", f.label.c_str(),
                   live_onset_verdict(f.live).c_str());
  if (boxes >= 2)
    std::fprintf(stderr, "saltation compare: finite size: %s\n",
                 finite_size_verdict(finite).c_str());
  std::fprintf(stderr, "saltation compare: %zu folders -> %s/\n", folders.size(), out.c_str());
}

}  // namespace

int compare_sweeps(const CompareOptions& o) {
  if (o.dirs.empty()) return bad_input("no folders to compare");
  if (o.labels.size() > o.dirs.size())
    return bad_input(std::to_string(o.labels.size()) + " labels for " +
                     std::to_string(o.dirs.size()) + " folders (one --label per folder, in order)");
  // Read and check everything before OUT appears.
  std::vector<Folder> folders(o.dirs.size());
  std::set<std::string> all_branches;
  std::vector<std::vector<std::string>> branches_of(o.dirs.size());
  for (std::size_t i = 0; i < o.dirs.size(); ++i) {
    const std::string error = read_folder(o.dirs[i], o.branch, folders[i], branches_of[i]);
    if (!error.empty()) return bad_input(error);
    all_branches.insert(branches_of[i].begin(), branches_of[i].end());
  }
  if (!all_branches.count(o.branch))
    return bad_input(
        "unknown branch " + o.branch + " (the folders have " +
        join(std::vector<std::string>(all_branches.begin(), all_branches.end()), ", ") + ")");
  for (std::size_t i = 0; i < folders.size(); ++i)
    if (folders[i].runs == 0)
      return bad_input((fs::path(folders[i].dir) / "results.csv").string() +
                       ": no runs of branch " + o.branch + " (it has " +
                       join(branches_of[i], ", ") + ")");

  label_folders(folders, o);
  for (Folder& f : folders) fit_folder(f, o.branch);
  const std::vector<BoxOnset> boxes = box_onsets(folders);
  const FiniteSizeOnset finite = finite_size_onset(boxes);

  const fs::path out = o.out.empty() ? fs::path("out/compare") : fs::path(o.out);
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) return bad_input("cannot create output folder " + out.string() + ": " + ec.message());
  write_compare_csv(out / "compare.csv", folders, o.branch);
  write_compare_fits_csv(out / "compare_fits.csv", folders, o.branch);
  write_compare_json(out / "compare.json", folders, o.branch, finite);
  if (o.png) draw_compare(out, folders, o);
  if (!o.quiet) print_summary(folders, boxes.size(), finite, out);
  return 0;
}

CompareCommand::CompareCommand(CLI::App& app) {
  command_ = app.add_subcommand(
      "compare", "Sweeps side by side: q~ against theta per folder, the fits and the jump q~0");
  command_->add_option("dirs", options_.dirs, "Merged sweep folders (each with results.csv)")
      ->required();
  command_->add_option("--out", options_.out, "Output folder (default: out/compare/)");
  // One value per --label, so a label never swallows the folders after it.
  command_
      ->add_option("--label", options_.labels,
                   "Legend entry of a folder, in the order of the folders (repeatable; default: "
                   "the parameters that differ between them, else the folder's name)")
      ->allow_extra_args(false);
  command_->add_option("--branch", options_.branch, "Branch to compare (default: trigger)");
  command_->add_flag("--no-png", no_png_, "The CSVs and the JSON only, no PNG");
  command_->add_flag("-q,--quiet", options_.quiet, "Print only errors");
}

int CompareCommand::execute() const {
  if (!command_->parsed()) return -1;
  CompareOptions o = options_;
  o.png = !no_png_;
  return compare_sweeps(o);
}

}  // namespace saltation::sweep
