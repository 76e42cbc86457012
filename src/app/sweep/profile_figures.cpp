#include "app/sweep/profile_figures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "app/plot/plot.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

using plot::Figure;
using plot::Marker;
using plot::Panel;
using plot::Series;

namespace {

// One run's profiles.csv, as written (heights above that run's mean bed height).
struct RunProfile {
  std::vector<double> h, u, u_log, conc, mom;  // h: m above the bed
  double bin = kNaN;                           // m, spacing of its bins
};

// Reads profiles.csv; "" or what is wrong with it.
std::string read_run_profile(const fs::path& path, RunProfile& p) {
  std::ifstream in(path);
  if (!in) return "cannot read " + path.string();
  std::string line;
  if (!std::getline(in, line)) return path.string() + ": empty";
  const std::vector<std::string> header = split_csv_line(line);
  auto column = [&](const char* name) {
    return static_cast<long>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const long n_cols = static_cast<long>(header.size());
  const long ih = column("y_above_h0"), iu = column("u"), il = column("u_log"),
             ic = column("concentration"), im = column("momentum_transfer");
  for (long i : {ih, iu, il, ic, im})
    if (i >= n_cols)
      return path.string() +
             ": needs columns y_above_h0,u,u_log,concentration,"
             "momentum_transfer";
  const long need = std::max({ih, iu, il, ic, im});
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const std::vector<std::string> c = split_csv_line(line);
    if (static_cast<long>(c.size()) <= need) continue;
    auto num = [&](long i) { return std::strtod(c[static_cast<std::size_t>(i)].c_str(), nullptr); };
    const double h = num(ih);
    if (!std::isfinite(h)) continue;
    p.h.push_back(h);
    p.u.push_back(num(iu));
    p.u_log.push_back(num(il));
    p.conc.push_back(num(ic));
    p.mom.push_back(num(im));
  }
  if (p.h.size() < 2) return path.string() + ": fewer than 2 bins";
  if (!std::is_sorted(p.h.begin(), p.h.end())) return path.string() + ": heights not increasing";
  std::vector<double> steps;
  for (std::size_t k = 1; k < p.h.size(); ++k) steps.push_back(p.h[k] - p.h[k - 1]);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  p.bin = steps[steps.size() / 2];
  if (!(p.bin > 0)) return path.string() + ": bins of zero height";
  return "";
}

double read_d_mean(const fs::path& summary) {
  std::ifstream in(summary);
  if (!in) return kNaN;
  try {
    nlohmann::json j;
    in >> j;
    const auto& d = j.at("parameters").at("d_mean");
    return d.is_number() ? d.get<double>() : kNaN;
  } catch (const std::exception&) {
    return kNaN;
  }
}

// Linear interpolation of ys(xs) at x (xs increasing); NaN outside [xs.front(), xs.back()].
double interpolate(const std::vector<double>& xs, const std::vector<double>& ys, double x) {
  if (xs.empty() || x < xs.front() || x > xs.back()) return kNaN;
  const auto j = static_cast<std::size_t>(std::upper_bound(xs.begin(), xs.end(), x) - xs.begin());
  if (j >= xs.size()) return ys.back();
  if (j == 0) return ys.front();
  const double f = (x - xs[j - 1]) / (xs[j] - xs[j - 1]);
  return ys[j - 1] + f * (ys[j] - ys[j - 1]);
}

void mean_and_error(const std::vector<double>& v, double& mean, double& err) {
  mean = err = kNaN;
  if (v.empty()) return;
  double s = 0;
  for (double x : v) s += x;
  mean = s / static_cast<double>(v.size());
  if (v.size() < 2) return;
  double ss = 0;
  for (double x : v) ss += (x - mean) * (x - mean);
  const double n = static_cast<double>(v.size());
  err = std::sqrt(ss / (n - 1) / n);
}

void note(const FigureOptions& o, const std::string& msg) {
  if (!o.quiet) std::fprintf(stderr, "saltation figures: %s\n", msg.c_str());
}

void save_png(Figure fig, const fs::path& path, const FigureOptions& o) {
  if (!o.png) return;
  // Room for the captions (as make_figures does for its single panels).
  for (const Panel& p : fig.panels)
    fig.panel_height = std::max(fig.panel_height, 760 + 25 * static_cast<int>(p.notes.size()));
  const std::string err = plot::write_png(fig, path.string());
  if (!err.empty()) note(o, path.filename().string() + ": " + err);
}

std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

std::string plus_minus(double v, double e, int digits = 3) {
  char buf[96];
  if (std::isfinite(e) && e > 0)
    std::snprintf(buf, sizeof buf, "%.*g ± %.2g", digits, v, e);
  else
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// fits.csv cells are split on commas: keep them out of free text.
std::string csv_text(std::string s) {
  std::replace(s.begin(), s.end(), ',', ';');
  return s;
}

// Blue (low theta) to red (high theta), dark enough to read on white.
plot::Color ramp_color(std::size_t i, std::size_t n) {
  static const plot::Color kStops[] = {{40, 60, 170, 255}, {30, 140, 190, 255},
                                       {40, 160, 90, 255}, {200, 160, 20, 255},
                                       {225, 95, 30, 255}, {180, 25, 40, 255}};
  constexpr std::size_t kN = sizeof kStops / sizeof kStops[0];
  const std::size_t k = n <= 1 ? kN - 1 : (i * (kN - 1) + (n - 1) / 2) / (n - 1);
  return kStops[std::min(k, kN - 1)];
}

// At most `most` indices of n, spread evenly, the first and the last always among them.
std::vector<std::size_t> spread(std::size_t n, std::size_t most) {
  std::vector<std::size_t> idx;
  if (n <= most) {
    for (std::size_t i = 0; i < n; ++i) idx.push_back(i);
    return idx;
  }
  for (std::size_t k = 0; k < most; ++k) {
    const std::size_t i = static_cast<std::size_t>(std::lround(
        static_cast<double>(k) * static_cast<double>(n - 1) / static_cast<double>(most - 1)));
    if (idx.empty() || idx.back() != i) idx.push_back(i);
  }
  return idx;
}

constexpr const char* kFocusMethod =
    "seed-averaged u on a common grid of heights above the bed (bin centres); for each pair of "
    "adjacent sustained theta the lowest height above min_height_m (1 D) where u_a - u_b changes "
    "sign (linear interpolation between adjacent bins where both are defined; the first bin at the "
    "bed left out); mean over the pairs that cross; error = standard deviation / sqrt(pairs)";
constexpr const char* kPeakMethod =
    "height_above_bed: maximum of the seed-averaged momentum transfer over the bins above the bed "
    "(usually at the bed), refined by the vertex of the parabola through it and its two "
    "neighbours; local_maximum: the most prominent local maximum above 1 D that rises above the "
    "lowest bin between 1 D and itself by more than twice their combined standard errors (the "
    "second maximum of Fig. 4 at high theta; null when there is none)";

}  // namespace

ProfileSet read_profile_set(const std::string& dir, const std::vector<ResultRow>& rows,
                            const std::string& branch) {
  ProfileSet set;
  set.branch = branch;
  std::map<double, std::vector<RunProfile>> by_theta;
  for (const ResultRow& r : rows) {
    if (r.branch != branch || r.status != "ok" || !r.sustained) continue;
    if (r.run.empty()) {
      set.problems.push_back(branch + " theta " + number_text(r.theta) + " seed " +
                             std::to_string(r.seed) + ": no run folder in results.csv");
      continue;
    }
    const fs::path folder = fs::path(dir) / r.run;
    RunProfile p;
    const std::string err = read_run_profile(folder / "profiles.csv", p);
    if (!err.empty()) {
      set.problems.push_back(err);
      continue;
    }
    if (!std::isfinite(set.d_mean)) set.d_mean = read_d_mean(folder / "summary.json");
    by_theta[r.theta].push_back(std::move(p));
  }
  if (by_theta.empty()) return set;

  // One grid for all: the first run's bin; bin centres from half a bin above the bed up to the
  // highest height any run reaches.
  set.bin = by_theta.begin()->second.front().bin;
  double top = 0;
  for (const auto& [theta, runs] : by_theta)
    for (const RunProfile& p : runs) {
      top = std::max(top, p.h.back());
      if (std::abs(p.bin - set.bin) > 1e-6 * set.bin)
        set.problems.push_back("theta " + number_text(theta) + ": profile bin " +
                               number_text(p.bin) + " m differs from " + number_text(set.bin) +
                               " m (resampled)");
    }
  const long bins =
      top >= 0.5 * set.bin ? static_cast<long>(std::floor(top / set.bin - 0.5)) + 1 : 0;
  for (long k = 0; k < bins; ++k) set.height.push_back((static_cast<double>(k) + 0.5) * set.bin);
  const std::size_t nk = set.height.size();

  for (const auto& [theta, runs] : by_theta) {
    ThetaProfile t;
    t.theta = theta;
    t.runs = static_cast<int>(runs.size());
    for (auto* v : {&t.mean_u, &t.err_u, &t.mean_u_log, &t.err_u_log, &t.mean_conc, &t.err_conc,
                    &t.mean_mom, &t.err_mom})
      v->assign(nk, kNaN);
    t.n.assign(nk, 0);
    for (std::size_t k = 0; k < nk; ++k) {
      std::vector<double> u, ul, c, m;
      for (const RunProfile& p : runs) {
        const double y = set.height[k];
        const double vu = interpolate(p.h, p.u, y), vl = interpolate(p.h, p.u_log, y),
                     vc = interpolate(p.h, p.conc, y), vm = interpolate(p.h, p.mom, y);
        if (!std::isfinite(vu) || !std::isfinite(vc) || !std::isfinite(vm)) continue;
        u.push_back(vu), c.push_back(vc), m.push_back(vm);
        if (std::isfinite(vl)) ul.push_back(vl);
      }
      t.n[k] = static_cast<int>(u.size());
      mean_and_error(u, t.mean_u[k], t.err_u[k]);
      mean_and_error(ul, t.mean_u_log[k], t.err_u_log[k]);
      mean_and_error(c, t.mean_conc[k], t.err_conc[k]);
      mean_and_error(m, t.mean_mom[k], t.err_mom[k]);
    }
    set.thetas.push_back(std::move(t));
  }
  return set;
}

Focus bagnold_focus(const ProfileSet& set, double min_height) {
  Focus f;
  if (set.thetas.size() < 2) {
    f.message = "needs sustained " + set.branch + " runs with profiles at 2 or more theta (has " +
                std::to_string(set.thetas.size()) + ")";
    return f;
  }
  const std::size_t nk = set.height.size();
  for (std::size_t i = 0; i + 1 < set.thetas.size(); ++i) {
    const ThetaProfile& a = set.thetas[i];
    const ThetaProfile& b = set.thetas[i + 1];
    FocusPair pair{a.theta, b.theta, kNaN};
    // Walk up from the second bin; a gap (either profile undefined) restarts the walk, so no
    // crossing is interpolated across it. Bins where the difference is exactly zero are stepped
    // over: the crossing is then the middle of the zero run, if the sign differs on its sides.
    double prev_y = kNaN, prev_d = kNaN, zero_lo = kNaN, zero_hi = kNaN;
    for (std::size_t k = 1; k < nk && std::isnan(pair.height); ++k) {
      const double ua = a.mean_u[k], ub = b.mean_u[k];
      if (!std::isfinite(ua) || !std::isfinite(ub)) {
        prev_d = prev_y = zero_lo = zero_hi = kNaN;
        continue;
      }
      const double y = set.height[k], d = ua - ub;
      if (d == 0) {
        if (std::isnan(zero_lo)) zero_lo = y;
        zero_hi = y;
        continue;
      }
      if (std::isfinite(prev_d) && (d > 0) != (prev_d > 0)) {
        const double cross = std::isnan(zero_lo) ? prev_y + (y - prev_y) * prev_d / (prev_d - d)
                                                 : 0.5 * (zero_lo + zero_hi);
        if (cross > min_height) pair.height = cross;
      }
      prev_y = y, prev_d = d, zero_lo = zero_hi = kNaN;
    }
    f.pairs.push_back(pair);
  }
  std::vector<double> h;
  for (const FocusPair& p : f.pairs)
    if (std::isfinite(p.height)) h.push_back(p.height);
  if (h.empty()) {
    f.message = "no pair of adjacent theta has modified wind profiles that cross above " +
                number_text(min_height) + " m";
    return f;
  }
  double s = 0;
  for (double v : h) s += v;
  f.height = s / static_cast<double>(h.size());
  std::sort(h.begin(), h.end());
  const std::size_t mid = h.size() / 2;
  f.median = h.size() % 2 == 1 ? h[mid] : 0.5 * (h[mid - 1] + h[mid]);
  if (h.size() >= 2) {
    double ss = 0;
    for (double v : h) ss += (v - f.height) * (v - f.height);
    const double n = static_cast<double>(h.size());
    f.error = std::sqrt(ss / (n - 1)) / std::sqrt(n);
  }
  f.ok = true;
  return f;
}

namespace {

// The vertex of the parabola through bin k and its neighbours, when k is a maximum of the three.
void refine_peak(const std::vector<double>& height, const std::vector<double>& values,
                 std::size_t k, double& y, double& v) {
  y = height[k], v = values[k];
  if (k == 0 || k + 1 >= values.size() || k + 1 >= height.size()) return;
  const double lo = values[k - 1], hi = values[k + 1];
  if (!std::isfinite(lo) || !std::isfinite(hi)) return;
  const double curvature = lo - 2 * v + hi;
  if (!(curvature < 0)) return;
  const double shift = std::clamp(0.5 * (lo - hi) / curvature, -0.5, 0.5);
  y += shift * 0.5 * (height[k + 1] - height[k - 1]);
  v -= 0.25 * (lo - hi) * shift;
}

}  // namespace

double peak_height(const std::vector<double>& height, const std::vector<double>& values,
                   double* peak_value) {
  std::size_t best = values.size();
  for (std::size_t k = 0; k < values.size() && k < height.size(); ++k)
    if (std::isfinite(values[k]) && (best == values.size() || values[k] > values[best])) best = k;
  if (peak_value) *peak_value = kNaN;
  if (best == values.size()) return kNaN;
  double y = kNaN, v = kNaN;
  refine_peak(height, values, best, y, v);
  if (peak_value) *peak_value = v;
  return y;
}

RaisedPeak raised_peak(const std::vector<double>& height, const std::vector<double>& values,
                       const std::vector<double>& errors, double min_height) {
  RaisedPeak best;
  const std::size_t n = std::min(height.size(), values.size());
  auto err = [&](std::size_t k) { return k < errors.size() ? errors[k] : kNaN; };
  // The lowest bin since min_height (or since the last undefined bin), as the walk goes up.
  std::size_t dip = n;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    if (!(height[k] > min_height)) continue;
    if (!std::isfinite(values[k])) {
      dip = n;
      continue;
    }
    if (dip == n || values[k] < values[dip]) dip = k;
    if (k == 0 || !std::isfinite(values[k - 1]) || !std::isfinite(values[k + 1])) continue;
    if (!(values[k] >= values[k - 1] && values[k] > values[k + 1])) continue;
    const double rise = values[k] - values[dip];
    const double ek = err(k), ed = err(dip);
    const double noise =
        std::isfinite(ek) && std::isfinite(ed) ? 2 * std::sqrt(ek * ek + ed * ed) : 0.0;
    if (!(rise > noise) || (std::isfinite(best.prominence) && rise <= best.prominence)) continue;
    refine_peak(height, values, k, best.height, best.value);
    best.prominence = rise;
  }
  return best;
}

