#include "core/provenance.h"

#include <cinttypes>
#include <cstdio>

#include "saltation_commit.h"

namespace saltation {

const Provenance& provenance() {
  static const Provenance p{SALTATION_VERSION, SALTATION_COMMIT, SALTATION_BUILD_TYPE};
  return p;
}

std::uint64_t fingerprint(const std::string& text) {
  std::uint64_t h = 14695981039346656037ULL;  // the FNV offset basis
  for (const unsigned char c : text) h = (h ^ c) * 1099511628211ULL;
  return h;
}

std::string fingerprint_hex(const std::string& text) {
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016" PRIx64, fingerprint(text));
  return hex;
}

}  // namespace saltation
