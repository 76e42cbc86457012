// The build's provenance (core/provenance.h) as results record it.
#include "core/provenance.h"

#include <gtest/gtest.h>

#include <regex>

namespace saltation {
namespace {

TEST(Provenance, NamesTheVersionACommitAndTheBuildType) {
  const Provenance& p = provenance();
  EXPECT_EQ(p.version, SALTATION_VERSION);
  // A 12-digit short hash (with -dirty for uncommitted changes), or "unknown" outside git.
  EXPECT_TRUE(std::regex_match(p.commit, std::regex("[0-9a-f]{12}(-dirty)?|unknown"))) << p.commit;
  EXPECT_FALSE(p.build_type.empty());
}

}  // namespace
}  // namespace saltation
