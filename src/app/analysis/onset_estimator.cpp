#include "app/analysis/onset_estimator.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/text.h"

namespace saltation::sweep {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kSigmas = 2;   // significance of a verdict
constexpr double kFitSpan = 2;  // the line reads the living theta up to 2 theta_alive
constexpr int kMinPoints = 3;
// s after the target a run must live to give a live flux with an error bar (LiveWindow: skip
// 0.5 + two blocks of 0.5 + tail 0.5).
constexpr double kShortLife = 2.0;

}  // namespace

LiveOnset live_onset(std::vector<LivePoint> points) {
  LiveOnset o;
  std::sort(points.begin(), points.end(),
            [](const LivePoint& a, const LivePoint& b) { return a.theta < b.theta; });
  auto alive = [](const LivePoint& p) {
    return p.live_runs > 0 && std::isfinite(p.q) && std::isfinite(p.error) && p.error > 0;
  };
  // The living theta: the block at the top of the grid in which every theta lived. A theta that
  // lived below one where every run died is a lucky run, not the onset.
  std::size_t first = points.size();
  for (std::size_t i = points.size(); i-- > 0;) {
    if (points[i].runs == 0) continue;
    if (!alive(points[i])) break;
    first = i;
  }
  if (first == points.size()) {
    o.message = "no theta with a live flux";
    return o;
  }
  o.theta_alive = points[first].theta;
  o.q_alive = points[first].q;
  o.q_alive_error = points[first].error;
  o.jump_upper = o.q_alive + kSigmas * o.q_alive_error;
  // Dead: no usable live flux, and lifetimes surely shorter than a live window needs.
  for (std::size_t i = first; i-- > 0;)
    if (points[i].runs > 0 && !alive(points[i]) && points[i].tau_hi < kShortLife) {
      o.theta_dead = points[i].theta;
      break;
    }
  // The line through the lowest living theta.
  std::vector<const LivePoint*> fit;
  for (std::size_t i = first; i < points.size(); ++i)
    if (alive(points[i]) &&
        (points[i].theta <= kFitSpan * o.theta_alive || static_cast<int>(fit.size()) < kMinPoints))
      fit.push_back(&points[i]);
  o.points = static_cast<int>(fit.size());
  if (o.points < kMinPoints) {
    o.message = "needs a live flux at " + std::to_string(kMinPoints) + " or more theta (has " +
                std::to_string(o.points) + ")";
    return o;
  }
  const int n = o.points;
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const double w = 1 / fit[i]->error;
    a(i, 0) = w;
    a(i, 1) = w * fit[i]->theta;
    b(i) = w * fit[i]->q;
  }
  const Eigen::Matrix2d ata = a.transpose() * a;
  const Eigen::Vector2d c = ata.ldlt().solve(a.transpose() * b);
  o.chi2 = (a * c - b).squaredNorm();
  o.dof = n - 2;
  // The error bars set the scale unless the scatter about the line is larger (never smaller: with
  // a few points a small chi2 would shrink the errors by chance).
  const Eigen::Matrix2d cov = ata.inverse() * std::max(1.0, o.chi2 / o.dof);
  o.slope = c(1);
  o.slope_error = std::sqrt(cov(1, 1));
  if (!(o.slope > 0)) {
    o.message = "the live flux does not rise with theta near the onset";
    return o;
  }
  o.theta_zero = -c(0) / c(1);
  const Eigen::Vector2d g0(-1 / c(1), c(0) / (c(1) * c(1)));
  o.theta_zero_error = std::sqrt(g0.dot(cov * g0));
  if (!std::isfinite(o.theta_dead)) {
    o.message =
        "no theta below the living ones without a live run: the grid does not reach below "
        "the onset";
    return o;
  }
  const LivePoint& lowest = points[first];
  o.one_grain =
      std::isfinite(lowest.airborne) && lowest.airborne > 0 ? lowest.q / lowest.airborne : kNaN;
  const Eigen::Vector2d gd(1, o.theta_dead);
  o.q_dead = c(0) + c(1) * o.theta_dead;
  o.q_dead_error = std::sqrt(gd.dot(cov * gd));
  o.n_dead = o.q_dead / o.one_grain;
  const double mid = 0.5 * (o.theta_dead + o.theta_alive);
  const Eigen::Vector2d gm(1, mid);
  const double spread = o.slope * (o.theta_alive - o.theta_dead) / std::sqrt(12.0);
  o.q_stop = c(0) + c(1) * mid;
  o.q_stop_error = std::sqrt(gm.dot(cov * gm) + spread * spread);
  o.grid_spread = spread;
  o.verdict = (o.theta_zero - o.theta_alive) / o.theta_zero_error >= kSigmas
                  ? OnsetVerdict::kMisfit
                  : OnsetVerdict::kMeasured;
  return o;
}

