// The world as a whole: determinism, a bed at rest staying at rest, triggers, perturbations,
// timeline events and the guards against numerical failure.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/bed.h"
#include "core/world.h"

using namespace saltation;

namespace {

const std::string kSmallBed =
    std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/test_small_bed.toml";

struct Built {
  Scene scene;
  Model model;
  std::unique_ptr<World> world;
};

Built build(const std::vector<std::string>& sets, bool triggers = true) {
  Built b;
  b.scene = load_scene(kSmallBed, sets);
  b.model = resolve_model(b.scene);
  b.world = std::make_unique<World>(b.model, make_bed(b.scene, b.model, ""));
  if (triggers) b.world->release_triggers(b.scene.trigger);
  return b;
}

void advance(World& w, double t) {
  while (w.time() < t) w.step();
}

double max_speed(const World& w) {
  const Grains& g = w.grains();
  double v = 0;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) v = std::max(v, std::hypot(g.vx[i], g.vy[i]));
  return v;
}

}  // namespace

TEST(World, SameSceneAndSeedGiveBitIdenticalStates) {
  Built a =
      build({"wind.lift=0.425", "perturbation.probability=0.2", "perturbation.interval=0.02"});
  Built b =
      build({"wind.lift=0.425", "perturbation.probability=0.2", "perturbation.interval=0.02"});
  Built c = build({"wind.lift=0.425", "perturbation.probability=0.2", "perturbation.interval=0.02",
                   "run.seed=8"});
  advance(*a.world, 0.05);
  advance(*b.world, 0.05);
  advance(*c.world, 0.05);
  EXPECT_GT(a.world->perturbations(), 0);
  EXPECT_EQ(a.world->grains().x, b.world->grains().x);
  EXPECT_EQ(a.world->grains().vy, b.world->grains().vy);
  EXPECT_NE(a.world->grains().x, c.world->grains().x);
}

// A world copied mid-run goes on exactly as the original: every part of its state (grains, the
// neighbour list, the wind and its feedback, the random stream, the timeline) is a value, none a
// reference into the original. A sweep may branch runs from one copied state.
TEST(World, ACopiedWorldGoesOnBitForBitAsTheOriginal) {
  Built a =
      build({"wind.lift=0.425", "perturbation.probability=0.2", "perturbation.interval=0.02"});
  advance(*a.world, 0.03);
  World copy = *a.world;
  advance(*a.world, 0.07);
  advance(copy, 0.07);
  EXPECT_GT(a.world->perturbations(), 1);
  EXPECT_EQ(copy.steps(), a.world->steps());
  EXPECT_EQ(copy.perturbations(), a.world->perturbations());
  EXPECT_EQ(copy.grains().x, a.world->grains().x);
  EXPECT_EQ(copy.grains().vx, a.world->grains().vx);
  EXPECT_EQ(copy.grains().vy, a.world->grains().vy);
  EXPECT_EQ(copy.flux(), a.world->flux());
}

TEST(World, AReplacedTimelineActsInPlaceOfTheOldOneAndOnlyAheadOfNow) {
  // Two Shields steps at 0.02 s: the copy given the other one ends at its value; a timeline is
  // replaced only while no event has acted and only with events still ahead.
  auto step_to = [](double theta) {
    Event e;
    e.kind = EventKind::kShields;
    e.t = 0.02;
    e.shields = theta;
    return e;
  };
  Built a = build({});
  a.model.effects.events = {step_to(0.05)};
  World w(a.model, a.world->grains());
  advance(w, 0.01);
  World copy = w;
  Model other = a.model;
  other.effects.events = {step_to(0.07)};
  copy.replace_timeline(other);
  advance(w, 0.03);
  advance(copy, 0.03);
  EXPECT_EQ(w.theta(), 0.05);
  EXPECT_EQ(copy.theta(), 0.07);
  EXPECT_EQ(w.events_acted(), 1u);
  EXPECT_THROW(w.replace_timeline(a.model), std::logic_error) << "an event has acted";
  World early(a.model, a.world->grains());
  advance(early, 0.01);
  Event past = step_to(0.07);
  past.t = 0.005;
  other.effects.events = {past};
  EXPECT_THROW(early.replace_timeline(other), std::logic_error) << "not ahead of now";
}

TEST(World, SettledBedStaysAtRestWithoutTriggerLiftOrPerturbation) {
  // theta = 0.1 is far above onset, yet no grain sticks out above h0, so the wind touches none.
  Built b = build({"wind.shields=0.1"}, /*triggers=*/false);
  World& w = *b.world;
  const Grains start = w.grains();
  advance(w, 0.2);
  const Grains& g = w.grains();
  double moved = 0;
  for (std::size_t i = g.n_fixed; i < g.size(); ++i)
    moved = std::max(
        moved, std::hypot(periodic_dx(g.x[i] - start.x[i], b.model.width), g.y[i] - start.y[i]));
  EXPECT_LT(moved, 1e-4 * b.model.d_mean) << "the bed crept";
  EXPECT_LT(max_speed(w), 1e-5);
  EXPECT_LT(std::abs(w.flux()) / b.model.q_unit, 1e-7);
  EXPECT_EQ(w.airborne(), 0);
}

