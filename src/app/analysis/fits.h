// Weighted least squares for the laws of the paper's figures: a general Levenberg-Marquardt
// (Marquardt's diagonal scaling) and the flux and settling-time laws fitted with it.
// Uncertainties are the square roots of the covariance diagonal, (J^T W J)^-1 scaled by
// chi^2 / dof as scipy's curve_fit does by default: the error bars of single runs (block averages)
// are only relative weights, the scatter about the fit sets the scale.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <string>
#include <vector>

namespace saltation::sweep {

struct FitResult {
  bool ok = false;
  std::string message;             // what went wrong, when !ok
  std::vector<std::string> names;  // parameter names
  Eigen::VectorXd p;               // best parameters
  Eigen::VectorXd sigma;           // 1-sigma uncertainties (NaN when dof = 0)
  Eigen::MatrixXd cov;             // covariance (scaled by chi^2/dof)
  double chi2 = 0;                 // sum of squared weighted residuals at p
  int dof = 0;                     // points - parameters
  int iterations = 0;
};

/// Model value at x and its gradient with respect to the parameters.
using CurveFn = std::function<double(double x, const Eigen::VectorXd& p, Eigen::VectorXd& grad)>;
/// Parameters the model accepts (a step that leaves them is refused).
using ValidFn = std::function<bool(const Eigen::VectorXd& p)>;

/// Sum of the squared residuals of the data about f(x, p), each over its error bar.
double weighted_chi2(const std::vector<double>& x, const std::vector<double>& y,
                     const std::vector<double>& sigma, const Eigen::VectorXd& p, const CurveFn& f);

/// Weighted least squares by Levenberg-Marquardt (Marquardt's diagonal scaling) from p.
FitResult levenberg_marquardt(const std::vector<double>& x, const std::vector<double>& y,
                              const std::vector<double>& sigma, Eigen::VectorXd p, const CurveFn& f,
                              const ValidFn& valid = {}, int max_iterations = 1000);

/// The paper's saturated flux: q~0 + A (theta - theta_c) theta^(1/2).
inline double flux_law(double theta, double q0, double a, double theta_c) {
  return q0 + a * (theta - theta_c) * std::sqrt(theta);
}

/// Fits q~0, A, theta_c (in that order). The law is linear in (q~0, A, A theta_c): the linear
/// solution starts the nonlinear fit, which then gives the covariance in the paper's parameters.
FitResult fit_flux(const std::vector<double>& theta, const std::vector<double>& q,
                   const std::vector<double>& sigma);

/// The flux law with theta_c fixed (at an onset read off the runs): q0 and A (in that order) by
/// weighted linear least squares, with uncertainties from the covariance scaled by chi2/dof as
/// in the free fit. Needs 3 points or more (NaN uncertainties with 2).
FitResult fit_flux_at(const std::vector<double>& theta, const std::vector<double>& q,
                      const std::vector<double>& sigma, double theta_c);

/// The paper's settling time: t0 [theta / (theta_c - theta)]^p, for theta < theta_c.
inline double settling_law(double theta, double t0, double theta_c, double p) {
  return t0 * std::pow(theta / (theta_c - theta), p);
}

/// Fits t0, theta_c, p (in that order), with theta_c above every theta of the data. Start: the
/// best of a scan over theta_c of the linear fit of ln t = ln t0 + p ln(theta / (theta_c - theta)).
FitResult fit_settling(const std::vector<double>& theta, const std::vector<double>& t,
                       const std::vector<double>& sigma);

}  // namespace saltation::sweep
