// The build's provenance (core/provenance.h) as results record it.
#include <gtest/gtest.h>

#include <regex>

#include "core/provenance.h"

namespace saltation {
namespace {

TEST(Provenance, NamesTheVersionACommitAndTheBuildType) {
  const Provenance& p = provenance();
  EXPECT_EQ(p.version, SALTATION_VERSION);
  // A 12-digit short hash (with -dirty for uncommitted changes), or "unknown" outside git.
  EXPECT_TRUE(std::regex_match(p.commit, std::regex("[0-9a-f]{12}(-dirty)?|unknown"))) << p.commit;
  EXPECT_FALSE(p.build_type.empty());
}

TEST(Provenance, FingerprintIsFnv1a64) {
  // The published FNV-1a 64-bit test vectors.
  EXPECT_EQ(fingerprint(""), 0xcbf29ce484222325ULL);
  EXPECT_EQ(fingerprint("a"), 0xaf63dc4c8601ec8cULL);
  EXPECT_EQ(fingerprint("foobar"), 0x85944171f73967e8ULL);
  EXPECT_EQ(fingerprint_hex("a"), "af63dc4c8601ec8c");
}

}  // namespace
}  // namespace saltation
