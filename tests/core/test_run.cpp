// Whole runs of shipped scenes: saltation sustained above onset, the flux stopping far below it,
// insensitivity to the feedback relaxation time, and bit-identical outputs for a seed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "core/run.h"
#include "scratch.h"

using namespace saltation;
namespace fs = std::filesystem;
using saltation::testing::fresh_dir;
using saltation::testing::read_text;

namespace {

std::string scene_path(const std::string& name) {
  return std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/" + name;
}

std::string bed_cache() {
  return (fs::temp_directory_path() / "saltation-test-beds").string();
}

nlohmann::json run_scene(const std::string& scene, const std::vector<std::string>& sets,
                         const fs::path& out) {
  saltation::Run run(load_scene(scene_path(scene), sets), RunOptions{bed_cache()});
  return run.execute(out.string());
}

// Mean q~ over [t0, t1) of a run's time series, with a block-averaged standard error.
std::pair<double, double> mean_flux(const Run& run, double t0, double t1) {
  std::vector<double> q;
  for (const Sample& s : run.recorder().samples())
    if (s.t >= t0 && s.t < t1) q.push_back(s.q_tilde);
  const std::size_t nb = 5, per = q.size() / nb;
  double mean = 0, ss = 0;
  std::vector<double> blocks;
  for (std::size_t b = 0; b < nb; ++b) {
    double sum = 0;
    for (std::size_t k = 0; k < per; ++k) sum += q[b * per + k];
    blocks.push_back(sum / per);
    mean += blocks.back() / nb;
  }
  for (double b : blocks) ss += (b - mean) * (b - mean);
  return {mean, std::sqrt(ss / (nb * (nb - 1.0)))};
}

}  // namespace

TEST(WholeRun, OnsetSceneAtTheta01SaltatesWithAStationaryFlux) {
  const fs::path out = fresh_dir("onset");
  saltation::Run run(
      load_scene(scene_path("onset.toml"), {"wind.shields=0.1", "run.duration=2.5",
                                            "measure.start=1.0", "render.enabled=false"}),
      RunOptions{bed_cache()});
  const nlohmann::json s = run.execute(out.string());
  EXPECT_EQ(s["status"], "ok");
  EXPECT_FALSE(s["settled"].get<bool>());
  const double q = s["saturated_flux"]["q_tilde"].get<double>();
  const double err = s["saturated_flux"]["error"].get<double>();
  EXPECT_GT(q, 0.01) << "saltation at theta = 0.1 should carry a clear flux";
  EXPECT_LT(err, 0.1 * q);
  for (const Sample& x : run.recorder().samples())
    if (x.t > 0.5) EXPECT_GT(x.airborne, 0) << "saltation died at t = " << x.t;
  // Stationary: the two halves of the window agree within their errors (4 sigma).
  const auto [q1, e1] = mean_flux(run, 1.0, 1.75);
  const auto [q2, e2] = mean_flux(run, 1.75, 2.5);
  EXPECT_LT(std::abs(q1 - q2), 4 * std::hypot(e1, e2)) << q1 << " vs " << q2;
  // The grains weaken the wind near the bed; at the top, above nearly all of them, the local shear
  // velocity is back to u* (the profile runs parallel to the log profile there).
  const Profiles p = run.recorder().profiles();
  ASSERT_GT(p.samples, 100);
  const double u_star = run.model().u_star;
  const std::size_t top = p.y.size() - 1;
  EXPECT_NEAR(p.u_tau[top], u_star, 0.03 * u_star);
  for (std::size_t b = 0; b < p.y.size(); ++b) {
    if (p.y[b] > p.h0_mean + 2 * run.model().d_mean && p.y[b] < p.h0_mean + 10 * run.model().d_mean)
      EXPECT_LT(p.u[b], 0.5 * p.u_log[b]) << "y = " << p.y[b];
    if (b > 0) EXPECT_GE(p.u_tau[b] + 1e-12, p.u_tau[b - 1]) << "u_tau grows with height";
  }
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  EXPECT_TRUE(fs::exists(out / "profiles.csv"));
  fs::remove_all(out);
}

