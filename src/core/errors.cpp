#include "core/errors.h"

#include <sstream>

namespace saltation {

namespace {
std::string describe(long step, double t, long grain, const std::string& cause) {
  std::ostringstream s;
  s << "numerical failure at step " << step << " (t = " << t << " s)";
  if (grain >= 0) s << ", grain " << grain;  // some failures are of the whole run, not a grain's
  s << ": " << cause;
  return s.str();
}
}  // namespace

NumericalError::NumericalError(long step_, double t_, long grain_, const std::string& cause_)
    : std::runtime_error(describe(step_, t_, grain_, cause_)),
      step(step_),
      t(t_),
      grain(grain_),
      cause(cause_) {}

int exit_status(const std::exception& e) {
  if (dynamic_cast<const InputError*>(&e)) return kExitBadInput;
  if (dynamic_cast<const NumericalError*>(&e)) return kExitNumerical;
  return kExitFailure;
}

}  // namespace saltation
