#include "app/study/figure.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <set>
#include <stdexcept>

#include "app/plot/plot.h"
#include "core/text.h"

namespace saltation::study {

namespace fs = std::filesystem;

namespace {

struct Style {
  plot::Color color;
  plot::Marker marker;
};
Style style_of(const std::string& knob) {
  static const std::map<std::string, Style> kStyles = {
      {"dt_fraction", {{31, 119, 180}, plot::Marker::kCircle}},
      {"stiffness", {{255, 127, 14}, plot::Marker::kSquare}},
      {"update_interval", {{44, 160, 44}, plot::Marker::kTriangle}},
      {"relaxation", {{214, 39, 40}, plot::Marker::kTriangleDown}},
      {"skin", {{148, 103, 189}, plot::Marker::kHexagon}},
      {"grid", {{140, 86, 75}, plot::Marker::kDiamond}},
      {"dilute_steps", {{23, 190, 207}, plot::Marker::kCircle}},
      {"calibrate_damping", {{188, 189, 34}, plot::Marker::kSquare}},
      {"drag_precision", {{127, 127, 127}, plot::Marker::kTriangle}},
      {"preset", {{227, 119, 194}, plot::Marker::kStar}},
      {"default", {{20, 20, 20}, plot::Marker::kStar}},
      {"reference", {{20, 20, 20}, plot::Marker::kDiamond}},
  };
  return kStyles.at(knob);
}

/// The markers of a knob (12 px, as in the figure's legend), or the thin translucent line that
/// joins them.
plot::Series styled(const std::string& knob, bool open, bool line = false) {
  plot::Series s;
  s.color = style_of(knob).color;
  s.marker = line ? plot::Marker::kNone : style_of(knob).marker;
  s.hollow = open;
  s.marker_size = 12;
  s.line_width = line ? 1.5 : 0;
  if (line) s.color.a = 140;
  return s;
}

std::string axis_title(const std::string& knob) {
  if (knob == "default") return "default (standard)";
  if (knob == "reference") return "reference";
  for (const Axis& a : axes())
    if (a.knob == knob) return a.title;
  return knob;
}

/// A point of a panel: cost and error, an error bar's half length, a label beside it.
struct Mark {
  double x = NAN, y = NAN, err = 0;
  std::string label;
};
using Metric = std::function<Mark(const Result&)>;

void add(plot::Series& s, const Mark& m) {
  if (!std::isfinite(m.x) || !std::isfinite(m.y)) return;
  s.x.push_back(m.x);
  s.y.push_back(m.y);
  s.yerr.push_back(m.err);
  s.point_labels.push_back(m.label);
}

// Per knob a line through its points (with the default point among them) and their markers,
// then the default, reference and presets.
std::vector<plot::Series> series_of(const std::vector<Result>& results, const Metric& metric,
                                    const std::set<std::string>& knobs, bool open = false,
                                    bool labels = true) {
  std::vector<plot::Series> out;
  const Result* def = nullptr;
  for (const Result& r : results)
    if (r.point->knob == "default") def = &r;
  for (const Axis& a : axes()) {
    if (!knobs.count(a.knob) || a.knob == "preset") continue;
    std::vector<const Result*> pts;
    for (const Result& r : results)
      if (r.point->knob == a.knob) pts.push_back(&r);
    if (pts.empty()) continue;
    if (def) pts.push_back(def);
    std::sort(pts.begin(), pts.end(), [&](const Result* x, const Result* y) {
      return knob_value(*x, a.knob) < knob_value(*y, a.knob);
    });
    plot::Series line = styled(a.knob, open, true), markers = styled(a.knob, open);
    for (const Result* r : pts) {
      Mark m = metric(*r);
      add(line, m);
      if (r == def) continue;  // drawn with the default's own marker
      if (labels) m.label = value_text(*r);
      add(markers, m);
    }
    out.push_back(std::move(line));
    out.push_back(std::move(markers));
  }
  for (const std::string knob : {"preset", "reference", "default"}) {
    if (!knobs.count(knob)) continue;
    plot::Series s = styled(knob, open);
    for (const Result& r : results) {
      if (r.point->knob != knob) continue;
      Mark m = metric(r);
      if (labels && knob != "default") m.label = r.point->label;
      add(s, m);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// Rings the points (x > 0, y > 0) of the panel's markers on the Pareto front, where none has
// both a lower cost and a lower error, and joins them by a dashed line; drawn under the markers.
void add_pareto_front(plot::Panel& panel) {
  std::vector<std::pair<double, double>> pts;
  for (const plot::Series& s : panel.series)
    if (s.marker != plot::Marker::kNone)
      for (std::size_t i = 0; i < s.x.size(); ++i)
        if (s.x[i] > 0 && s.y[i] > 0) pts.push_back({s.x[i], s.y[i]});
  std::sort(pts.begin(), pts.end());
  plot::Series front;
  front.color = {30, 30, 30};
  front.marker = plot::Marker::kRing;
  front.marker_size = 22;
  front.line_width = 2;
  front.dash = 8;
  double best = INFINITY;
  for (const auto& [x, y] : pts)
    if (y < best) {
      front.x.push_back(x);
      front.y.push_back(y);
      best = y;
    }
  panel.series.insert(panel.series.begin(), std::move(front));
}

plot::Panel log_panel(std::string title, std::string y_label, std::string note) {
  plot::Panel p;
  p.title = std::move(title);
  p.x.label = "cost: seconds per simulated second (one core)";
  p.x.log = true;
  p.y.label = std::move(y_label);
  p.y.log = true;
  p.notes = {std::move(note)};
  return p;
}

}  // namespace

void write_figure(const fs::path& path, const std::vector<Result>& results, const Result& ref,
                  const Plan& plan, const std::string& scene, const std::string& subtitle) {
  plot::Figure fig;
  fig.title = "Accuracy against cost: saltation (" + scene + ")";
  fig.subtitle = subtitle;
  fig.width = 1700;
  fig.panel_height = 580;
  fig.columns = 2;
  // Every axis (the presets last, as axes() lists them), then the default and the reference.
  std::vector<std::string> knobs;
  for (const Axis& a : axes()) knobs.push_back(a.knob);
  knobs.insert(knobs.end(), {"default", "reference"});
  for (const std::string& knob : knobs) {
    plot::Series s = styled(knob, false);
    s.label = knob == "preset" ? "preset draft" : axis_title(knob);
    if (knob != "default" && knob != "reference" && knob != "preset") s.line_width = 1.5;
    fig.legend.push_back(s);
  }
  plot::Series open = styled("default", true);
  open.label = "open: bottom wall";
  open.color = {90, 90, 90};
  open.marker = plot::Marker::kCircle;
  fig.legend.push_back(open);
  const std::set<std::string> all(knobs.begin(), knobs.end());
  // The knobs the collision and gas checks depend on (Knobs::contact_key).
  const std::set<std::string> contact = {
      "dt_fraction", "stiffness", "skin", "calibrate_damping", "preset", "default", "reference"};
  const double floor_flux = 1e-4;
  const plot::Guide reference_cost{ref.cost, "cost of the reference"};

  plot::Panel flux = log_panel(
      "Saturated flux: |q\u0303 \u2212 q\u0303_ref| / q\u0303_ref", "relative flux error",
      "bars: 1 sigma (block averaging, both runs); differences inside them are not resolved");
  flux.hlines = {
      {kFluxTolerance, format("%g", 100 * kFluxTolerance) + " % (the standard preset's bound)"}};
  flux.vlines = {reference_cost};
  flux.series = series_of(
      results,
      [&](const Result& r) {
        Mark m{r.cost, std::max(std::abs(r.flux_diff), floor_flux), 0, ""};
        if (r.point->knob == "reference") m.y = NAN;
        if (std::isfinite(r.flux_diff_err) && r.flux_diff_err > 0) m.err = r.flux_diff_err;
        return m;
      },
      all);

  plot::Panel wind = log_panel(
      "Wind profile: rms of u(y) \u2212 u_ref(y) over 0-" + format("%g", kLayer) + " D above h0",
      "rms / u*", "time-averaged modified profile");
  wind.vlines = {reference_cost};
  wind.series = series_of(
      results,
      [&](const Result& r) {
        return Mark{r.cost, r.point->knob == "reference" ? NAN : r.wind_rms, 0, ""};
      },
      all);

  plot::Panel rest =
      log_panel("Restitution: |e / e_analytic \u2212 1|, averaged over contact phases",
                "relative restitution error",
                "filled: grain-grain, open: bottom wall (the wind knobs leave both unchanged)");
  rest.series = series_of(
      results,
      [&](const Result& r) {
        return Mark{r.cost, std::abs(r.contact->e_grain), 0, ""};
      },
      contact);
  for (plot::Series& s : series_of(
           results,
           [&](const Result& r) {
             return Mark{r.cost, std::abs(r.contact->e_wall), 0, ""};
           },
           contact, true, false))
    rest.series.push_back(std::move(s));

  plot::Panel energy =
      log_panel("Energy drift of an undamped gas (100 grains, " +
                    format("%g", plan.gas_contact_times) + " t_c)",
                "worst |dE / E|",
                "e = 1 at grains and walls, no gravity; depends on dt/t_c (and the overlap)");
  energy.series = series_of(
      results,
      [&](const Result& r) {
        return Mark{r.cost, r.contact->energy, 0, ""};
      },
      contact);
  fig.panels = {flux, wind, rest, energy};
  for (plot::Panel& p : fig.panels) add_pareto_front(p);
  if (const std::string error = plot::write_png(fig, path.string()); !error.empty())
    throw std::runtime_error(error);
}

}  // namespace saltation::study
