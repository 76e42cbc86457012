#include "app/analysis/fits.h"

#include <algorithm>
#include <limits>

namespace saltation::sweep {

namespace {
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
}  // namespace

double weighted_chi2(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& sigma, const Eigen::VectorXd& p, const CurveFn& f) {
  Eigen::VectorXd g(p.size());
  double chi2 = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double r = (y[i] - f(x[i], p, g)) / sigma[i];
    chi2 += r * r;
  }
  return chi2;
}

FitResult levenberg_marquardt(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& sigma, Eigen::VectorXd p, const CurveFn& f,
                              const ValidFn& valid, int max_iterations) {
  FitResult r;
  const int n = static_cast<int>(x.size()), m = static_cast<int>(p.size());
  r.dof = n - m;
  if (n < m) {
    r.message = "needs at least " + std::to_string(m) + " points (has " + std::to_string(n) + ")";
    return r;
  }
  for (double s : sigma)
    if (!(s > 0) || !std::isfinite(s)) {
      r.message = "every point needs an error bar > 0";
      return r;
    }
  auto normal = [&](const Eigen::VectorXd& q, Eigen::MatrixXd& jtj, Eigen::VectorXd& jtr) {
    jtj.setZero(m, m);
    jtr.setZero(m);
    Eigen::VectorXd g(m);
    double chi2 = 0;
    for (int i = 0; i < n; ++i) {
      const double w = 1 / (sigma[i] * sigma[i]);
      const double res = y[i] - f(x[i], q, g);
      jtj.noalias() += w * g * g.transpose();
      jtr.noalias() += w * res * g;
      chi2 += w * res * res;
    }
    return chi2;
  };
  if (valid && !valid(p)) {
    r.message = "the starting point is outside the model's domain";
    return r;
  }
  Eigen::MatrixXd jtj;
  Eigen::VectorXd jtr;
  double chi2 = normal(p, jtj, jtr);
  double lambda = 1e-3;
  int it = 0;
  bool converged = false;
  while (!converged && it < max_iterations) {
    ++it;
    bool improved = false;
    for (int tries = 0; tries < 60 && !improved; ++tries) {
      Eigen::MatrixXd a = jtj;
      for (int k = 0; k < m; ++k) a(k, k) += lambda * std::max(jtj(k, k), 1e-300);
      const Eigen::VectorXd step = a.ldlt().solve(jtr);
      const Eigen::VectorXd q = p + step;
      if (!step.allFinite() || (valid && !valid(q))) {
        lambda *= 10;
        continue;
      }
      const double c = weighted_chi2(x, y, sigma, q, f);
      if (std::isfinite(c) && c <= chi2) {
        const double drop = chi2 - c;
        const bool small_step = (step.array().abs() <= 1e-13 * (p.array().abs() + 1e-300)).all();
        p = q;
        chi2 = normal(p, jtj, jtr);
        lambda = std::max(lambda / 10, 1e-15);
        improved = true;
        if (drop <= 1e-13 * chi2 || small_step) converged = true;
      } else {
        lambda *= 10;
      }
    }
    if (!improved) converged = true;  // no step lowers chi^2: at the minimum, to rounding
  }
  r.iterations = it;
  if (!converged) {
    r.message = "did not converge in " + std::to_string(max_iterations) + " iterations";
    return r;
  }
  r.p = p;
  r.chi2 = chi2;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(jtj);
  if (!lu.isInvertible()) {
    r.message = "the parameters are not all determined by the data (singular normal matrix)";
    return r;
  }
  r.cov = lu.inverse();
  if (r.dof > 0) r.cov *= chi2 / r.dof;
  r.sigma.resize(m);
  for (int k = 0; k < m; ++k) r.sigma(k) = r.dof > 0 ? std::sqrt(r.cov(k, k)) : kNaN;
  r.ok = r.p.allFinite();
  if (!r.ok) r.message = "the fit ran off to non-finite parameters";
  return r;
}

