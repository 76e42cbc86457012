#include "app/sweep/compare_panels.h"

#include <algorithm>
#include <cmath>

#include "app/sweep/compare.h"
#include "app/sweep/figure_common.h"
#include "core/text.h"

namespace saltation::sweep {

using plot::Marker;
using plot::Panel;
using plot::Series;

namespace {

plot::Color palette(std::size_t i) {
  static const std::vector<plot::Color> kColors = {
      {200, 35, 35, 255}, {35, 75, 205, 255}, {25, 140, 45, 255}, {135, 55, 165, 255},
      {225, 125, 0, 255}, {0, 150, 160, 255}, {120, 80, 40, 255}, {90, 90, 90, 255}};
  return kColors[i % kColors.size()];
}

Marker marker(std::size_t i) {
  static const std::vector<Marker> kMarkers = {Marker::kCircle, Marker::kSquare, Marker::kTriangle,
                                               Marker::kDiamond};
  return kMarkers[i % kMarkers.size()];
}

}  // namespace

Panel compare_panel(const std::vector<Folder>& folders, const std::string& branch) {
  Panel p;
  p.title = "Saturated flux against the Shields number (" + branch + " branch)";
  p.x.label = "Shields number θ";
  p.y.label = "saturated flux q̃";
  p.x.min = 0;
  p.y.min = 0;
  bool any_stopped = false, any_fit = false;
  std::vector<std::string> fit_notes;
  for (std::size_t i = 0; i < folders.size(); ++i) {
    const Folder& f = folders[i];
    auto [kept, stopped] = plot::filled_and_open(f.label, palette(i), marker(i));
    double tmax = 0;
    for (const Cell& c : f.cells) {
      tmax = std::max(tmax, c.theta);
      add_flux_point(c, kept, stopped);
    }
    // A folder with stopped runs only still gets its legend entry.
    if (kept.x.empty()) std::swap(kept.label, stopped.label);
    if (!kept.x.empty()) p.series.push_back(kept);
    if (!stopped.x.empty()) p.series.push_back(stopped), any_stopped = true;
    if (!f.fit.ok) {
      fit_notes.push_back(f.label + ": no fit (" + f.fit.message + ")");
      continue;
    }
    any_fit = true;
    const Eigen::VectorXd& q = f.fit.p;
    const Eigen::VectorXd& s = f.fit.sigma;
    p.series.push_back(flux_fit_curve(q, tmax, palette(i)));
    // The verdict in a few words (compare.json has the sentence); the plot font has no σ.
    std::string jump;
    if (std::isfinite(f.sigmas))
      jump = " (" + format("%.1f", f.sigmas) + " standard errors: " +
             (f.sigmas >= kJumpSigmas   ? "a jump"
              : f.sigmas > -kJumpSigmas ? "consistent with 0"
                                        : "below 0, the law misfits") +
             ")";
    fit_notes.push_back(f.label + ": θc = " + format_plus_minus(q(2), s(2)) +
                        ", q̃₀ = " + format_plus_minus(q(0), s(0)) + jump);
  }
  if (any_stopped)
    p.notes.push_back(
        "Open markers at q̃ = 0: runs whose flux stopped.  Error bars: standard error over seeds "
        "(or block averages).");
  if (any_fit)
    p.notes.push_back(
        "Lines: fits of q̃ = q̃₀ + A (θ − θc) θ½ to the sustained points of each "
        "folder:");
  p.notes.insert(p.notes.end(), fit_notes.begin(), fit_notes.end());
  return p;
}

// Panel (b): the onset region of panel (a), where the folders' onsets and the flux at which
// their runs start to keep going can be told apart. Up to twice the highest theta from which a
// folder's runs all kept going; nullopt when no folder has a sustained run.
std::optional<Panel> onset_panel(const std::vector<Folder>& folders, const std::string& branch) {
  double zoom = 0;
  for (const Folder& f : folders)
    if (std::isfinite(f.thr.lowest_all_sustained))
      zoom = std::max(zoom, f.thr.lowest_all_sustained);
  if (!(zoom > 0)) return std::nullopt;
  zoom *= 2;
  Panel p = compare_panel(folders, branch);
  p.title = "The onset region";
  p.x.max = zoom;
  for (Series& s : p.series) {
    Series kept = s;
    kept.x.clear(), kept.y.clear(), kept.yerr.clear();
    for (std::size_t k = 0; k < s.x.size(); ++k) {
      if (s.x[k] > zoom) continue;
      kept.x.push_back(s.x[k]);
      kept.y.push_back(s.y[k]);
      if (k < s.yerr.size()) kept.yerr.push_back(s.yerr[k]);
    }
    // A fitted curve within the panel sets the flux range too, so that it is not cut off.
    if (!kept.x.empty() && !kept.sets_range) kept.sets_range = true;
    s = std::move(kept);
  }
  p.notes.clear();
  p.notes.push_back(
      "Per folder: the highest θ with a stopped run, the θ from which every run kept "
      "going, and q̃ at the lowest θ with a sustained run:");
  // A sampled theta or none ("nan" is no answer for a reader).
  const auto at = [](const char* what, double theta, const char* none) {
    return std::isfinite(theta) ? std::string(what) + " θ = " + format("%.4g", theta)
                                : std::string(none);
  };
  for (const Folder& f : folders) {
    std::string line =
        f.label + ": " + at("stopped up to", f.thr.highest_stopped, "none stopped") + ", " +
        at("all kept going from", f.thr.lowest_all_sustained, "at no θ did all keep going");
    if (std::isfinite(f.onset_q))
      line += ", q̃ = " + format_plus_minus(f.onset_q, f.onset_q_err) +
              " at θ = " + format("%.4g", f.thr.lowest_sustained);
    p.notes.push_back(line);
  }
  return p;
}

// The live flux (q~ while saltation lived) against theta, a series per folder with the line of
// the jump estimator through its lowest living theta; open markers at 0 where no run lived.
std::optional<Panel> live_panel(const std::vector<Folder>& folders) {
  Panel p;
  p.title = "Flux while saltation lives, from established saltation";
  p.x.label = "Shields number θ";
  p.y.label = "live flux q̃ (mean while alive)";
  p.x.min = 0;
  bool any = false;
  for (std::size_t i = 0; i < folders.size(); ++i) {
    const Folder& f = folders[i];
    auto [alive, dead] = plot::filled_and_open(f.label, palette(i), marker(i));
    double top = 0;
    for (const Cell& c : f.cells) {
      if (c.lifetimes.runs == 0) continue;
      if (c.live.runs > 0 && std::isfinite(c.live.error)) {  // as the estimator reads it
        alive.x.push_back(c.theta);
        alive.y.push_back(c.live.mean);
        alive.yerr.push_back(c.live.error);
        top = std::max(top, c.theta);
      } else {
        dead.x.push_back(c.theta);
        dead.y.push_back(0);
      }
    }
    if (alive.x.empty()) continue;
    any = true;
    p.series.push_back(alive);
    if (!dead.x.empty()) p.series.push_back(dead);
    if (f.live.verdict == OnsetVerdict::kCannotTell || !std::isfinite(f.live.theta_zero)) continue;
    Series line;
    line.color = palette(i);
    line.marker = Marker::kNone;
    line.line_width = 1.8;
    line.dash = 8;
    line.sets_range = false;
    const double from = f.live.theta_zero, to = std::min(top, 2 * f.live.theta_alive);
    line.x = {from, to};
    line.y = {0, f.live.slope * (to - from)};
    p.series.push_back(line);
  }
  if (!any) return std::nullopt;
  p.notes.push_back(
      "Open markers at 0: no run lived 2 s at that θ.  Dashed: the line through "
      "the lowest living θ, to its zero θ₀.  Error bars: 1 standard error.");
  return p;
}

// The exponential lifetime against the box width, a series per theta with its 95% interval;
// where no run died the interval's lower end is drawn open (the lifetime is above it).
std::optional<Panel> lifetime_panel(const std::vector<Folder>& folders) {
  std::set<double> widths;
  for (const Folder& f : folders)
    if (std::isfinite(f.width)) widths.insert(f.width);
  if (widths.size() < 2) return std::nullopt;
  std::map<double, std::vector<std::pair<const Folder*, const Cell*>>> by_theta;
  for (const Folder& f : folders)
    for (const Cell& c : f.cells)
      if (c.lifetimes.runs > 0 && std::isfinite(f.width)) by_theta[c.theta].push_back({&f, &c});
  Panel p;
  p.title = "Lifetime of established saltation against the box width";
  p.x.label = "box width [D]";
  p.x.log = true;
  p.x.ticks.assign(widths.begin(), widths.end());  // 250 D is no round value of a log axis
  p.y.label = "lifetime [s] (exponential fit, 95% interval)";
  p.y.log = true;
  // The transition only: theta at which some box's runs died and some box's runs lived.
  std::size_t k = 0;
  for (const auto& [theta, list] : by_theta) {
    bool died = false, lived = false;
    for (const auto& [f, c] : list) died |= c->lifetimes.deaths > 0, lived |= c->live.runs > 0;
    if (list.size() < 2 || !died || !lived || k >= 6) continue;
    Series mid, open;
    mid.label = "θ = " + format("%.4g", theta);
    mid.color = open.color = palette(k);
    mid.marker = open.marker = marker(k);
    mid.line_width = 1.5;
    open.hollow = true;
    for (const auto& [f, c] : list) {
      const Survival& s = c->lifetimes;
      if (std::isfinite(s.tau)) {
        mid.x.push_back(f->width);
        mid.y.push_back(std::max(s.tau, 1e-3));
        Series bar;
        bar.color = palette(k);
        bar.marker = Marker::kNone;
        bar.line_width = 1.5;
        bar.x = {f->width, f->width};
        bar.y = {std::max(s.tau_lo, 1e-3), std::isfinite(s.tau_hi) ? s.tau_hi : s.tau * 10};
        p.series.push_back(bar);
      } else {
        open.x.push_back(f->width);
        open.y.push_back(s.tau_lo);
      }
    }
    if (!mid.x.empty()) p.series.push_back(mid);
    if (!open.x.empty()) {
      if (mid.x.empty()) open.label = mid.label + " (no run died)";
      p.series.push_back(open);
    }
    ++k;
  }
  if (k == 0) return std::nullopt;
  p.notes.push_back(
      "The θ at which some box's runs died and another's lived.  Open markers: no run "
      "died within the cap; the lifetime is above the marker (95%).");
  return p;
}

}  // namespace saltation::sweep