TEST(World, ExposedCapsLeaveABedAtRestInStillAirAndDislodgeItInAStrongWind) {
  // wind.exposure, no trigger grains, no perturbation. The grain that defines h0 is cut through
  // its centre (f = 1/2), and a dozen others of this bed through their caps.
  auto moved = [](const Built& b, const Grains& start) {
    const Grains& g = b.world->grains();
    double most = 0;
    for (std::size_t i = g.n_fixed; i < g.size(); ++i)
      most = std::max(
          most, std::hypot(periodic_dx(g.x[i] - start.x[i], b.model.width), g.y[i] - start.y[i]));
    return most / b.model.d_mean;
  };
  {
    // theta = 0: u* = 0, no wind over any cap, so no force, lift or not: the bed stays as it was.
    Built b = build({"wind.shields=0", "wind.exposure=true", "wind.lift=0.425"}, false);
    const Grains start = b.world->grains();
    advance(*b.world, 0.2);
    EXPECT_LT(moved(b, start), 1e-4);
    EXPECT_LT(max_speed(*b.world), 1e-5);
  }
  {
    // theta = 0.1, drag alone: the half-exposed top grain feels f C_d|v_r| u_eff at
    // u_eff ~ 1.8 u*/kappa ~ 3 m/s, about 2 g along the wind, more than a frictionless grain
    // resting on the highest point of the bed can hold against: it is pushed out of its pocket,
    // and its impacts set others moving (measured: q~ > 1e-3 from 0.04 s on). Without the option
    // the same bed stays at rest (SettledBedStaysAtRestWithoutTriggerLiftOrPerturbation).
    Built b = build({"wind.shields=0.1", "wind.exposure=true"}, false);
    World& w = *b.world;
    const Grains start = w.grains();
    double q_max = 0;
    while (w.time() < 0.2) {
      w.step();
      q_max = std::max(q_max, w.flux() / b.model.q_unit);
    }
    EXPECT_GT(moved(b, start), 1.0) << "no grain left its place";
    EXPECT_GT(q_max, 1e-3);
  }
}

TEST(World, TriggerGrainsAreReleasedAboveTheBed) {
  Built b = build({}, /*triggers=*/false);
  World& w = *b.world;
  const std::size_t before = w.grains().size();
  const double h0 = w.h0();
  w.release_triggers(b.scene.trigger);
  const Grains& g = w.grains();
  ASSERT_EQ(g.size(), before + 4);
  for (std::size_t i = before; i < g.size(); ++i) {
    EXPECT_GE(g.y[i], h0 + 5 * b.model.d_mean - 1e-12);
    EXPECT_LE(g.y[i], h0 + 15 * b.model.d_mean + 1e-12);
    EXPECT_EQ(g.vx[i], 0.0);
  }
  EXPECT_EQ(w.airborne(), 4);
}

// Trigger grains come from the bed's diameter distribution: a spread of 0 makes them all D_mean,
// and 0.4 spreads them as N(1, 0.4) clamped to [0.5, 1.5] does (standard deviation 0.32). The
// spread was once 0.15 whatever grains.d_sigma said.
TEST(World, TriggerDiametersFollowTheBedsSpread) {
  for (const double spread : {0.0, 0.4}) {
    SCOPED_TRACE("d_sigma " + std::to_string(spread));
    TriggerSection trigger;
    trigger.count = 40;
    trigger.height_min = 5, trigger.height_max = 15;
    Built b = build({"grains.d_sigma=" + std::to_string(spread)}, /*triggers=*/false);
    World& w = *b.world;
    const std::size_t before = w.grains().size();
    w.release_triggers(trigger);
    const Grains& g = w.grains();
    ASSERT_EQ(g.size(), before + 40);
    double sum = 0, sum2 = 0;
    for (std::size_t i = before; i < g.size(); ++i) {
      const double r = g.d[i] / b.model.d_mean - 1;
      sum += r, sum2 += r * r;
    }
    const double sd = std::sqrt(sum2 / 40 - (sum / 40) * (sum / 40));
    if (spread == 0) {
      EXPECT_EQ(sd, 0.0);
    } else {
      EXPECT_GT(sd, 0.24);  // 0.15 gives 0.15; 0.32 within its sampling spread for 40 grains
      EXPECT_LT(sd, 0.40);
    }
  }
}

TEST(World, PerturbationLiftsSurfaceGrainsByOneDiameter) {
  Built b = build({}, /*triggers=*/false);
  World& w = *b.world;
  const Grains before = w.grains();
  const int lifted = w.perturb(1.0);
  EXPECT_GT(lifted, 10);  // about one grain per surface column of a 40 D wide bed
  int moved = 0;
  for (std::size_t i = 0; i < before.size(); ++i) {
    const double dy = w.grains().y[i] - before.y[i];
    if (dy != 0) {
      EXPECT_DOUBLE_EQ(dy, b.model.d_mean);
      EXPECT_FALSE(before.is_fixed(i));
      ++moved;
    }
  }
  EXPECT_EQ(moved, lifted);
  EXPECT_EQ(w.perturb(0.0), 0);
}

