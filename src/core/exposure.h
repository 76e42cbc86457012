// The exposed cap of a grain that the bed height h0 cuts (wind.exposure; docs/model.md, "Exposed
// grains"). The wind is zero at and below h0, and h0 is the highest resting centre, so without
// this no fluid force ever reaches a resting grain, not even the part of it that sticks out into
// the flow. With it, a grain whose centre is at or below h0 and whose top is above it feels the
// drag and lift of the law, scaled by the exposed share of its frontal area and evaluated with the
// flow averaged over the exposed part.
//
// Geometry: the sphere's frontal area is the disc of radius r around its centre y, and the line
// z = h0 cuts it at h = h0 - y above the centre (0 <= h < r). The exposed segment has the area
//     A_exp = r^2 acos(h/r) - h sqrt(r^2 - h^2),   fraction f = A_exp / (pi r^2),
// and the flow over it is the mean of u(z) weighted by the chord width 2 sqrt(r^2 - (z - y)^2),
// for z from h0 to y + r (likewise u'(z) for the lift).
#pragma once

#include <array>

namespace saltation {

class WindProfile;

/// The exposed segment of a disc of radius r cut at h above its centre, with the nodes of its
/// chord-weighted mean (exposure.cpp says which quadrature and why).
struct ExposedCap {
  static constexpr int kNodes = 5;
  double fraction = 0;             // f = A_exp / (pi r^2), in [0, 1/2]
  std::array<double, kNodes> z{};  // m, heights of the nodes above the centre (in (h, r))
  std::array<double, kNodes> w{};  // weights of the chord-weighted mean (sum 1; all 0 when f = 0)
};

/// f = (r^2 acos(h/r) - h sqrt(r^2 - h^2)) / (pi r^2) for 0 <= h <= r (1/2 at h = 0, 0 at r).
double exposed_fraction(double h, double r);
/// The cap above the line h above the centre of a disc of radius r, 0 <= h < r. A cap too thin to
/// resolve (h/r rounds to 1) has f = 0 and no nodes.
ExposedCap exposed_cap(double h, double r);

/// The chord-weighted mean of profile(z) over the cap of a grain centred at y:
/// sum_k w_k profile(y + z_k).
template <class Profile>
double cap_mean(const ExposedCap& cap, double y, const Profile& profile) {
  double mean = 0;
  for (int k = 0; k < ExposedCap::kNodes; ++k) mean += cap.w[k] * profile(y + cap.z[k]);
  return mean;
}

/// What the fluid pass needs for a grain whose cap is exposed.
struct Exposure {
  double fraction = 0;  // f: the law's drag and lift are multiplied by it
  double u = 0;         // m/s, u_eff: the chord-weighted mean wind over the cap
  double dudy = 0;      // 1/s, u'_eff: the chord-weighted mean shear over the cap (for the lift)
  double centroid = 0;  // m, height of the cap's centroid (where the grain stress is tallied)
};

/// True, with the exposure, when the grain of radius r centred at y has its centre at or below
/// the wind's h0 and its top above it; false otherwise (the fluid pass treats it as without
/// the option: in the flow above h0, or buried).
bool exposure_of(double y, double r, const WindProfile& wind, Exposure& out);

}  // namespace saltation
