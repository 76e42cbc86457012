// Frames per second of the renderer at 1920 x 576 with every overlay, for 500 and 5000 grains:
// drawing alone (Renderer::draw, read back included), and drawing plus PNG files through the
// FrameSink, whose encoder threads overlap the render thread. Target: >= 100 frames/s with 500
// grains including PNG writing on this 2-core machine.
//   ./build-render/bench_render
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "../tests/render/synthetic_snapshot.h"
#include "render/frame_sink.h"
#include "render/renderer.h"

namespace {

using saltation::RenderSection;
using saltation::Snapshot;

RenderSection full_frame() {
  RenderSection render;
  render.enabled = true;
  render.width = 1920;
  render.height = 576;
  render.overlays = {"wind", "concentration", "momentum", "h0"};
  return render;
}

/// A few distinct frames of the same scene (grains moved), cycled through by the benchmarks.
std::vector<Snapshot> frames(int grains) {
  std::vector<Snapshot> snapshots;
  for (std::uint32_t seed = 1; seed <= 8; ++seed)
    snapshots.push_back(saltation::render::testing::saltation_snapshot(grains, 250, 75, seed));
  return snapshots;
}

void BM_Render(benchmark::State& state) {
  saltation::render::Renderer renderer(full_frame());
  const std::vector<Snapshot> snapshots = frames(static_cast<int>(state.range(0)));
  std::size_t n = 0;
  for (auto _ : state) {
    const auto& pixels = renderer.draw(snapshots[n++ % snapshots.size()]);
    benchmark::DoNotOptimize(pixels.data());
  }
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
// Real time: llvmpipe rasterises on its own threads, which the CPU time of this one misses.
BENCHMARK(BM_Render)->Arg(500)->Arg(5000)->UseRealTime()->Unit(benchmark::kMillisecond);

void BM_RenderAndWritePng(benchmark::State& state) {
  // One iteration is a whole run of kFrames frames, from the first consume() to the last file
  // closed in finish(); making the sink (GL context, font atlas) is left out.
  constexpr int kFrames = 120;
  const std::vector<Snapshot> snapshots = frames(static_cast<int>(state.range(0)));
  const std::filesystem::path out = std::filesystem::temp_directory_path() /
                                    ("saltation_bench_render_" + std::to_string(::getpid()));
  for (auto _ : state) {
    std::filesystem::remove_all(out);
    saltation::render::FrameSink sink(full_frame(), out.string());
    const auto start = std::chrono::steady_clock::now();
    for (int i = 0; i < kFrames; ++i) {
      Snapshot snapshot = snapshots[static_cast<std::size_t>(i) % snapshots.size()];
      snapshot.frame = i;
      sink.consume(std::move(snapshot));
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
    ->Arg(500)
    ->Arg(5000)
    ->UseManualTime()
    ->Iterations(3)
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