FitResult fit_flux(const std::vector<double>& theta, const std::vector<double>& q,
                   const std::vector<double>& sigma) {
  const int n = static_cast<int>(theta.size());
  Eigen::VectorXd p0(3);
  if (n >= 3) {
    Eigen::MatrixXd a(n, 3);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double w = 1 / sigma[i];
      a(i, 0) = w;
      a(i, 1) = w * theta[i] * std::sqrt(theta[i]);
      a(i, 2) = -w * std::sqrt(theta[i]);
      b(i) = w * q[i];
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
    p0 << c(0), c(1), std::abs(c(1)) > 0 ? c(2) / c(1) : 0.0;
    if (!p0.allFinite()) p0 << 0, 1, 0;
  } else {
    p0 << 0, 1, 0;
  }
  const CurveFn f = [](double t, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double s = std::sqrt(t);
    g(0) = 1;
    g(1) = (t - p(2)) * s;
    g(2) = -p(1) * s;
    return flux_law(t, p(0), p(1), p(2));
  };
  FitResult r = levenberg_marquardt(theta, q, sigma, p0, f);
  r.names = {"q0", "A", "theta_c"};
  return r;
}

FitResult fit_flux_at(const std::vector<double>& theta, const std::vector<double>& q,
                      const std::vector<double>& sigma, double theta_c) {
  FitResult r;
  r.names = {"q0", "A"};
  const int n = static_cast<int>(theta.size());
  if (n < 2) {
    r.message = "needs 2 or more points (has " + std::to_string(n) + ")";
    return r;
  }
  Eigen::MatrixXd a(n, 2);
  Eigen::VectorXd b(n);
  for (int i = 0; i < n; ++i) {
    const double w = 1 / sigma[i];
    a(i, 0) = w;
    a(i, 1) = w * (theta[i] - theta_c) * std::sqrt(theta[i]);
    b(i) = w * q[i];
  }
  const Eigen::MatrixXd ata = a.transpose() * a;
  r.p = ata.ldlt().solve(a.transpose() * b);
  r.chi2 = (a * r.p - b).squaredNorm();
  r.dof = n - 2;
  const double scale = r.dof > 0 ? r.chi2 / r.dof : std::numeric_limits<double>::quiet_NaN();
  r.cov = ata.inverse() * scale;
  r.sigma = r.cov.diagonal().cwiseSqrt();
  r.ok = r.p.allFinite();
  if (!r.ok) r.message = "singular: the points do not fix q0 and A";
  return r;
}

FitResult fit_settling(const std::vector<double>& theta, const std::vector<double>& t,
                       const std::vector<double>& sigma) {
  const int n = static_cast<int>(theta.size());
  FitResult fail;
  fail.names = {"t0", "theta_c", "p"};
  if (n < 3) {
    fail.message = "needs at least 3 points (has " + std::to_string(n) + ")";
    return fail;
  }
  const double top = *std::max_element(theta.begin(), theta.end());
  const CurveFn f = [](double th, const Eigen::VectorXd& p, Eigen::VectorXd& g) {
    const double v = settling_law(th, p(0), p(1), p(2));
    g(0) = std::pow(th / (p(1) - th), p(2));
    g(1) = -p(2) * v / (p(1) - th);
    g(2) = v * std::log(th / (p(1) - th));
    return v;
  };
  const ValidFn valid = [top](const Eigen::VectorXd& p) {
    return p(1) > top * (1 + 1e-12) && p(0) > 0;
  };
  Eigen::VectorXd best(3);
  double best_chi2 = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 400; ++k) {
    const double tc = top * std::pow(10.0, 1e-4 + 1.0 * k / 400);  // top (1 + 2e-4) .. 10 top
    Eigen::MatrixXd a(n, 2);
    Eigen::VectorXd b(n);
    for (int i = 0; i < n; ++i) {
      const double w = t[i] / sigma[i];  // sigma of ln t is sigma / t
      a(i, 0) = w;
      a(i, 1) = w * std::log(theta[i] / (tc - theta[i]));
      b(i) = w * std::log(t[i]);
    }
    const Eigen::VectorXd c = a.colPivHouseholderQr().solve(b);
    Eigen::VectorXd p(3);
    p << std::exp(c(0)), tc, c(1);
    if (!p.allFinite()) continue;
    const double chi2 = weighted_chi2(theta, t, sigma, p, f);
    if (chi2 < best_chi2) best_chi2 = chi2, best = p;
  }
  if (!std::isfinite(best_chi2)) {
    fail.message = "no starting point";
    return fail;
  }
  FitResult r = levenberg_marquardt(theta, t, sigma, best, f, valid);
  r.names = fail.names;
  return r;
}

}  // namespace saltation::sweep
