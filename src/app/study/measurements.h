// What the accuracy study measures at a point of its grid: flux runs of the scene (the saturated
// flux, the wind profile, the cost of a step), and the collision and gas checks (restitution of
// a two-grain and a wall collision, averaged over the contact phases; the energy drift of an
// undamped gas). The cost is the CPU time of the thread that ran it (robust on a shared
// machine); its wall time is kept beside it.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "app/study/grid.h"

namespace saltation::study {

struct FluxRun {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  bool failed = false;
  std::string error;
  double q = NAN, q_err = NAN;  // saturated q~ and its block-averaged error
  std::vector<double> series;   // q~ of every time-series row (for bit-identity)
  std::vector<double> u;        // time-averaged wind per profile bin (m/s)
  double bin = 0, h0 = 0, u_star = 0, d_mean = 0;
  double cpu = 0, wall = 0, t_end = 0, particle_steps = 0;
  double dt_over_tc = 0, dt = 0;
  double step_seconds = NAN;  // the fastest timed block after the run, per step
  double mobile = 0;
};

/// One flux run of point p (number `index`) with this seed, in a folder under tmp that it removes;
/// a failure is kept in the result (failed, error), not thrown. Runs that need the same bed from
/// bed_cache wait for the first to settle it.
FluxRun flux_run(const std::string& scene_path, const Plan& plan, const Point& p, std::size_t index,
                 std::uint64_t seed, const std::string& bed_cache,
                 const std::filesystem::path& tmp);

constexpr int kPhases = 16;  // contact-start phases averaged over

/// What the collision and gas checks take of the study's scene: its grains' size and density and
/// its contact law (damping, mass, the restitutions where it gives them); the rest is theirs (no
/// gravity, a 40 D box, the gas undamped) or the point's (dt/t_c, stiffness, skin).
struct SceneContacts {
  double d_mean = 200e-6;                 // m
  std::vector<std::string> sets;          // grains.density, contact.damping, contact.mass
  std::vector<std::string> restitutions;  // contact.restitution, contact.wall_restitution

  static SceneContacts of(const Scene& scene);
};

struct ContactCheck {
  std::string key;
  SceneContacts scene;
  std::vector<std::string> sets;  // run.dt_fraction, contact.stiffness, run.skin
  double e_grain = NAN,
         e_grain_spread = NAN;  // mean over phases of e/e_analytic - 1; max |single - 1|
  double e_wall = NAN, e_wall_spread = NAN;
  double energy = NAN;  // worst |dE/E| of the undamped gas
  double cpu = 0;
  std::string error;
};

/// The collision and gas checks of c.scene and c.sets (the set-ups of
/// tests/core/test_contacts.cpp), the gas for `contact_times` contact times; a failure is kept in
/// c.error.
void contact_checks(ContactCheck& c, double contact_times);

}  // namespace saltation::study
