// Particle-steps per second of the simulation core on one core: the paper's 500-grain scene with
// every effect on (drag, lift, feedback, perturbation), and the same bed ten times wider (5 000).
// Each case first runs 0.2 s of simulated time so that saltation is under way, then times a fixed
// 60 000 steps (0.1 s), so every repetition does the same work.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <sstream>
#include <string>

#include "core/run.h"
#include "core/scene.h"

using namespace saltation;

namespace {

std::unique_ptr<Run> prepared(int grains, bool all_effects) {
  const int widen = grains / 500;
  std::vector<std::string> sets = {"grains.count=" + std::to_string(grains),
                                   "domain.width=" + std::to_string(250 * widen),
                                   "trigger.count=" + std::to_string(10 * widen)};
  if (all_effects) {
    sets.push_back("wind.lift=0.425");
    sets.push_back("perturbation.probability=0.2");
  }
  // Extra overrides for experiments: SALTATION_BENCH_SET="run.skin=0.5 wind.update_interval=20".
  if (const char* extra = std::getenv("SALTATION_BENCH_SET")) {
    std::istringstream words(extra);
    for (std::string w; words >> w;) sets.push_back(w);
  }
  Scene scene = load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/onset.toml", sets);
  RunOptions opt;
  opt.bed_cache = "/tmp/saltation-bench-beds";
  auto run = std::make_unique<Run>(scene, opt);
  return run;
}

void BM_Step(benchmark::State& state) {
  const int grains = static_cast<int>(state.range(0));
  auto run = prepared(grains, state.range(1) != 0);
  World& world = const_cast<World&>(run->world());
  while (world.time() < 0.2) world.step();
  const double mobile = static_cast<double>(world.grains().mobile());
  for (auto _ : state) world.step();
  state.counters["particle_steps_per_s"] =
      benchmark::Counter(mobile * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["airborne"] = world.airborne();
  state.counters["grains"] = mobile;
}

}  // namespace

BENCHMARK(BM_Step)->ArgsProduct({{500, 5000}, {1, 0}})->ArgNames({"grains", "all_effects"})
    ->Iterations(60000)->Repetitions(3)->Unit(benchmark::kMicrosecond);
BENCHMARK_MAIN();
