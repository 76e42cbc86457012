// The live status line's speed: simulated seconds and steps per wall second over a window.
#include <gtest/gtest.h>

#include <thread>

#include "app/live/rate_meter.h"

using saltation::live::RateMeter;

TEST(RateMeter, NoFigureBeforeAQuarterSecondThenTheRatesOverTheWindow) {
  RateMeter m;
  m.restart(1.0, 100);
  m.update(1.5, 600);  // at once: the window is too short
  EXPECT_EQ(m.rate(), -1);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  m.update(4.0, 3100);  // 3 simulated s and 3000 steps in 0.3 s (up to a second on a busy machine)
  EXPECT_GT(m.rate(), 3.0);
  EXPECT_LE(m.rate(), 3.0 / 0.3);
  EXPECT_NEAR(m.steps_per_second() / m.rate(), 1000.0, 1e-9);
  m.update(5.0, 4100);  // a new window has begun: too short again, the figures stay
  EXPECT_LE(m.rate(), 3.0 / 0.3);
}