TEST(WholeRun, OnsetSceneAtTheta0003StopsSaltating) {
  const fs::path out = fresh_dir("stop");
  const nlohmann::json s =
      run_scene("onset.toml",
                {"wind.shields=0.003", "run.duration=6", "run.stop_when_settled=true",
                 "run.settle_window=0.3", "render.enabled=false"},
                out);
  EXPECT_TRUE(s["settled"].get<bool>());
  EXPECT_LT(s["settling_time"].get<double>(), 5.0);
  EXPECT_LT(s["t_end"].get<double>(), 6.0) << "stop_when_settled ends the run early";
  fs::remove_all(out);
}

TEST(WholeRun, SameSeedGivesBitIdenticalOutputsAndAnotherSeedOthers) {
  const std::vector<std::string> sets = {"wind.lift=0.425", "output.grains=true",
                                         "perturbation.probability=0.2",
                                         "perturbation.interval=0.05"};
  const fs::path a = fresh_dir("a"), b = fresh_dir("b"), c = fresh_dir("c");
  run_scene("test_small_bed.toml", sets, a);
  run_scene("test_small_bed.toml", sets, b);
  auto other = sets;
  other.push_back("run.seed=8");
  run_scene("test_small_bed.toml", other, c);
  for (const char* f : {"timeseries.csv", "profiles.csv", "grains.csv"}) {
    EXPECT_EQ(read_text(a / f), read_text(b / f)) << f;
    EXPECT_NE(read_text(a / f), read_text(c / f)) << f;
  }
  for (const auto& p : {a, b, c}) fs::remove_all(p);
}

TEST(WholeRun, ExposureOffIsBitIdenticalToTheKeyAbsentAndOnIsReported) {
  // wind.exposure = false builds the same passes as a scene without the key: the same time
  // series and profiles, bit for bit, and no "exposure" among the effects.
  const fs::path absent = fresh_dir("exposure-absent"), off = fresh_dir("exposure-off"),
                 on = fresh_dir("exposure-on");
  const nlohmann::json a = run_scene("test_small_bed.toml", {}, absent);
  const nlohmann::json b = run_scene("test_small_bed.toml", {"wind.exposure=false"}, off);
  const nlohmann::json c = run_scene("test_small_bed.toml", {"wind.exposure=true"}, on);
  for (const char* f : {"timeseries.csv", "profiles.csv"}) {
    EXPECT_EQ(read_text(absent / f), read_text(off / f)) << f;
    EXPECT_NE(read_text(absent / f), read_text(on / f)) << f;
  }
  EXPECT_EQ(a["effects"], b["effects"]);
  const auto has = [](const nlohmann::json& effects, const std::string& name) {
    return std::find(effects.begin(), effects.end(), name) != effects.end();
  };
  EXPECT_FALSE(has(b["effects"], "exposure"));
  EXPECT_TRUE(has(c["effects"], "exposure"));
  for (const auto& p : {absent, off, on}) fs::remove_all(p);
}

TEST(WholeRun, SaturatedFluxBarelyDependsOnTheFeedbackRelaxationTime) {
  // q~ at theta = 0.1 for T_w = 0.3 ms and 3 ms (the default 1 ms lies between): less than 5%
  // apart. 8 s of saltation each gives errors near 1%, so a 5% difference would stand out at ~4
  // sigma.
  auto flux = [](double tw, double* q, double* err) {
    const fs::path out = fresh_dir("tw" + std::to_string(tw));
    saltation::Run run(load_scene(scene_path("onset.toml"),
                                  {"wind.relaxation=" + std::to_string(tw), "run.duration=9",
                                   "measure.start=1.0", "render.enabled=false"}),
                       RunOptions{bed_cache()});
    const nlohmann::json s = run.execute(out.string());
    *q = s["saturated_flux"]["q_tilde"].get<double>();
    *err = s["saturated_flux"]["error"].get<double>();
    fs::remove_all(out);
  };
  double q_fast = 0, e_fast = 0, q_slow = 0, e_slow = 0;
  std::thread fast(flux, 0.3e-3, &q_fast, &e_fast);  // two cores: both at once
  flux(3e-3, &q_slow, &e_slow);
  fast.join();
  const double mean = 0.5 * (q_fast + q_slow);
  std::printf("q~(T_w = 0.3 ms) = %.5f +- %.5f, q~(T_w = 3 ms) = %.5f +- %.5f\n", q_fast, e_fast,
              q_slow, e_slow);
  EXPECT_LT(std::abs(q_fast - q_slow), 0.05 * mean);
}

