// A plain copy of the state a sink (renderer, recorder, live view) needs, taken at a frame time.
// It owns its data, so the simulation can go on while a sink works on it in another thread.
#pragma once

#include <string>
#include <vector>

namespace saltation {

struct Snapshot {
  long frame = 0;         // index of the frame (0, 1, 2, ...)
  double t = 0;           // s, simulated time
  double theta = 0;       // Shields number in force
  double u_star = 0;      // m/s
  double u_star_max = 0;  // m/s, the largest u* of the run so far planned (0: unknown, use u_star)
  double q_tilde = 0;     // dimensionless flux at t
  double h0 = 0;          // m, bed height
  double width = 0;       // m, domain width (periodic in x)
  double height = 0;      // m, domain height
  double d_mean = 0;      // m
  std::string caption;    // the scene's caption in force (caption_at); "" draws none

  // Grains (floor grains included; `fixed` marks them). Positions in m, velocities in m/s.
  std::vector<float> x, y, vx, vy, d;
  std::vector<unsigned char> fixed;

  // Profiles on a height grid (empty when the scene has no wind).
  std::vector<float> profile_y;      // m, node heights
  std::vector<float> wind_u;         // m/s, wind in force (with feedback when it is on)
  std::vector<float> wind_u_log;     // m/s, unmodified log profile at the same h0
  std::vector<float> concentration;  // solid volume fraction per node (instantaneous)
  std::vector<float> momentum;       // N/m^3, drag force density on grains (instantaneous)
};

}  // namespace saltation
