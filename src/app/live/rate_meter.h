// How fast a live session runs against the wall clock, for its status line: simulated seconds
// and steps per wall second, over windows of at least a second (the first after a quarter), so
// that the figure reads steadily. The terminal view and the web page both show it.
#pragma once

#include <chrono>

namespace saltation::live {

class RateMeter {
 public:
  using Clock = std::chrono::steady_clock;

  /// Starts a new window now (at the start, and after a pause: paused time is not running time).
  void restart(double sim_time, long steps) {
    mark_ = Clock::now();
    sim_mark_ = sim_time;
    steps_mark_ = static_cast<double>(steps);
  }
  /// Closes the window when it is long enough.
  void update(double sim_time, long steps) {
    const auto now = Clock::now();
    const double wall = std::chrono::duration<double>(now - mark_).count();
    if (wall >= 1.0 || (rate_ < 0 && wall > 0.25)) {
      rate_ = (sim_time - sim_mark_) / wall;
      steps_per_second_ = (static_cast<double>(steps) - steps_mark_) / wall;
      restart(sim_time, steps);
    }
  }
  /// Simulated seconds per wall second; -1 before the first window closes.
  double rate() const { return rate_; }
  double steps_per_second() const { return steps_per_second_; }

 private:
  Clock::time_point mark_ = Clock::now();
  double sim_mark_ = 0, steps_mark_ = 0;
  double rate_ = -1, steps_per_second_ = 0;
};

}  // namespace saltation::live