std::string live_onset_verdict(const LiveOnset& o) {
  char buf[512];
  switch (o.verdict) {
    case OnsetVerdict::kCannotTell:
      return "cannot tell: " + o.message;
    case OnsetVerdict::kMisfit:
      std::snprintf(buf, sizeof buf,
                    "the line misfits: it reaches 0 at theta_0 = %s, above theta_alive = %g where "
                    "saltation lived",
                    format_plus_minus(o.theta_zero, o.theta_zero_error).c_str(), o.theta_alive);
      return buf;
    case OnsetVerdict::kMeasured:
      std::snprintf(buf, sizeof buf,
                    "saltation stops between theta = %g and %g; the live flux, %s at %g, "
                    "extrapolates to %s at %g (%.1f grains' flux) and to 0 at theta_0 = %s: any "
                    "jump is below %.2g",
                    o.theta_dead, o.theta_alive,
                    format_plus_minus(o.q_alive, o.q_alive_error).c_str(), o.theta_alive,
                    format_plus_minus(o.q_dead, o.q_dead_error).c_str(), o.theta_dead, o.n_dead,
                    format_plus_minus(o.theta_zero, o.theta_zero_error).c_str(), o.jump_upper);
      return buf;
  }
  return "";
}

nlohmann::json live_onset_json(const LiveOnset& o) {
  static const char* const kNames[] = {"cannot_tell", "measured", "misfit"};
  nlohmann::json j;
  j["verdict"] = kNames[static_cast<int>(o.verdict)];
  j["sentence"] = live_onset_verdict(o);
  j["theta_dead"] = o.theta_dead;
  j["theta_alive"] = o.theta_alive;
  j["points"] = o.points;
  j["slope"] = {{"value", o.slope}, {"uncertainty", o.slope_error}};
  j["theta_zero"] = {{"value", o.theta_zero}, {"uncertainty", o.theta_zero_error}};
  j["chi2"] = o.chi2;
  j["dof"] = o.dof;
  j["one_grain_flux"] = o.one_grain;
  j["q_tilde_at_theta_alive"] = {{"value", o.q_alive}, {"uncertainty", o.q_alive_error}};
  j["q_tilde_dead"] = {{"value", o.q_dead}, {"uncertainty", o.q_dead_error}};
  j["grains_dead"] = o.n_dead;
  j["q_tilde_stop"] = {{"value", o.q_stop}, {"uncertainty", o.q_stop_error}};
  j["jump_upper_bound"] = o.jump_upper;
  j["method"] =
      "line q~ = a (theta - theta_0) through the live flux (runs from established saltation; q~ "
      "while alive) of the lowest living theta up to 2 theta_alive (at least 3), weighted least "
      "squares, covariance scaled by max(1, chi2/dof); q_tilde_dead is the line at theta_dead, the "
      "highest theta below theta_alive at which no run lived (a lower bound on a jump only when "
      "the jump's flux is many grains: a small population dies by chance above theta_c), "
      "grains_dead the same in units of one airborne grain's flux (q~ / airborne at theta_alive)";
  return j;
}

namespace {

// P(chi^2_k >= x): closed forms of the regularized upper incomplete gamma at k / 2.
double chi2_probability(double x, int k) {
  if (k <= 0) return kNaN;
  const double y = 0.5 * x;
  double sum = 0;
  if (k % 2 == 0) {
    double term = 1;
    for (int i = 0; i < k / 2; ++i) sum += term, term *= y / (i + 1);
    return std::exp(-y) * sum;
  }
  for (int i = 1; i <= (k - 1) / 2; ++i) sum += std::pow(y, i - 0.5) / std::tgamma(i + 0.5);
  return std::erfc(std::sqrt(y)) + std::exp(-y) * sum;
}

}  // namespace

