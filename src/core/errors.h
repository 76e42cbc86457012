// The errors the program reports and the exit status each one means, defined once. Every error
// is a std::runtime_error whose what() is the whole message (file, line and key where they apply),
// so a command needs one catch, and exit_status() picks the status.
#pragma once

#include <exception>
#include <stdexcept>
#include <string>

namespace saltation {

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailure = 1;    // the rest: a file not written, a movie that failed
inline constexpr int kExitBadInput = 2;   // an InputError: nothing is run, no folder is left
inline constexpr int kExitNumerical = 3;  // a NumericalError: what was computed is saved

/// Bad input: a scene, plan, script or trajectory file, or a command-line value. The message
/// names the file, the line and the key, and what is allowed.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// A run that went bad: names the step, the grain (-1 for a failure of the whole run, such as
/// a measured flux that is not a number) and the cause.
struct NumericalError : std::runtime_error {
  NumericalError(long step_, double t_, long grain_, const std::string& cause_);
  long step;
  double t;
  long grain;
  std::string cause;
};

/// The exit status for an error caught at the top of a command.
int exit_status(const std::exception& e);

}  // namespace saltation
