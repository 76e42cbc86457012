// Drag laws, written as C_d |v_r| so that nothing divides by |v_r| (finite and exact at v_r = 0).
// The drag acceleration of a grain is -(3 rho_a / (4 rho_s D)) C_d|v_r| v_r (paper Eq. 2).
#pragma once

#include <cmath>
#include <cstdint>
#include <cstring>

#include "core/scene.h"

namespace saltation {

/// Cube root of x >= 0 to within 8 ulp, 2e-15 relative (checked against std::cbrt in the tests);
/// 0 for x <= 0.
/// A first guess from the high word (fdlibm's hx/3 + B1, about 5%) and three Halley steps
/// (cubic convergence: 5% -> 1e-4 -> 1e-12 -> rounding). Branch-free, so the drag pass
/// vectorizes; several times faster than libm's cbrt, which dominated that pass.
inline double cbrt_nonneg(double x) {
  std::uint64_t bits;
  std::memcpy(&bits, &x, sizeof bits);
  const std::uint64_t hi = bits >> 32;
  bits = (((hi * 0xAAAAAAABULL) >> 33) + 715094163ULL) << 32;  // hi / 3 + B1, as 32-bit lanes
  double y;
  std::memcpy(&y, &bits, sizeof y);
  auto halley = [x](double v) {
    const double v3 = v * v * v;
    return v * (v3 + 2.0 * x) / (2.0 * v3 + x);
  };
  y = halley(halley(halley(y)));  // written out: a loop here kept the pass from vectorizing
  return x > 0.0 ? y : 0.0;
}

/// Cheng (1997), paper Eq. 3: C_d = ((32/Re)^(2/3) + 1)^(3/2) with Re = rho_a |v_r| D_mean / mu.
struct ChengDrag {
  double a;  // (32 mu / (rho_a D_mean))^(2/3), m^(2/3) s^(-2/3)
  ChengDrag(double rho_a, double mu, double d_mean)
      : a(std::cbrt(std::pow(32.0 * mu / (rho_a * d_mean), 2.0))) {}
  /// C_d |v_r| in m/s for a relative speed vr (m/s).
  double cd_v(double vr) const { return cd_v2(vr * vr); }
  /// The same from the squared relative speed (saves a square root in the step).
  double cd_v2(double vr2) const {
    const double s = a + cbrt_nonneg(vr2);
    return s * std::sqrt(s);
  }
};

/// Schiller-Naumann form quoted by Durst et al. (1984): C_d = (24/Re)(1 + 0.15 Re^0.687) for
/// Re < 1000, 0.44 above.
struct DurstDrag {
  double nu_d;    // mu / (rho_a D_mean), m/s
  DurstDrag(double rho_a, double mu, double d_mean) : nu_d(mu / (rho_a * d_mean)) {}
  double cd_v2(double vr2) const { return cd_v(std::sqrt(vr2)); }
  double cd_v(double vr) const {
    const double re = vr / nu_d;
    if (re >= 1000.0) return 0.44 * vr;
    return 24.0 * nu_d * (1.0 + 0.15 * std::pow(re, 0.687));
  }
};

/// C_d |v_r| for the scene's law (slow path for measurements and tests; the step uses the
/// structs above directly).
double drag_cd_v(DragLaw law, double rho_a, double mu, double d_mean, double vr);

/// Terminal fall speed (m/s) of a grain of diameter d in still air under gravity g, from
/// (3 rho_a / (4 rho_s d)) C_d|v| v = g solved by bisection (used to check the drag laws).
double terminal_speed(DragLaw law, double rho_a, double mu, double d_mean, double rho_s, double d,
                      double g);

}  // namespace saltation