void make_profile_figures(const std::string& dir, const std::vector<ResultRow>& rows,
                          const FigureOptions& o, const std::string& out_dir, nlohmann::json& fj,
                          std::ostream& fcsv, const std::string& branch) {
  const fs::path out(out_dir);
  const ProfileSet set = read_profile_set(dir, rows, branch);
  if (!set.problems.empty())
    note(o, "fig4, fig5: " + std::to_string(set.problems.size()) +
                " sustained run(s) left out or resampled; first: " + set.problems.front());
  const double d = set.d_mean;
  const bool in_d = std::isfinite(d) && d > 0;
  // 1 D above the bed; without D_mean, two bins (1 D at the default profile bin of 0.5 D).
  const double min_height = in_d ? d : 2 * set.bin;
  const double scale = in_d ? 1 / d : 1e3;  // m -> plotted unit
  const std::string unit = in_d ? "D" : "mm";
  auto in_units = [&](double m) { return std::isfinite(m) ? m * scale : kNaN; };
  auto over_d = [&](double m) { return in_d && std::isfinite(m) ? m / d : kNaN; };
  int runs_used = 0;
  for (const ThetaProfile& t : set.thetas) runs_used += t.runs;

  // The focus.
  const Focus focus = bagnold_focus(set, min_height);
  {
    nlohmann::json j;
    j["ok"] = focus.ok;
    j["branch"] = branch;
    if (!focus.message.empty()) j["message"] = focus.message;
    if (set.thetas.size() >= 2) {
      j["height_above_bed_m"] = focus.height;
      j["height_above_bed_D"] = over_d(focus.height);
      j["error_m"] = focus.error;
      j["error_D"] = over_d(focus.error);
      j["median_m"] = focus.median;
      j["median_D"] = over_d(focus.median);
      j["min_height_m"] = min_height;
      j["bin_m"] = set.bin;
      j["d_mean_m"] = set.d_mean;
      j["runs"] = runs_used;
      nlohmann::json pairs = nlohmann::json::array();
      int crossing = 0;
      for (const FocusPair& p : focus.pairs) {
        pairs.push_back({{"theta_a", p.theta_a}, {"theta_b", p.theta_b}, {"height_m", p.height}});
        crossing += std::isfinite(p.height) ? 1 : 0;
      }
      j["pairs"] = pairs;
      j["pairs_crossing"] = crossing;
      j["method"] = kFocusMethod;
    }
    fj["focus"] = j;
    const int points =
        static_cast<int>(std::count_if(focus.pairs.begin(), focus.pairs.end(),
                                       [](const FocusPair& p) { return std::isfinite(p.height); }));
    if (focus.ok) {
      fcsv << "fig5," << branch << ",focus_height_m," << shortest(focus.height) << ','
           << shortest(focus.error) << ",,," << points << ",true,\n";
      if (in_d)
        fcsv << "fig5," << branch << ",focus_height_D," << shortest(focus.height / d) << ','
             << shortest(focus.error / d) << ",,," << points << ",true,\n";
      for (const FocusPair& p : focus.pairs)
        fcsv << "fig5," << branch << ",crossing_height_m(theta=" << shortest(p.theta_a) << ";"
             << shortest(p.theta_b) << ")," << shortest(p.height) << ",,,,1,"
             << (std::isfinite(p.height) ? "true," : "false,no crossing above 1 D") << '\n';
    } else {
      fcsv << "fig5," << branch << ",focus_height_m,,,,," << points << ",false,"
           << csv_text(focus.message) << '\n';
    }
  }

  // The momentum-transfer maximum per theta.
  {
    nlohmann::json j;
    j["ok"] = !set.thetas.empty();
    j["branch"] = branch;
    if (set.thetas.empty())
      j["message"] = "no sustained " + branch + " run with a readable profiles.csv";
    j["method"] = kPeakMethod;
    nlohmann::json list = nlohmann::json::array();
    for (const ThetaProfile& t : set.thetas) {
      double value = kNaN;
      const double y = peak_height(set.height, t.mean_mom, &value);
      const RaisedPeak raised = raised_peak(set.height, t.mean_mom, t.err_mom, min_height);
      nlohmann::json e = {{"theta", t.theta},
                          {"runs", t.runs},
                          {"height_above_bed_m", y},
                          {"height_above_bed_D", over_d(y)},
                          {"momentum_transfer_N_per_m3", value}};
      if (std::isfinite(raised.height))
        e["local_maximum"] = {{"height_above_bed_m", raised.height},
                              {"height_above_bed_D", over_d(raised.height)},
                              {"momentum_transfer_N_per_m3", raised.value},
                              {"prominence_N_per_m3", raised.prominence}};
      else
        e["local_maximum"] = nullptr;
      list.push_back(e);
      fcsv << "fig4," << branch << ",momentum_peak_height_m(theta=" << shortest(t.theta) << "),"
           << shortest(y) << ",,,," << t.runs << ','
           << (std::isfinite(y) ? "true," : "false,no profile") << '\n';
      fcsv << "fig4," << branch << ",momentum_local_max_height_m(theta=" << shortest(t.theta)
           << ")," << shortest(raised.height) << ",,,," << t.runs << ','
           << (std::isfinite(raised.height) ? "true," : "false,none above 1 D beyond noise")
           << '\n';
    }
    j["thetas"] = list;
    fj["momentum_peak"] = j;
  }

  if (set.thetas.size() < 2) {
    note(o, "fig4, fig5: skipped: needs sustained " + branch +
                " runs with profiles at 2 or more theta (has " + std::to_string(set.thetas.size()) +
                ")");
    return;
  }

  // The CSVs: every sustained theta, every bin where some run is defined.
  const std::vector<std::size_t> shown = spread(set.thetas.size(), 6);
  auto is_shown = [&](std::size_t i) {
    return std::find(shown.begin(), shown.end(), i) != shown.end();
  };
  // One row per θ and height with data: two profiles, each as mean and error.
  using Profile = std::vector<double> ThetaProfile::*;
  auto write = [&](const char* name, const char* columns, Profile mean_a, Profile err_a,
                   Profile mean_b, Profile err_b) {
    std::ofstream csv(out / name);
    csv << "branch,theta,runs,shown,height_m,height_D,n," << columns << '\n';
    for (std::size_t i = 0; i < set.thetas.size(); ++i) {
      const ThetaProfile& t = set.thetas[i];
      for (std::size_t k = 0; k < set.height.size(); ++k) {
        if (t.n[k] == 0) continue;
        csv << branch << ',' << shortest(t.theta) << ',' << t.runs << ','
            << (is_shown(i) ? "true" : "false") << ',' << shortest(set.height[k]) << ','
            << shortest(over_d(set.height[k])) << ',' << t.n[k] << ',' << shortest((t.*mean_a)[k])
            << ',' << shortest((t.*err_a)[k]) << ',' << shortest((t.*mean_b)[k]) << ','
            << shortest((t.*err_b)[k]) << '\n';
      }
    }
  };
  write("fig4.csv",
        "momentum_transfer_mean,momentum_transfer_error,concentration_mean,concentration_error",
        &ThetaProfile::mean_mom, &ThetaProfile::err_mom, &ThetaProfile::mean_conc,
        &ThetaProfile::err_conc);
  write("fig5.csv", "u_mean,u_error,u_log_mean,u_log_error", &ThetaProfile::mean_u,
        &ThetaProfile::err_u, &ThetaProfile::mean_u_log, &ThetaProfile::err_u_log);

  const std::string height_label = "height above the bed y − h₀ (" + unit + ")";
  auto theta_label = [&](const ThetaProfile& t) {
    return "θ = " + number_text(t.theta) + " (" + std::to_string(t.runs) +
           (t.runs == 1 ? " run)" : " runs)");
  };
  std::vector<double> h_units;
  for (double y : set.height) h_units.push_back(in_units(y));

  // Fig. 4. The height range: up to where the momentum transfer of every theta shown has fallen
  // below 1 % of its peak (with a margin), since the grid runs to the top of the box.
  {
    double cut = 0;
    for (std::size_t i : shown) {
      const ThetaProfile& t = set.thetas[i];
      double big = 0;
      for (double m : t.mean_mom)
        if (std::isfinite(m)) big = std::max(big, std::abs(m));
      for (std::size_t k = 0; k < set.height.size(); ++k)
        if (std::isfinite(t.mean_mom[k]) && std::abs(t.mean_mom[k]) >= 0.01 * big)
          cut = std::max(cut, set.height[k]);
    }
    const double x_max = std::min(set.height.back(), std::max(1.5 * cut, 10 * set.bin)) * scale;
    Panel mom, conc;
    mom.title = "Fig. 4a: momentum transfer from the wind to the grains (" + branch + ")";
    mom.x.label = height_label;
    mom.y.label = "momentum transfer (N/m³)";
    mom.x.min = 0;
    mom.x.max = x_max;
    mom.legend_right = true;
    conc.title = "Fig. 4b: grain concentration";
    conc.x.label = height_label;
    conc.y.label = "solid volume fraction";
    conc.y.log = true;
    conc.x.min = 0;
    conc.x.max = x_max;
    conc.legend_right = true;
    double conc_max = 0;
    for (std::size_t j = 0; j < shown.size(); ++j) {
      const ThetaProfile& t = set.thetas[shown[j]];
      Series s;
      s.label = theta_label(t);
      s.color = ramp_color(j, shown.size());
      s.marker = Marker::kNone;
      s.line_width = 2.2;
      s.x = h_units;
      s.y = t.mean_mom;
      mom.series.push_back(s);
      s.y = t.mean_conc;
      conc.series.push_back(s);
      for (double c : t.mean_conc)
        if (std::isfinite(c)) conc_max = std::max(conc_max, c);
    }
    // A concentration far down in the tail says nothing: four decades below the largest.
    if (conc_max > 0) conc.y.min = 1e-4 * conc_max, conc.y.max = 1.5 * conc_max;
    mom.notes.push_back(
        "Seed-averaged profiles of the sustained runs; standard errors per bin in "
        "fig4.csv (every sustained θ).");
    conc.notes.push_back("Log scale; bins with no grain are left out.");
    Figure fig;
    fig.panels = {mom, conc};
    save_png(fig, out / "fig4.png", o);
  }

  // Fig. 5: u on the horizontal axis, the height on a log vertical axis (the log profile is then a
  // straight line), as wind profiles are usually drawn.
  {
    Panel p;
    p.title = "Fig. 5: modified wind profiles and the Bagnold focus (" + branch + ")";
    p.x.label = "wind velocity u (m/s)";
    p.y.label = height_label + ", log scale";
    p.y.log = true;
    p.x.min = 0;
    double u_max = 0;
    for (std::size_t j = 0; j < shown.size(); ++j) {
      const ThetaProfile& t = set.thetas[shown[j]];
      Series s;
      s.label = theta_label(t);
      s.color = ramp_color(j, shown.size());
      s.marker = Marker::kNone;
      s.line_width = 2.2;
      s.x = t.mean_u;
      s.y = h_units;
      for (double u : t.mean_u)
        if (std::isfinite(u)) u_max = std::max(u_max, u);
      p.series.push_back(s);
    }
    const ThetaProfile& top = set.thetas.back();
    Series log_profile;
    log_profile.label = "unmodified log profile, θ = " + number_text(top.theta);
    log_profile.color = {60, 60, 60, 255};
    log_profile.marker = Marker::kNone;
    log_profile.line_width = 1.8;
    log_profile.dash = 9;
    log_profile.sets_range = false;
    log_profile.x = top.mean_u_log;
    log_profile.y = h_units;
    p.series.push_back(log_profile);
    if (focus.ok) {
      Series line;
      line.label = "Bagnold focus";
      line.color = {120, 120, 120, 255};
      line.marker = Marker::kNone;
      line.line_width = 1.4;
      line.dash = 6;
      line.sets_range = false;
      line.x = {0, 1.05 * u_max};
      line.y = {in_units(focus.height), in_units(focus.height)};
      p.series.push_back(line);
      int crossing = 0;
      for (const FocusPair& q : focus.pairs) crossing += std::isfinite(q.height) ? 1 : 0;
      p.notes.push_back(
          "Bagnold focus: y − h₀ = " + plus_minus(in_units(focus.height), in_units(focus.error)) +
          " " + unit + " (median " + plus_minus(in_units(focus.median), kNaN) + "), over " +
          std::to_string(crossing) + " of " + std::to_string(focus.pairs.size()) +
          " pairs of adjacent θ: their lowest crossing above 1 D.");
    } else {
      p.notes.push_back("No Bagnold focus: " + focus.message + ".");
    }
    p.notes.push_back("Seed-averaged profiles of the sustained runs; standard errors in fig5.csv.");
    Figure fig;
    fig.panels = {p};
    save_png(fig, out / "fig5.png", o);
  }
}

}  // namespace saltation::sweep
