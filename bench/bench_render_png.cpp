// PNG writing of 1920 x 576 frames: write_png (src/render/png_io.cpp) against the libpng writer
// it replaced (zlib level 1, no filter), on the same frames: the synthetic scene with 500 and
// 5000 grains and every overlay, and any PNG files named on the command line (decoded, then
// written again). Each iteration writes the frame with both, one after the other, so the two
// see the same machine: a loaded one moves both but not much their ratio. Time is write_png's
// CPU time per frame; the counters give frames/s and bytes per frame of both, and the ratios.
// The renderer needs >= 100 frames/s, PNG writing included, on 2 cores.
//   ./build/bench_render_png --benchmark_repetitions=5 --benchmark_counters_tabular=true \
//       --benchmark_report_aggregates_only=true /work/pngframes/frame_000063.png
#include <benchmark/benchmark.h>
#include <png.h>
#include <time.h>
#include <unistd.h>

#include <csetjmp>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "../tests/render/synthetic_snapshot.h"
#include "render/png_io.h"
#include "render/renderer.h"

namespace {

namespace fs = std::filesystem;
using saltation::render::Image;

/// The writer before this one, for comparison: libpng from the RGBA rows (the filler byte
/// skipped), zlib level 1, no filter.
void write_png_libpng(const std::string& path, const std::uint8_t* rgba, int width, int height) {
  std::FILE* file = std::fopen(path.c_str(), "wb");
  if (!file) throw std::runtime_error("cannot open " + path);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png_create_info_struct(png);
  std::vector<png_bytep> rows(static_cast<std::size_t>(height));
  for (std::size_t y = 0; y < rows.size(); ++y)
    rows[y] = const_cast<png_bytep>(rgba + y * static_cast<std::size_t>(width) * 4);
  if (setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(file);
    throw std::runtime_error("libpng failed on " + path);
  }
  png_init_io(png, file);
  png_set_IHDR(png, info, static_cast<png_uint_32>(width), static_cast<png_uint_32>(height), 8,
               PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  png_set_compression_level(png, 1);
  png_set_filter(png, PNG_FILTER_TYPE_BASE, PNG_FILTER_NONE);
  png_write_info(png, info);
  png_set_filler(png, 0, PNG_FILLER_AFTER);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  std::fclose(file);
}

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

void BM_WritePng(benchmark::State& state, const Image* frame) {
  const std::string stem =
      (fs::temp_directory_path() / ("saltation_bench_png_" + std::to_string(::getpid()))).string();
  const std::string old_path = stem + "_libpng.png", new_path = stem + ".png";
  double old_seconds = 0, new_seconds = 0;
  for (auto _ : state) {
    const double start = cpu_seconds();
    write_png_libpng(old_path, frame->rgba.data(), frame->width, frame->height);
    const double middle = cpu_seconds();
    saltation::render::write_png(new_path, frame->rgba, frame->width, frame->height);
    const double end = cpu_seconds();
    old_seconds += middle - start;
    new_seconds += end - middle;
    state.SetIterationTime(end - middle);
  }
  const auto n = static_cast<double>(state.iterations());
  const auto old_bytes = static_cast<double>(fs::file_size(old_path));
  const auto new_bytes = static_cast<double>(fs::file_size(new_path));
  state.counters["frames/s"] = n / new_seconds;
  state.counters["libpng frames/s"] = n / old_seconds;
  state.counters["speed-up"] = old_seconds / new_seconds;
  state.counters["bytes"] = new_bytes;
  state.counters["libpng bytes"] = old_bytes;
  state.counters["size ratio"] = new_bytes / old_bytes;
  fs::remove(old_path);
  fs::remove(new_path);
}

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  std::deque<std::pair<std::string, Image>> frames;  // stable addresses for the benchmarks
  saltation::RenderSection render;
  render.enabled = true;
  render.width = 1920;
  render.height = 576;
  render.overlays = {"wind", "concentration", "momentum", "h0"};
  saltation::render::Renderer renderer(render);
  for (int grains : {500, 5000}) {
    const auto& rgba = renderer.draw(saltation::render::testing::saltation_snapshot(grains));
    frames.emplace_back("synthetic_" + std::to_string(grains) + "_grains",
                        Image{renderer.width(), renderer.height(), rgba});
  }
  for (int i = 1; i < argc; ++i)  // what Initialize left: PNG files
    frames.emplace_back(fs::path(argv[i]).stem().string(), saltation::render::read_png(argv[i]));
  for (const auto& [name, image] : frames)
    benchmark::RegisterBenchmark(("WritePng/" + name).c_str(), BM_WritePng, &image)
        ->UseManualTime()
        ->Unit(benchmark::kMillisecond);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
}