TEST(World, ScheduledEventsChangeTheWindAndPerturbAtTheirTimes) {
  Scene sc = parse_scene(
      "[grains]\ncount = 40\n[domain]\nwidth = 20\nheight = 30\n[trigger]\ncount = 0\n"
      "[wind]\nshields = 0.1\n"
      "[[event]]\nt = 0.01\nshields = 0.05\n"
      "[[event]]\nt = 0.02\nt_end = 0.04\nshields = 0.15\n"
      "[[event]]\nt = 0.03\nperturb = true\nprobability = 1.0\n",
      "events.toml");
  Model m = resolve_model(sc);
  World w(m, make_bed(sc, m, ""));
  advance(w, 0.009);
  EXPECT_DOUBLE_EQ(w.theta(), 0.1);
  advance(w, 0.011);
  EXPECT_DOUBLE_EQ(w.theta(), 0.05);
  EXPECT_EQ(w.perturbations(), 0);
  advance(w, 0.03 + m.dt);
  EXPECT_NEAR(w.theta(), 0.1, 0.002);  // half-way up the ramp 0.05 -> 0.15
  EXPECT_EQ(w.perturbations(), 1);
  advance(w, 0.045);
  EXPECT_DOUBLE_EQ(w.theta(), 0.15);
  EXPECT_NEAR(w.u_star(), m.shear_velocity(0.15), 1e-15);
}

TEST(World, AnEffectSwitchedOnARunningWorldIsTheEffectBuiltIn) {
  // Switched at t = 0, each effect gives bit for bit the world built with (or without) it: the
  // switch changes exactly that effect, and an effect switched off costs what it costs when the
  // scene never named it (the same pass runs).
  struct Case {
    const char* on;
    const char* off;
    std::function<void(World&, bool)> set;
  };
  const std::vector<Case> cases = {
      {"wind.lift=0.425", "wind.lift=0", [](World& w, bool on) { w.set_lift(on ? 0.425 : 0); }},
      {"wind.feedback=true", "wind.feedback=false", [](World& w, bool on) { w.set_feedback(on); }},
      {"perturbation.probability=0.3", "perturbation.probability=0",
       [](World& w, bool on) { w.set_periodic_perturbation(on ? 0.3 : 0, 0.01); }}};
  for (const Case& c : cases) {
    for (const bool to_on : {true, false}) {
      Built built = build({to_on ? c.on : c.off, "perturbation.interval=0.01"});
      Built switched = build({to_on ? c.off : c.on, "perturbation.interval=0.01"});
      c.set(*switched.world, to_on);
      EXPECT_EQ(switched.world->effects(), built.world->effects()) << c.on << to_on;
      advance(*built.world, 0.04);
      advance(*switched.world, 0.04);
      EXPECT_EQ(switched.world->grains().x, built.world->grains().x) << c.on << " " << to_on;
      EXPECT_EQ(switched.world->grains().vy, built.world->grains().vy) << c.on << " " << to_on;
      EXPECT_EQ(switched.world->h0(), built.world->h0()) << c.on << " " << to_on;
      EXPECT_EQ(switched.world->perturbations(), built.world->perturbations()) << c.on;
    }
  }
  // Mid-run: the effects and the model say what is in force; lift and feedback need drag.
  Built b = build({"wind.lift=0"});
  advance(*b.world, 0.01);
  b.world->set_lift(0.2);
  b.world->set_feedback(false);
  EXPECT_EQ(b.world->model().effects.lift, 0.2);
  EXPECT_TRUE(b.world->fluid()->lift_on());
  EXPECT_FALSE(b.world->wind()->feedback());
  const auto& e = b.world->effects();
  EXPECT_NE(std::find(e.begin(), e.end(), "lift"), e.end());
  EXPECT_EQ(std::find(e.begin(), e.end(), "wind_feedback"), e.end());
  Built no_drag = build({"wind.drag=none", "wind.lift=0"});
  EXPECT_THROW(no_drag.world->set_lift(0.425), std::invalid_argument);
  EXPECT_THROW(no_drag.world->set_feedback(true), std::invalid_argument);
}

TEST(World, GuardNamesTheStepTheGrainAndTheCause) {
  Built b = build({});
  World& w = *b.world;
  advance(w, 0.001);
  w.grains_mutable().vy[w.grains().n_fixed + 3] = std::nan("");
  try {
    w.check();
    FAIL() << "no error";
  } catch (const NumericalError& e) {
    EXPECT_EQ(e.grain, static_cast<long>(w.grains().n_fixed + 3));
    EXPECT_EQ(e.step, w.steps());
    EXPECT_NE(std::string(e.what()).find("velocity is not finite"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("step"), std::string::npos);
  }
}

TEST(World, GrainLeavingTheDomainStopsTheRun) {
  Built b = build({});
  World& w = *b.world;
  w.grains_mutable().y[w.grains().size() - 1] = -1.0;
  EXPECT_THROW(w.check(), NumericalError);
}
