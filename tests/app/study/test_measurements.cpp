// The accuracy study's collision and gas checks take the scene's grains and contact law, not
// fixed ones: another restitution is another measured collision, still within a few percent of
// its analytic value.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "app/study/measurements.h"
#include "core/scene.h"

using namespace saltation;
using namespace saltation::study;

TEST(ContactChecks, TakeTheScenesGrainsAndContactLaw) {
  const Scene scene = parse_scene(
      "[grains]\nd_mean = 1e-3\ndensity = 1500\n[contact]\nrestitution = 0.5\ndamping = \"full\"\n",
      "scene.toml");
  const SceneContacts contacts = SceneContacts::of(scene);
  EXPECT_EQ(contacts.d_mean, 1e-3);
  EXPECT_EQ(contacts.sets, (std::vector<std::string>{"grains.density=1500", "contact.damping=full",
                                                     "contact.mass=own"}));
  EXPECT_EQ(contacts.restitutions, (std::vector<std::string>{"contact.restitution=0.5"}));
  // A scene that gives no restitution keeps the paper's damping ratios.
  const SceneContacts defaults = SceneContacts::of(parse_scene("", "default.toml"));
  EXPECT_EQ(defaults.d_mean, Scene{}.grains.d_mean);
  EXPECT_TRUE(defaults.restitutions.empty());

  auto check = [](const SceneContacts& c) {
    ContactCheck check;
    check.scene = c;
    check.sets = {"run.dt_fraction=0.05"};
    contact_checks(check, 50);
    EXPECT_TRUE(check.error.empty()) << check.error;
    return check;
  };
  const ContactCheck a = check(contacts), b = check(defaults);
  EXPECT_LT(std::abs(a.e_grain), 0.05);
  EXPECT_LT(std::abs(b.e_grain), 0.05);
  EXPECT_NE(a.e_grain, b.e_grain) << "the scene's restitution reached the collision";
  EXPECT_TRUE(std::isfinite(a.energy));
}
