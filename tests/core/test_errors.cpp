// The exit status each kind of error means: bad input 2, a numerical failure 3, the rest 1.
#include <gtest/gtest.h>

#include "core/errors.h"
#include "core/scene.h"
#include "core/world.h"

using namespace saltation;

TEST(Errors, EachKindOfErrorHasItsExitStatus) {
  EXPECT_EQ(exit_status(SceneError("a.toml:3: wind.shields: must be >= 0")), kExitBadInput);
  EXPECT_EQ(exit_status(InputError("script.txt:1: unknown command")), kExitBadInput);
  EXPECT_EQ(exit_status(NumericalError(12, 1e-5, 4, "velocity is not finite")), kExitNumerical);
  EXPECT_EQ(exit_status(std::runtime_error("cannot write out/summary.json")), kExitFailure);
  EXPECT_EQ(exit_status(std::bad_alloc()), kExitFailure);
  // A scene error is a std::runtime_error whose what() is the whole message.
  try {
    load_scene("no/such/scene.toml");
    FAIL() << "a missing scene must throw";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "no/such/scene.toml: no such scene file");
  }
}