namespace {

// The down branch's shape on the small bed: a hold at theta = 0.1, then a ramp to `target` from
// 0.12 s to 0.16 s. Lift, feedback and a periodic perturbation (the generator) all carry state.
Scene hold_then_ramp(double target, std::vector<std::string> sets = {}) {
  sets.insert(sets.begin(),
              {"wind.lift=0.425", "perturbation.probability=0.2", "perturbation.interval=0.03",
               "run.duration=0.25", "measure.start=0.05"});
  Scene s = load_scene(scene_path("test_small_bed.toml"), sets);
  Event e;
  e.kind = EventKind::kShields;
  e.t = 0.12;
  e.t_end = 0.16;
  e.shields = target;
  s.events.push_back(e);
  return s;
}

}  // namespace

TEST(WholeRun, ARunResumedFromAnothersHoldIsBitIdenticalToItsRunInFull) {
  const fs::path full = fresh_dir("full"), other = fresh_dir("other"), resumed = fresh_dir("res");
  saltation::Run a(hold_then_ramp(0.05), RunOptions{bed_cache()});
  const nlohmann::json sa = a.execute(full.string());

  saltation::Run b(hold_then_ramp(0.02), RunOptions{bed_cache()});
  b.keep_state_at(0.1);
  b.execute(other.string());
  ASSERT_TRUE(b.kept_state().has_value());
  RunState state = std::move(*b.kept_state());
  state.origin = "the 0.02 run";
  EXPECT_NEAR(state.world.time(), 0.1, 0.5 * b.model().dt);  // reached within half a step
  EXPECT_GT(state.world.perturbations(), 2) << "the generator has been drawn from";
  EXPECT_GT(state.recorder.profiles().samples, 0) << "profiles were sampled in the hold";

  saltation::Run c(hold_then_ramp(0.05), RunOptions{bed_cache()});
  c.resume(state);
  const nlohmann::json sc = c.execute(resumed.string());
  for (const char* f : {"timeseries.csv", "profiles.csv"})
    EXPECT_EQ(read_text(full / f), read_text(resumed / f)) << f;
  EXPECT_NE(read_text(full / "timeseries.csv"), read_text(other / "timeseries.csv"));
  // The summary is the full run's, but for the wall time and where it resumed.
  nlohmann::json same_a = sa, same_c = sc;
  for (auto* j : {&same_a, &same_c})
    for (const char* k : {"wall_seconds", "particle_steps_per_second", "resumed_from"}) j->erase(k);
  EXPECT_EQ(same_a, same_c);
  EXPECT_EQ(sc["resumed_from"]["state_of"], "the 0.02 run");
  EXPECT_EQ(sc["resumed_from"]["steps"], state.world.steps());
  EXPECT_FALSE(sa.contains("resumed_from"));
  for (const auto& p : {full, other, resumed}) fs::remove_all(p);
}

TEST(WholeRun, AStateIsKeptOnlyBeforeEveryEventAndResumedOnlyByItsKindOfRun) {
  const fs::path out = fresh_dir("keep");
  saltation::Run late(hold_then_ramp(0.05), RunOptions{bed_cache()});
  late.keep_state_at(0.13);  // the ramp has started: a run to another target would differ
  EXPECT_THROW(late.execute(out.string()), std::logic_error);

  saltation::Run b(hold_then_ramp(0.02), RunOptions{bed_cache()});
  b.keep_state_at(0.1);
  b.execute(out.string());
  const RunState& state = *b.kept_state();
  saltation::Run grains_csv(hold_then_ramp(0.05, {"output.grains=true"}), RunOptions{bed_cache()});
  EXPECT_THROW(grains_csv.resume(state), std::logic_error) << "grains.csv would miss the hold";
  saltation::Run other_seed(hold_then_ramp(0.05, {"run.seed=8"}), RunOptions{bed_cache()});
  EXPECT_THROW(other_seed.resume(state), std::logic_error);
  fs::remove_all(out);
}
