// The results of the accuracy study per point: its runs combined over the seeds, compared with
// the reference (flux and wind) and, for the skin, with the default bit for bit; and how a
// point's knob value is shown and sorted.
#pragma once

#include <cmath>
#include <map>
#include <string>
#include <vector>

#include "app/study/grid.h"
#include "app/study/measurements.h"

namespace saltation::study {

constexpr double kFluxTolerance = 0.03;  // the standard preset: flux within 3% of the reference
constexpr double kLayer = 30;            // D_mean above h0: the layer of the wind-profile error

struct Result {
  const Point* point = nullptr;
  const ContactCheck* contact = nullptr;
  std::vector<const FluxRun*> runs;
  bool failed = false;
  std::string error;
  double q = NAN, q_err = NAN;
  std::vector<double> u;  // mean over seeds
  double h0 = 0, bin = 0, u_star = 0, d_mean = 0, dt_over_tc = 0;
  double cpu_per_s = NAN, wall_per_s = NAN, ps_per_cpu = NAN, ps_per_wall = NAN;  // whole runs
  double cost = NAN, speed = NAN;  // fastest block: s per simulated s, particle-steps per s
  double flux_diff = NAN, flux_diff_err = NAN, wind_rms = NAN;
  int identical = -1;  // skin points: 1 when every series equals the default's bit for bit
};

/// Every point's result, in the order of the points: from its flux runs (a preset with the
/// numerics of another point takes that point's) and its collision and gas check (checks, by
/// the points' contact_key()), compared with the reference; the skin points also with the
/// default (identical).
std::vector<Result> results_of(const std::vector<Point>& points, const std::vector<FluxRun>& runs,
                               const std::map<std::string, ContactCheck>& checks);

/// The result of the point with this knob (and label, when given); nullptr when none.
const Result* find_result(const std::vector<Result>& results, const std::string& knob,
                          const std::string& label = "");

/// Whether a point's saturated flux is shown to be within kFluxTolerance of the reference: with
/// its error bar, |flux difference| + its standard error <= the tolerance.
bool within_tolerance(const Result& r);

/// The value of one knob of a point, as shown ("1/20", "1e5", "10", "0.001", "0.3", "0.25").
std::string knob_text(const Knobs& k, const std::string& knob);
/// The value of the point's own knob, as shown (its label for default, reference, presets).
std::string value_text(const Result& r);
/// The value of one knob of a point, to sort the points of an axis by.
double knob_value(const Result& r, const std::string& knob);

}  // namespace saltation::study
