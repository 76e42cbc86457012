#include "app/sweep/locks.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <system_error>

#include "core/bed.h"
#include "core/model.h"
#include "core/provenance.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

BedLock::BedLock(const std::string& cache, const Scene& scene) {
  if (cache.empty() || scene.grains.count == 0) return;
  std::error_code ec;
  fs::create_directories(cache, ec);
  const std::string name = "bed-" + fingerprint_hex(bed_key(scene, resolve_model(scene))) + ".lock";
  fd_ = ::open((fs::path(cache) / name).c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ >= 0) ::flock(fd_, LOCK_EX);
}

BedLock::~BedLock() {
  if (fd_ >= 0) ::close(fd_);  // releases the lock
}

RunClaim::RunClaim(const fs::path& final_dir) {
  std::error_code ec;
  fs::create_directories(final_dir.parent_path(), ec);
  fd_ = ::open((final_dir.string() + ".lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  held_ = fd_ >= 0 && ::flock(fd_, LOCK_EX | LOCK_NB) == 0;
}

RunClaim::~RunClaim() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace saltation::sweep
