// Particle-steps per second of the simulation core on one core, in saturated transport: the
// paper's 500-grain scene at theta = 0.1 (onset.toml) with every effect on (drag, lift, feedback,
// perturbation) or with drag and feedback only, and the same bed ten times wider (5 000 grains).
//
// The figure is the one summary.json reports for a whole run (particle_steps_per_second: mobile
// grains x steps / wall seconds), here over 60 000 steps (0.1 s; $SALTATION_BENCH_STEPS changes
// that) of saturated transport: the state after 2 s of simulated time, when the flux has
// saturated. That state is simulated once and kept in $SALTATION_BENCH_CACHE (default
// /tmp/saltation-bench-states), one file per case; each repetition starts a World from it, runs
// 0.01 s (the wind's grain stress relaxes in T_w = 1 ms) and then times the steps, so every
// repetition does the same work.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "core/contacts.h"
#include "core/model.h"
#include "core/run.h"
#include "core/scene.h"

using namespace saltation;

namespace {

constexpr double kSaturated = 2.0;  // s of transport before the timed steps
constexpr double kWarmUp = 0.01;    // s after a restart from the kept state

// Timed steps: 60 000, or $SALTATION_BENCH_STEPS (fewer keep a callgrind count short).
int timed_steps() {
  const char* env = std::getenv("SALTATION_BENCH_STEPS");
  return env ? std::atoi(env) : 60000;
}

std::vector<std::string> case_sets(int grains, bool all_effects, bool extra = true) {
  const int widen = grains / 500;
  std::vector<std::string> sets = {"grains.count=" + std::to_string(grains),
                                   "domain.width=" + std::to_string(250 * widen),
                                   "trigger.count=" + std::to_string(10 * widen)};
  if (all_effects) {
    sets.push_back("wind.lift=0.425");
    sets.push_back("perturbation.probability=0.2");
  }
  // Extra overrides for experiments: SALTATION_BENCH_SET="run.skin=0.5 wind.update_interval=20".
  if (const char* env = extra ? std::getenv("SALTATION_BENCH_SET") : nullptr) {
    std::istringstream words(env);
    for (std::string w; words >> w;) sets.push_back(w);
  }
  return sets;
}

Scene case_scene(const std::vector<std::string>& sets) {
  return load_scene(std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/onset.toml", sets);
}

std::string state_file(const std::vector<std::string>& sets) {
  const char* env = std::getenv("SALTATION_BENCH_CACHE");
  const std::filesystem::path dir = env ? env : "/tmp/saltation-bench-states";
  std::filesystem::create_directories(dir);
  std::uint64_t h = 1469598103934665603ull;
  for (const std::string& s : sets)
    for (unsigned char c : s + ";") h = (h ^ c) * 1099511628211ull;
  char name[64];
  std::snprintf(name, sizeof name, "state-%s-%016llx.txt", SALTATION_VERSION,
                static_cast<unsigned long long>(h));
  return (dir / name).string();
}

// The grains after kSaturated s of transport: read from the kept file, or simulated and kept.
// `sets` name the case without SALTATION_BENCH_SET's knobs: every setting of a knob starts from
// the same state.
Grains saturated_grains(const std::vector<std::string>& sets, const Model& model) {
  const std::string path = state_file(sets);
  Grains g;
  if (std::ifstream in(path); in) {
    double x, y, vx, vy, d;
    int fixed;
    while (in >> x >> y >> vx >> vy >> d >> fixed) g.add(x, y, vx, vy, d, model.rho_s, fixed != 0);
    if (g.size() > 0) return g;
  }
  RunOptions opt;
  opt.bed_cache = "/tmp/saltation-bench-beds";
  Run run(case_scene(sets), opt);
  World& world = const_cast<World&>(run.world());
  while (world.time() < kSaturated) world.step();
  const Grains& s = world.grains();
  std::ofstream out(path + ".tmp");
  out.precision(17);
  for (std::size_t i = 0; i < s.size(); ++i)
    out << s.x[i] << ' ' << s.y[i] << ' ' << s.vx[i] << ' ' << s.vy[i] << ' ' << s.d[i] << ' '
        << (s.is_fixed(i) ? 1 : 0) << '\n';
  out.close();
  std::filesystem::rename(path + ".tmp", path);
  return s;
}

void BM_Step(benchmark::State& state) {
  const std::vector<std::string> sets =
      case_sets(static_cast<int>(state.range(0)), state.range(1) != 0);
  const Scene scene = case_scene(sets);
  const Model model = resolve_model(scene);
  World world(model,
              saturated_grains(
                  case_sets(static_cast<int>(state.range(0)), state.range(1) != 0, false), model));
  while (world.time() < kWarmUp) world.step();
  const double mobile = static_cast<double>(world.grains().mobile());
  const long builds = world.neighbors().builds();
  for (auto _ : state) world.step();
  state.counters["particle_steps_per_s"] = benchmark::Counter(
      mobile * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["airborne"] = world.airborne();
  state.counters["grains"] = mobile;
  // The work of the pair passes: list pairs and touching contacts per mobile grain at the end.
  const NeighborList& nl = world.neighbors();
  state.counters["pairs_per_grain"] =
      static_cast<double>(nl.mobile_pairs().size() + nl.fixed_pairs().size()) / mobile;
  std::vector<std::uint8_t> touching;
  count_contacts(model, nl, world.grains(), touching);
  double contacts = 0;
  for (std::size_t i = world.grains().n_fixed; i < touching.size(); ++i) contacts += touching[i];
  state.counters["contacts_per_grain"] = contacts / mobile;
  state.counters["steps_per_rebuild"] =
      static_cast<double>(state.iterations()) /
      static_cast<double>(std::max(1L, world.neighbors().builds() - builds));
}

}  // namespace

BENCHMARK(BM_Step)
    ->ArgsProduct({{500, 5000}, {1, 0}})
    ->ArgNames({"grains", "all_effects"})
    ->Iterations(timed_steps())
    ->Unit(benchmark::kMicrosecond);

// Three repetitions unless --benchmark_repetitions says otherwise (one is enough for an
// instruction count under callgrind, which is deterministic): Repetitions() in the registration
// would override the flag.
int main(int argc, char** argv) {
  std::vector<char*> args(argv, argv + argc);
  char three[] = "--benchmark_repetitions=3";
  bool given = false;
  for (const char* a : args) given |= std::string(a).rfind("--benchmark_repetitions", 0) == 0;
  if (!given) args.insert(args.begin() + 1, three);
  int n = static_cast<int>(args.size());
  benchmark::Initialize(&n, args.data());
  if (benchmark::ReportUnrecognizedArguments(n, args.data())) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
