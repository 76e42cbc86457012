#include "core/provenance.h"

#include "saltation_commit.h"

namespace saltation {

const Provenance& provenance() {
  static const Provenance p{SALTATION_VERSION, SALTATION_COMMIT, SALTATION_BUILD_TYPE};
  return p;
}

}  // namespace saltation
