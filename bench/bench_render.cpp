// Frames per second of the renderer at 1920 x 576 with every overlay, for 500 and 5000 grains,
// without and with 0.01 s trails (as assets/scenes/onset.toml): drawing alone (Renderer::draw,
// read back included), and drawing plus PNG files through the FrameSink, whose encoder threads
// overlap the render thread. Target: >= 100 frames/s with 500 grains including PNG writing,
// trails on, on this 2-core machine.
// Every core is the renderer's, as in a replay (`saltation render`, FrameSinkOptions::replay()):
// llvmpipe rasterises on one thread per core. Beside a simulation (`saltation run`) it keeps to
// one rasteriser thread; LP_NUM_THREADS=1 gives that figure.
//   build/bench_render                      # a replay's cores
//   LP_NUM_THREADS=1 build/bench_render     # one rasteriser thread, as beside a simulation
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "../tests/render/synthetic_snapshot.h"
#include "render/frame_sink.h"
#include "render/renderer.h"

namespace {

using saltation::RenderSection;
using saltation::Snapshot;

constexpr double kFps = 1000;  // frames per simulated second: a movie slowed down 33 times

RenderSection full_frame(bool trails) {
  RenderSection render;
  render.enabled = true;
  render.width = 1920;
  render.height = 576;
  render.overlays = {"wind", "concentration", "momentum", "h0"};
  render.fps = kFps;
  render.trails = trails ? 0.01 : 0;
  return render;
}

/// Frames of one run of the synthetic scene, kFps apart: the grains in flight (above h0) hop
/// ballistically at their vx, bouncing elastically half a diameter above h0 and wrapped into the
/// periodic domain, and the bed stays put. Consecutive frames are as far apart as a real run's,
/// and the trails are arcs with kinks, as long as real ones.
class Run {
 public:
  explicit Run(int grains) : start_(saltation::render::testing::saltation_snapshot(grains)) {}
  Snapshot frame(long n) const {
    constexpr double g = 9.81;
    Snapshot s = start_;
    s.frame = n;
    const double dt = n / kFps;
    s.t += dt;
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      if (s.fixed[i] || s.y[i] <= s.h0) continue;
      const double x = std::fmod(s.x[i] + s.vx[i] * dt, s.width);
      s.x[i] = static_cast<float>(x < 0 ? x + s.width : x);
      // Up from y at vy until the first bounce at t1, then hops of period 2 v1 / g.
      const double floor = s.h0 + 0.5 * s.d[i], vy = s.vy[i];
      const double v1 = std::sqrt(vy * vy + 2 * g * (s.y[i] - floor));
      const double t1 = (vy + v1) / g;
      const double tau = dt < t1 ? dt : std::fmod(dt - t1, 2 * v1 / g);
      const double y0 = dt < t1 ? s.y[i] - floor : 0.0, v0 = dt < t1 ? vy : v1;
      s.y[i] = static_cast<float>(floor + y0 + v0 * tau - 0.5 * g * tau * tau);
      s.vy[i] = static_cast<float>(v0 - g * tau);
    }
    return s;
  }

 private:
  Snapshot start_;
};

void BM_Render(benchmark::State& state) {
  saltation::render::Renderer renderer(full_frame(state.range(1) != 0), /*raster_threads=*/0);
  const Run run(static_cast<int>(state.range(0)));
  // Untimed frames first, so the trails are at their full length from the first timed one.
  long n = 0;
  for (; n < 100; ++n) renderer.draw(run.frame(n));
  for (auto _ : state) {
    state.PauseTiming();
    const Snapshot snapshot = run.frame(n++);
    state.ResumeTiming();
    const auto& pixels = renderer.draw(snapshot);
    benchmark::DoNotOptimize(pixels.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// Real time: llvmpipe rasterises on its own threads, which the CPU time of this one misses.
BENCHMARK(BM_Render)
    ->ArgNames({"grains", "trails"})
    ->ArgsProduct({{500, 5000}, {0, 1}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

void BM_RenderAndWritePng(benchmark::State& state) {
  // One iteration is a whole run of kFrames frames, from the first consume() to the last file
  // closed in finish(); making the sink (GL context, font atlas) is left out. The trails grow to
  // their full length over the first 50 frames.
  constexpr int kFrames = 120;
  const Run run(static_cast<int>(state.range(0)));
  std::vector<Snapshot> snapshots;
  for (int i = 0; i < kFrames; ++i) snapshots.push_back(run.frame(i));
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("saltation_bench_render_" + std::to_string(::getpid()));
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    saltation::render::FrameSink sink(full_frame(state.range(1) != 0), out.string(),
                                      saltation::render::FrameSinkOptions::replay());
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kFrames; ++i) {
      sink.consume(Snapshot(snapshots[static_cast<std::size_t>(i)]));
    }
    sink.finish();
    state.SetIterationTime(
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::filesystem::remove_all(out);
  state.counters["frames/s"] = benchmark::Counter(static_cast<double>(state.iterations()) * kFrames,
                                                  benchmark::Counter::kIsRate);
}
BENCHMARK(BM_RenderAndWritePng)
    ->ArgNames({"grains", "trails"})
    ->ArgsProduct({{500, 5000}, {0, 1}})
    ->UseManualTime()
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
