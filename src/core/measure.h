// What a run measures (paper Eqs. 6-7, Figs. 2-5): the flux series, the saturated flux with a
// block-averaged error bar, the settling time, and time-averaged profiles against height.
#pragma once

#include <cmath>
#include <optional>
#include <vector>

#include "core/scene.h"
#include "core/world.h"

namespace saltation {

/// One row of the time series.
struct Sample {
  double t = 0;               // s
  double theta = 0;           // Shields number in force
  double q = 0;               // kg/(m s), all mobile grains
  double q_tilde = 0;         // q / (rho_s sqrt((s-1) g D^3))
  double q_tilde_air = 0;     // the same over grains above h0 only
  int airborne = 0;           // mobile grains with centre above h0
  double h0 = 0;              // m
  double kinetic_energy = 0;  // J
};

/// Mean of a correlated series with its standard error from block averaging: the series is cut
/// into `blocks` equal blocks (the remainder at the end is left out of the error, not the mean);
/// blocks much longer than the correlation time are nearly independent. error = 0 with fewer
/// than 2 blocks.
struct BlockAverage {
  double mean = 0, error = 0;
  int blocks = 0;
};
BlockAverage block_average(const std::vector<double>& values, int blocks);

/// Saturated flux: mean of q~ over the stationary window, error from block averaging.
struct SaturatedFlux {
  double mean = 0, error = 0;  // q~ and its standard error
  double t_start = 0, t_end = 0;
  int samples = 0, blocks = 0;
};

/// Time-averaged profiles on bins of height (bin centres).
struct Profiles {
  std::vector<double> y;                // m, bin centre
  std::vector<double> u, u_log, u_tau;  // m/s
  std::vector<double> concentration;    // solid volume fraction
  std::vector<double> momentum;         // N/m^3, drag force density on the grains (x)
  double h0_mean = 0;                   // m, mean bed height over the samples
  int samples = 0;
};

/// The flux has stopped: |q~| below stop_flux and no grain above h0 (without perturbation or
/// lift it cannot restart).
inline bool flux_stopped(const Sample& s, double stop_flux) {
  return std::abs(s.q_tilde) < stop_flux && s.airborne == 0;
}
/// The time after which the flux stayed stopped to the end of the series, if it stopped.
std::optional<double> settling_time(const std::vector<Sample>& samples, double stop_flux);

/// Adds the volume of a sphere (centre height y, diameter d) to height bins [k*bin, (k+1)*bin),
/// each by the slice of the sphere it holds, so a solid fraction never exceeds what is there.
void add_sphere_volume(std::vector<double>& bins, double bin, double y, double d);

class Recorder {
 public:
  explicit Recorder(const Model& model);

  /// Appends a time-series row for the current state.
  void sample(World& world);
  /// Adds the current state to the profile averages.
  void sample_profiles(const World& world);

  const std::vector<Sample>& samples() const { return samples_; }
  /// Start of the stationary window (s).
  double window_start() const { return window_start_; }
  /// Moves the start of the stationary window (an open-ended run knows it only at its end).
  void set_window_start(double t) { window_start_ = t; }
  SaturatedFlux saturated_flux() const;
  /// The time after which the flux stayed stopped to the end of the series, if it stopped.
  std::optional<double> settling_time() const;
  /// True when the flux has been stopped for at least `window` seconds up to now.
  bool settled_for(double window) const;
  Profiles profiles() const;

  /// The evolving state, for a checkpoint (state_io.h): load() into an object built from the
  /// same model restores it exactly.
  void save(StateWriter& out) const;
  void load(StateReader& in);

 private:
  template <class Self, class Archive>
  static void transfer(Self& self, Archive& ar);
  Model model_;
  double window_start_;
  int blocks_;
  double stop_flux_;
  double bin_;
  std::vector<Sample> samples_;
  // Profile sums.
  int profile_samples_ = 0;
  double h0_sum_ = 0;
  std::vector<double> u_sum_, ulog_sum_, utau_sum_, conc_sum_, mom_sum_;
};

}  // namespace saltation
