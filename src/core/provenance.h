// Where a result came from: the program version, the commit of the source it was built from
// ("-dirty" when the tree had uncommitted changes) and the build type, so that results of
// different builds are never mixed unknowingly. summary.json, results.csv and compare.json carry
// them.
#pragma once

#include <string>

namespace saltation {

struct Provenance {
  std::string version;     // project version (CMakeLists.txt)
  std::string commit;      // short hash, "-dirty" suffix, or "unknown"
  std::string build_type;  // Release, Debug, RelWithDebInfo, ...
};

const Provenance& provenance();

}  // namespace saltation
