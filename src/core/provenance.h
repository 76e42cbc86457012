// Where a result came from: the program version, the commit of the source it was built from
// ("-dirty" when the tree had uncommitted changes) and the build type, so that results of
// different builds are never mixed unknowingly. summary.json, results.csv and compare.json carry
// them.
#pragma once

#include <cstdint>
#include <string>

namespace saltation {

struct Provenance {
  std::string version;     // project version (CMakeLists.txt)
  std::string commit;      // short hash, "-dirty" suffix, or "unknown"
  std::string build_type;  // Release, Debug, RelWithDebInfo, ...
};

const Provenance& provenance();

/// A 64-bit FNV-1a fingerprint of a text: which input (a scene, a bed's recipe) a stored
/// result was made from. Not cryptographic; it tells an edited input from the original.
std::uint64_t fingerprint(const std::string& text);

/// The fingerprint as 16 hex digits.
std::string fingerprint_hex(const std::string& text);

}  // namespace saltation
