#include "core/exposure.h"

#include <cmath>

#include "core/wind.h"

namespace saltation {

namespace {

// The quadrature of the chord-weighted mean. With z - y = r cos(phi), phi from 0 (the top) to
// alpha = acos(h/r) (the cut line z = h0), the chord-weighted integral is
//     int_{h0}^{y+r} F(z) 2 sqrt(r^2 - (z - y)^2) dz
//         = int_0^alpha F(y + r cos phi) 2 r^2 sin^2 phi dphi
//         = 4 r^2 alpha int_0^1 F(y + r cos phi) sin^2 phi t dt     with phi = alpha (1 - t^2).
// Why this form: in z the weight has a square-root zero at the top, which Gauss-Legendre resolves
// poorly; in phi it is sin^2, smooth. The t^2 crowds the nodes towards the cut line, where the
// wind rises from 0 over the roughness length y0 (D_mean/30 by default) and the shear u' = u_tau /
// (kappa (z - h0 + y0)) peaks. Why 5 Gauss-Legendre nodes in t: against a converged integral of the
// log profile, for r from D/4 to 3D/4 and h from 0 to 0.99 r at y0 = D/30, u_eff is within 3e-4
// and u'_eff within 6e-3 (4 nodes: 3e-3 and 1.1e-2; 5 nodes of plain Gauss-Legendre in z: 1.4e-3
// and 2e-2; at y0 = D/100 these 5 nodes give 6e-4 and 9e-3). The weights are normalised by their
// own sum, so a uniform wind averages to itself (to rounding).
// Gauss-Legendre on [0, 1]: t_k = (1 + x_k)/2, W_k = w_k/2 from the nodes x_k and weights w_k
// on [-1, 1].
constexpr std::array<double, ExposedCap::kNodes> kT = {
    0.5 * (1 - 0.9061798459386640), 0.5 * (1 - 0.5384693101056831), 0.5,
    0.5 * (1 + 0.5384693101056831), 0.5 * (1 + 0.9061798459386640)};
constexpr std::array<double, ExposedCap::kNodes> kW = {
    0.5 * 0.2369268850561891, 0.5 * 0.4786286704993665, 0.5 * 0.5688888888888889,
    0.5 * 0.4786286704993665, 0.5 * 0.2369268850561891};

}  // namespace

double exposed_fraction(double h, double r) {
  const double q = h / r;
  if (!(q < 1)) return 0.0;
  // (1 - q)(1 + q) rather than 1 - q^2: for a thin cap (q -> 1) the difference below cancels
  // to f ~ (1 - q)^(3/2), and 1 - q is exact there.
  return (std::acos(q) - q * std::sqrt((1 - q) * (1 + q))) / M_PI;
}

ExposedCap exposed_cap(double h, double r) {
  ExposedCap cap;
  const double q = h / r;
  if (!(q < 1)) return cap;  // nothing above the line
  const double alpha = std::acos(q);
  double sum = 0;
  for (int k = 0; k < ExposedCap::kNodes; ++k) {
    const double c = std::cos(alpha * (1 - kT[k] * kT[k]));
    cap.z[k] = r * c;
    cap.w[k] = (1 - c) * (1 + c) * kT[k] * kW[k];  // sin^2(phi) t W, from the cosine alone
    sum += cap.w[k];
  }
  // A guard against 0/0 should every cosine round to 1 (alpha ~ 1e-8 at h/r = 1 - 2^-53, the
  // thinnest cap, still resolves): then no cap at all.
  if (!(sum > 0)) return ExposedCap{};
  for (double& w : cap.w) w /= sum;
  cap.fraction = exposed_fraction(h, r);
  return cap;
}

bool exposure_of(double y, double r, const WindProfile& wind, Exposure& out) {
  const double h0 = wind.h0();
  if (!(y <= h0 && y + r > h0)) return false;
  const ExposedCap cap = exposed_cap(h0 - y, r);
  out.fraction = cap.fraction;
  out.u = cap_mean(cap, y, [&](double z) { return wind.u(z); });
  out.dudy = cap_mean(cap, y, [&](double z) { return wind.dudy(z); });
  // The cap's centroid by the same nodes (a linear profile's mean is its value there); a cap
  // without nodes is the line z = h0 itself.
  out.centroid = cap.fraction > 0 ? y + cap_mean(cap, 0.0, [](double z) { return z; }) : h0;
  return true;
}

}  // namespace saltation
