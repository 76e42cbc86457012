// The sweep's locks: a run is claimed by one holder at a time (a second sweep into the folder
// leaves it alone), and a bed of the cache is settled by one run while the others wait.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <optional>
#include <thread>

#include "app/cli_harness.h"
#include "app/sweep/locks.h"
#include "core/scene.h"

namespace fs = std::filesystem;
using saltation::sweep::BedLock;
using saltation::sweep::RunClaim;
using saltation::testing::cli::source;
using saltation::testing::cli::temp;

TEST(SweepLocks, ARunIsClaimedByOneHolderAtATime) {
  const fs::path dir = temp("locks", "claim");
  const fs::path run = dir / "runs" / "trigger" / "theta_0.1" / "seed_1";
  {
    const RunClaim first(run);
    EXPECT_TRUE(first.held());
    EXPECT_TRUE(fs::exists(run.string() + ".lock"));
    const RunClaim second(run);  // another open file: as another process would hold it
    EXPECT_FALSE(second.held());
  }
  const RunClaim again(run);  // the first let go
  EXPECT_TRUE(again.held());
  fs::remove_all(dir);
}

TEST(SweepLocks, ABedIsLockedWhileOneRunSettlesIt) {
  const fs::path cache = temp("locks", "beds");
  const saltation::Scene scene = saltation::load_scene(source("assets/scenes/test_small_bed.toml"));
  std::optional<BedLock> first;
  first.emplace(cache.string(), scene);
  std::atomic<bool> second_has_it{false};
  std::thread second([&] {
    const BedLock lock(cache.string(), scene);
    second_has_it = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_FALSE(second_has_it);
  first.reset();
  second.join();
  EXPECT_TRUE(second_has_it);
  int locks = 0;
  for (const auto& e : fs::directory_iterator(cache))
    locks += e.path().filename().string().rfind("bed-", 0) == 0 && e.path().extension() == ".lock";
  EXPECT_EQ(locks, 1);
  fs::remove_all(cache);
}

TEST(SweepLocks, NoCacheOrNoBedTakesNoLock) {
  const fs::path cache = temp("locks", "no-bed");
  saltation::Scene scene = saltation::load_scene(source("assets/scenes/test_small_bed.toml"));
  { const BedLock none("", scene); }
  scene.grains.count = 0;
  { const BedLock none(cache.string(), scene); }
  EXPECT_FALSE(fs::exists(cache));
}
