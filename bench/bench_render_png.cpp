// PNG writing of 1920 x 576 frames: write_png (src/render/png_io.cpp) against the libpng writer
// it replaced (zlib level 1, no filter), on the same frames: the synthetic scene with 500 and
// 5000 grains and every overlay, and any PNG files named on the command line (decoded, then
// written again). CPU time, frames/s and bytes per frame; at the end the medians over the
// repetitions side by side. The renderer needs >= 100 frames/s, PNG writing included, on 2 cores.
//   ./build/bench_render_png --benchmark_repetitions=5 --benchmark_enable_random_interleaving \
//       /work/pngframes/frame_000063.png
#include <benchmark/benchmark.h>
#include <png.h>
#include <unistd.h>

#include <algorithm>
#include <csetjmp>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <map>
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

using Writer = void (*)(const std::string&, const std::uint8_t*, int, int);
constexpr const char* kOld = "libpng_level1";
constexpr const char* kNew = "write_png";

void BM_WritePng(benchmark::State& state, const Image* frame, Writer write) {
  const fs::path path = fs::temp_directory_path() /
                        ("saltation_bench_png_" + std::to_string(::getpid()) + ".png");
  for (auto _ : state) write(path.string(), frame->rgba.data(), frame->width, frame->height);
  state.counters["frames/s"] =
      benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["bytes/frame"] = static_cast<double>(fs::file_size(path));
  fs::remove(path);
}

/// The console table, then per frame the medians of the two writers and their ratios.
class SideBySide : public benchmark::ConsoleReporter {
 public:
  SideBySide() : ConsoleReporter(OO_Tabular) {}
  void ReportRuns(const std::vector<Run>& runs) override {
    ConsoleReporter::ReportRuns(runs);
    for (const Run& run : runs) {
      if (run.run_type != Run::RT_Iteration || run.error_occurred) continue;
      const std::string name = run.run_name.function_name;  // WritePng/<frame>/<writer>
      const std::size_t slash = name.rfind('/');
      Samples& samples = frames_[name.substr(0, slash)][name.substr(slash + 1)];
      samples.ms.push_back(run.GetAdjustedCPUTime());
      samples.bytes = run.counters.at("bytes/frame");
    }
  }
  void Finalize() override {
    ConsoleReporter::Finalize();
    std::printf("\n%-44s %22s %22s %9s %6s\n", "median CPU time per frame", kOld, kNew, "speed-up",
                "size");
    for (auto& [frame, writers] : frames_) {
      if (!writers.count(kOld) || !writers.count(kNew)) continue;
      Samples &old = writers[kOld], &now = writers[kNew];
      std::printf("%-44s %8.2f ms %9.0f B %8.2f ms %9.0f B %8.2fx %5.2fx\n", frame.c_str(),
                  median(old.ms), old.bytes, median(now.ms), now.bytes,
                  median(old.ms) / median(now.ms), now.bytes / old.bytes);
    }
  }

 private:
  struct Samples {
    std::vector<double> ms;
    double bytes = 0;
  };
  static double median(std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v.size() % 2 ? v[v.size() / 2] : (v[v.size() / 2 - 1] + v[v.size() / 2]) / 2;
  }
  std::map<std::string, std::map<std::string, Samples>> frames_;
};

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
    for (const auto& [label, writer] : {std::pair{kOld, &write_png_libpng},
                                        std::pair{kNew, static_cast<Writer>(&saltation::render::write_png)}})
      benchmark::RegisterBenchmark(("WritePng/" + name + "/" + label).c_str(), BM_WritePng,
                                   &image, writer)
          ->Unit(benchmark::kMillisecond);
  SideBySide reporter;
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
}
