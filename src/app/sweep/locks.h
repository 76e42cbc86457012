// The locks of a sweep, across threads and processes (flock, which the kernel lets go when the
// process ends, however it ends): one on a bed of the bed cache while it is settled and stored,
// and a run's claim while it is made.
#pragma once

#include <filesystem>
#include <string>

#include "core/scene.h"

namespace saltation::sweep {

/// An exclusive lock on a bed of the cache: the first run that needs a bed settles and stores it
/// while the others wait, then they read it. (Two writers of one bed would share the cache's
/// temporary file.)
class BedLock {
 public:
  /// Waits for the lock of the scene's bed in `cache` (none: no cache, or a scene without a bed).
  BedLock(const std::string& cache, const Scene& scene);
  ~BedLock();
  BedLock(const BedLock&) = delete;
  BedLock& operator=(const BedLock&) = delete;

 private:
  int fd_ = -1;
};

/// A run's claim: two sweeps into one folder share its runs instead of both making every one. A
/// lock on <run folder>.lock, held while the run is made.
class RunClaim {
 public:
  /// Tries the claim without waiting (and makes the folder's parent).
  explicit RunClaim(const std::filesystem::path& final_dir);
  ~RunClaim();
  RunClaim(const RunClaim&) = delete;
  RunClaim& operator=(const RunClaim&) = delete;
  /// False: another process is making this run.
  bool held() const { return held_; }

 private:
  int fd_ = -1;
  bool held_ = false;
};

}  // namespace saltation::sweep