FiniteSizeOnset finite_size_onset(const std::vector<BoxOnset>& boxes) {
  FiniteSizeOnset f;
  f.boxes = static_cast<int>(boxes.size());
  if (f.boxes < 2) {
    f.message = "needs 2 or more boxes (has " + std::to_string(f.boxes) + ")";
    return f;
  }
  double w0 = boxes.front().width;
  for (const BoxOnset& b : boxes) {
    if (!(b.error > 0) || !std::isfinite(b.q_stop) || !(b.width > 0)) {
      f.message = "every box needs a finite q~_stop with an error > 0";
      return f;
    }
    w0 = std::min(w0, b.width);
  }
  // q = c x with x = 1 (jump) or w0 / w (continuous): c = sum(x q / s^2) / sum(x^2 / s^2).
  auto fit = [&](auto shape, double& c, double& c_error, double& chi2) {
    double sxx = 0, sxq = 0;
    for (const BoxOnset& b : boxes) {
      const double x = shape(b.width), w = 1 / (b.error * b.error);
      sxx += w * x * x;
      sxq += w * x * b.q_stop;
    }
    c = sxq / sxx;
    c_error = 1 / std::sqrt(sxx);
    chi2 = 0;
    for (const BoxOnset& b : boxes) {
      const double r = (b.q_stop - c * shape(b.width)) / b.error;
      chi2 += r * r;
    }
  };
  fit([](double) { return 1.0; }, f.jump_c, f.jump_c_error, f.jump_chi2);
  fit([w0](double w) { return w0 / w; }, f.continuous_c, f.continuous_c_error, f.continuous_chi2);
  double grid = 0;
  for (const BoxOnset& b : boxes) grid = std::max(grid, b.grid_spread);
  f.jump_sigma = std::sqrt(f.jump_c_error * f.jump_c_error + grid * grid);
  f.jump_bound = f.jump_c + 2 * f.jump_sigma;
  const int dof = f.boxes - 1;
  const double kDelta = 4, kFits = 0.01;
  if (f.continuous_chi2 + kDelta <= f.jump_chi2 && chi2_probability(f.continuous_chi2, dof) > kFits)
    f.verdict = FiniteSizeVerdict::kContinuous;
  else if (f.jump_chi2 + kDelta <= f.continuous_chi2 &&
           chi2_probability(f.jump_chi2, dof) > kFits && f.jump_c >= 3 * f.jump_sigma)
    f.verdict = FiniteSizeVerdict::kJump;
  else
    f.message = "neither law is preferred by a chi2 difference of 4 while fitting";
  return f;
}

std::string finite_size_verdict(const FiniteSizeOnset& f) {
  char buf[512];
  // "Continuous" is what these boxes show, not an exclusion of a jump: a jump whose flux is a few
  // grains in them dies by chance the same way (test_onset_estimator.cpp); the bound says how
  // large a jump can still hide.
  const char* what = f.verdict == FiniteSizeVerdict::kContinuous
                         ? "continuous in these boxes (a smaller jump looks the same)"
                     : f.verdict == FiniteSizeVerdict::kJump ? "a jump"
                                                             : "not yet known";
  if (f.boxes < 2 || !std::isfinite(f.jump_chi2)) return std::string(what) + ": " + f.message;
  std::snprintf(buf, sizeof buf,
                "%s: chi2 %.1f for the same flux in every box (a jump, q~ = %s) against %.1f for "
                "the same number of grains (continuous) over %d boxes; any jump is below %.2g",
                what, f.jump_chi2, format_plus_minus(f.jump_c, f.jump_c_error).c_str(),
                f.continuous_chi2, f.boxes, f.jump_bound);
  return buf;
}

nlohmann::json finite_size_json(const FiniteSizeOnset& f) {
  static const char* const kNames[] = {"not_yet_known", "continuous", "jump"};
  nlohmann::json j;
  j["verdict"] = kNames[static_cast<int>(f.verdict)];
  j["sentence"] = finite_size_verdict(f);
  j["boxes"] = f.boxes;
  j["jump_law"] = {{"c", f.jump_c}, {"uncertainty", f.jump_c_error}, {"chi2", f.jump_chi2}};
  j["jump_bound"] = f.jump_bound;
  j["jump_sigma_with_grid"] = f.jump_sigma;
  j["continuous_law"] = {
      {"c", f.continuous_c}, {"uncertainty", f.continuous_c_error}, {"chi2", f.continuous_chi2}};
  j["method"] =
      "q~_stop of each box (the live-flux line at the middle of the onset bracket, with the "
      "bracket's spread in its error) fitted by q~ = c (jump: the same flux per width) and by q~ = "
      "c w0 / w (continuous: the "
      "same number of grains); the verdict names a law whose chi2 is lower by 4 or more and "
      "whose chi2 probability is above 1% (a jump also needs c >= 3 sigma with the grid's spread "
      "counted once); continuous means continuous in these boxes, where a jump below jump_bound "
      "whose flux is a few grains dies by chance the same way";
  return j;
}

}  // namespace saltation::sweep
