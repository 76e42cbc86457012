#include "app/sweep/figure_common.h"

#include <algorithm>
#include <cstdio>

#include "app/analysis/fits.h"
#include "core/text.h"

namespace saltation::sweep {

BranchStyle style(const std::string& branch) {
  if (branch == "trigger") return {{200, 35, 35, 255}, plot::Marker::kCircle};
  if (branch == "perturbation") return {{25, 140, 45, 255}, plot::Marker::kTriangle};
  if (branch == "lift") return {{35, 75, 205, 255}, plot::Marker::kSquare};
  if (branch == "down") return {{135, 55, 165, 255}, plot::Marker::kDiamond};
  return {{90, 90, 90, 255}, plot::Marker::kCircle};
}

std::string branch_title(const std::string& b) {
  if (b == "trigger") return "trigger only";
  if (b == "perturbation") return "perturbation";
  if (b == "lift") return "lift";
  if (b == "down") return "down (from saltation)";
  if (b == "restart") return "restart (one perturbation of a bed at rest)";
  return b;
}

std::string theta_text(double theta) {
  return format("%g", theta);
}

void note(const FigureOptions& o, const std::string& msg) {
  if (!o.quiet) std::fprintf(stderr, "saltation figures: %s\n", msg.c_str());
}

plot::Series flux_fit_curve(const Eigen::VectorXd& p, double theta_max, plot::Color color) {
  plot::Series curve = plot::fit_curve(color);
  const double t0 = std::max(p(2), 1e-9);
  for (int k = 0; k <= 200; ++k) {
    const double t = t0 + (theta_max - t0) * k / 200.0;
    curve.x.push_back(t);
    curve.y.push_back(flux_law(t, p(0), p(1), p(2)));
  }
  return curve;
}

void save_png(plot::Figure fig, const std::filesystem::path& path, const FigureOptions& o) {
  if (!o.png) return;
  // Room for the captions under single panels.
  if (fig.panels.size() == 1) fig.panel_height += 25 * static_cast<int>(fig.panels[0].notes.size());
  const std::string err = plot::write_png(fig, path.string());
  if (!err.empty()) note(o, path.filename().string() + ": " + err);
}

void add_flux_point(const Cell& c, plot::Series& kept, plot::Series& stopped) {
  if (c.sustained > 0) {
    kept.x.push_back(c.theta);
    kept.y.push_back(c.q_mean);
    kept.yerr.push_back(c.q_err);
  }
  if (c.sustained < c.runs - c.failed) {
    stopped.x.push_back(c.theta);
    stopped.y.push_back(0);
  }
}

}  // namespace saltation::sweep
