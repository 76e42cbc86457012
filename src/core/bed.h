// The initial bed: a rough floor of frozen grains (or the bare wall) and grains.count mobile
// grains deposited at random and settled under gravity without wind. Settling is costly, so a
// settled bed is kept in a cache folder and reused when a scene asks for the same bed again.
#pragma once

#include <string>

#include "core/grains.h"
#include "core/model.h"
#include "core/scene.h"

namespace saltation {

struct BedInfo {
  bool from_cache = false;  // read from the cache instead of settled now
  std::string cache_file;   // where it was read or written ("" without a cache)
  double settle_time = 0;   // s of simulated settling (0 when read from the cache)
  long settle_steps = 0;
  std::string cache_problem;  // why a cache file was not read or not written ("" if none)
  // Wall impacts too fast for the wall's spring while the bed settled (hard-wall collisions, as
  // World counts them), and the fastest one's speed (m/s); kept in the cache with the bed.
  long wall_rescues = 0;
  double fastest_wall_rescue = 0;
};

/// The bed the scene describes, plus its explicit [[grain]] entries. cache_dir "" disables the
/// cache. Throws SceneError when the grains do not fit the domain.
Grains make_bed(const Scene& scene, const Model& model, const std::string& cache_dir,
                BedInfo* info = nullptr);

/// The parameters that define a bed, as text (its cache key).
std::string bed_key(const Scene& scene, const Model& model);

/// The folder of settled beds when none is given: $SALTATION_BED_CACHE, else
/// $XDG_CACHE_HOME/saltation/beds, else ~/.cache/saltation/beds ("" without a home: no cache).
std::string default_bed_cache();

}  // namespace saltation
