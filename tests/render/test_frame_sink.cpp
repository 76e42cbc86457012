// The FrameSink writes every frame it is given, in PNG, a manifest and a movie, and loses none
// when the producer outruns it.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "render/frame_sink.h"
#include "render/movie_writer.h"
#include "render/png_io.h"
#include "render/renderer.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

namespace fs = std::filesystem;
using testing::ScratchDir;
using testing::small_scene;
using testing::small_section;

std::string read_file(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// Frame i of the small scene with its grains in flight taken out (nothing moves under the
/// header) and the rest moving (1 + 2.25 i) times as fast: the run's largest u* is 0.5 m/s.
Snapshot speeding_bed(int i) {
  const Snapshot s = small_scene(i);
  Snapshot kept = testing::grains_below(s, 1.5 * s.d_mean);
  for (float& vx : kept.vx) vx *= static_cast<float>(1 + 2.25 * i);
  kept.u_star_max = 0.5;
  return kept;
}

/// Pushes frames 0 .. n-1 of the small scene through a sink into `out`.
void run_sink(const RenderSection& render, const fs::path& out, int n,
              FrameSinkOptions options = {}) {
  FrameSink sink(render, out.string(), options);
  for (int i = 0; i < n; ++i) sink.consume(small_scene(i));
  sink.finish();
}

/// Output of a command (stdout), or "" when it cannot run.
std::string command_output(const std::string& command) {
  std::string out;
  if (std::FILE* pipe = ::popen(command.c_str(), "r")) {
    std::array<char, 256> buffer;
    while (std::fgets(buffer.data(), buffer.size(), pipe)) out += buffer.data();
    ::pclose(pipe);
  }
  return out;
}

TEST(FrameSink, WritesEveryFrameAndAManifestOfThem) {
  ScratchDir out("manifest");
  const RenderSection render = small_section({"wind", "h0"});
  constexpr int kFrames = 7;
  run_sink(render, out.path(), kFrames);

  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(out.path() / "frames" / "manifest.json"));
  EXPECT_EQ(manifest["width"], 480);
  EXPECT_EQ(manifest["height"], 144);
  EXPECT_EQ(manifest["fps"], render.fps);
  EXPECT_EQ(manifest["color_by"], "speed");
  EXPECT_EQ(manifest["overlays"], nlohmann::json({"wind", "h0"}));
  ASSERT_EQ(manifest["frames"].size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const nlohmann::json& entry = manifest["frames"][static_cast<std::size_t>(i)];
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", i);
    EXPECT_EQ(entry["index"], i);
    EXPECT_EQ(entry["file"], name);
    EXPECT_DOUBLE_EQ(entry["t"].get<double>(), small_scene(i).t);
    EXPECT_DOUBLE_EQ(entry["q_tilde"].get<double>(), small_scene(i).q_tilde);
    EXPECT_DOUBLE_EQ(entry["theta"].get<double>(), small_scene(i).theta);
    EXPECT_TRUE(fs::exists(out.path() / "frames" / name)) << name;
  }
  EXPECT_FALSE(fs::exists(out.path() / "frames" / "frame_000007.png"));
  EXPECT_TRUE(fs::exists(out.path() / "contact_sheet.png"));
}

TEST(FrameSink, FrameFileHoldsWhatTheRendererDraws) {
  ScratchDir out("content");
  const RenderSection render = small_section({"wind", "concentration", "momentum", "h0"});
  run_sink(render, out.path(), 3);
  Renderer renderer(render);
  const std::vector<std::uint8_t>& drawn = renderer.draw(small_scene(2));
  const Image written = read_png((out.path() / "frames" / "frame_000002.png").string());
  ASSERT_EQ(written.rgba.size(), drawn.size());
  for (std::size_t i = 0; i < drawn.size(); i += 4)  // RGB compared: the file has no alpha
    ASSERT_TRUE(written.rgba[i] == drawn[i] && written.rgba[i + 1] == drawn[i + 1] &&
                written.rgba[i + 2] == drawn[i + 2])
        << "pixel " << i / 4;
}

TEST(FrameSink, SameSnapshotsGiveBitIdenticalFiles) {
  ScratchDir first("identical_a"), second("identical_b");
  const RenderSection render = small_section({"wind", "concentration", "momentum", "h0"});
  run_sink(render, first.path(), 5);
  run_sink(render, second.path(), 5, {.queue_capacity = 1, .encoder_threads = 1});
  for (int i = 0; i < 5; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%06d.png", i);
    const std::string a = read_file(first.path() / "frames" / name);
    ASSERT_FALSE(a.empty());
    EXPECT_EQ(a, read_file(second.path() / "frames" / name)) << name;
  }
  EXPECT_EQ(read_file(first.path() / "contact_sheet.png"),
            read_file(second.path() / "contact_sheet.png"));
}

TEST(FrameSink, TinyQueueLosesNoFrame) {
  ScratchDir out("backpressure");
  constexpr int kFrames = 60;
  FrameSink sink(small_section(), out.str(), {.queue_capacity = 1, .encoder_threads = 1});
  for (int i = 0; i < kFrames; ++i) sink.consume(small_scene(i));  // far faster than PNG
  sink.finish();
  EXPECT_EQ(sink.frames_written(), static_cast<std::size_t>(kFrames));
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(out.path() / "frames" / "manifest.json"));
  ASSERT_EQ(manifest["frames"].size(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i)
    EXPECT_EQ(manifest["frames"][static_cast<std::size_t>(i)]["index"], i);
  std::size_t files = 0;
  for (const auto& entry : fs::directory_iterator(out.path() / "frames"))
    files += entry.path().extension() == ".png";
  EXPECT_EQ(files, static_cast<std::size_t>(kFrames));
}

TEST(FrameSink, SkipsSnapshotsOutsideTheRenderedTimeWindow) {
  ScratchDir out("window");
  RenderSection render = small_section();
  render.t_start = 0.515;  // small_scene(i).t = 0.5 + 0.01 i: frames 2 .. 4
  render.t_end = 0.545;
  run_sink(render, out.path(), 8);
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(out.path() / "frames" / "manifest.json"));
  ASSERT_EQ(manifest["frames"].size(), 3u);
  EXPECT_EQ(manifest["frames"][0]["index"], 2);
  EXPECT_EQ(manifest["frames"][2]["index"], 4);
}

TEST(FrameSink, MovieHasOneFramePerSnapshot) {
  if (MovieWriter::find_ffmpeg().empty() || command_output("command -v ffprobe").empty())
    GTEST_SKIP() << "ffmpeg or ffprobe is not on PATH";
  ScratchDir out("movie");
  RenderSection render = small_section({"wind"});
  render.movie = "run.mp4";
  constexpr int kFrames = 12;
  FrameSink sink(render, out.str());
  for (int i = 0; i < kFrames; ++i) sink.consume(small_scene(i));
  sink.finish();
  EXPECT_TRUE(sink.movie_written()) << sink.movie_status();
  const std::string counted = command_output(
      "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames "
      "-of csv=p=0 '" +
      (out.path() / "run.mp4").string() + "'");
  EXPECT_EQ(std::atoi(counted.c_str()), kFrames) << "ffprobe said: " << counted;
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(out.path() / "frames" / "manifest.json"));
  EXPECT_EQ(manifest["movie"], "run.mp4");
  EXPECT_EQ(manifest["movie_written"], true);
}

TEST(FrameSink, MoviePlaysAtThePlaybackRateWithItsColoursTagged) {
  if (MovieWriter::find_ffmpeg().empty() || command_output("command -v ffprobe").empty())
    GTEST_SKIP() << "ffmpeg or ffprobe is not on PATH";
  ScratchDir out("slow_motion");
  RenderSection render = small_section({"wind", "h0"});
  render.movie = "run.mp4";
  render.fps = 300;  // sampled at 300 frames per simulated second, played at 25: 12x slow
  render.playback_fps = 25;
  run_sink(render, out.path(), 10);
  const std::string probed = command_output(
      "ffprobe -v error -select_streams v:0 -show_entries "
      "stream=r_frame_rate,pix_fmt,color_space,color_primaries,color_transfer,color_range "
      "-of default=noprint_wrappers=1 '" +
      (out.path() / "run.mp4").string() + "'");
  EXPECT_NE(probed.find("r_frame_rate=25/1"), std::string::npos) << probed;
  EXPECT_NE(probed.find("pix_fmt=yuv420p"), std::string::npos) << probed;
  EXPECT_NE(probed.find("color_space=bt709"), std::string::npos) << probed;
  EXPECT_NE(probed.find("color_primaries=bt709"), std::string::npos) << probed;
  EXPECT_NE(probed.find("color_transfer=bt709"), std::string::npos) << probed;
  EXPECT_NE(probed.find("color_range=tv"), std::string::npos) << probed;
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(out.path() / "frames" / "manifest.json"));
  EXPECT_EQ(manifest["playback_fps"], 25);
  EXPECT_EQ(manifest["slow_motion"], 12);
}

TEST(FrameSink, OneColourRangeForEveryFrameRecordedInTheManifest) {
  ScratchDir out("colour_range");
  const RenderSection render = small_section({"wind"});
  // Frames whose grains speed up tenfold: a per-frame scale would change the bar's labels.
  constexpr int kFrames = 5;
  {
    FrameSink sink(render, out.str());
    for (int i = 0; i < kFrames; ++i) sink.consume(speeding_bed(i));  // 4 u* = 2 m/s
    sink.finish();
  }
  const nlohmann::json manifest =
      nlohmann::json::parse(read_file(out.path() / "frames" / "manifest.json"));
  EXPECT_EQ(manifest["color_range"], nlohmann::json::array({0, 2}));
  // The colour bar and its labels, pixel for pixel the same in every frame.
  Renderer probe(render);
  probe.draw(speeding_bed(0));
  const Box bar = probe.layout().color_bar;
  const int top = static_cast<int>(bar.top) - 2;
  const int bottom = static_cast<int>(bar.bottom) + 2 + probe.layout().text.back().bottom -
                     probe.layout().text.back().top;
  const Image frame0 = read_png((out.path() / "frames" / "frame_000000.png").string());
  for (int i = 1; i < kFrames; ++i) {
    const Image frame =
        read_png((out.path() / "frames" / ("frame_00000" + std::to_string(i) + ".png")).string());
    int differing = 0;
    for (int y = top; y < std::min(bottom + 12, frame.height); ++y)
      for (int x = static_cast<int>(bar.left) - 8; x < frame.width; ++x)
        if (testing::difference(testing::pixel(frame.rgba, frame.width, x, y),
                                testing::pixel(frame0.rgba, frame0.width, x, y)) > 0)
          ++differing;
    EXPECT_EQ(differing, 0) << "frame " << i;
  }
}

TEST(FrameSink, FailingFfmpegCostsTheMovieButNotTheFrames) {
  if (MovieWriter::find_ffmpeg().empty()) GTEST_SKIP() << "ffmpeg is not on PATH";
  ScratchDir out("ffmpeg_fails");
  RenderSection render = small_section();
  render.movie = "no_such_folder/run.mp4";  // ffmpeg cannot open its output
  FrameSink sink(render, out.str());
  for (int i = 0; i < 4; ++i) sink.consume(small_scene(i));
  EXPECT_NO_THROW(sink.finish());
  EXPECT_NE(sink.movie_status().find("movie failed"), std::string::npos) << sink.movie_status();
  EXPECT_NE(sink.movie_status().find("ffmpeg"), std::string::npos) << sink.movie_status();
  EXPECT_FALSE(sink.movie_written());
  EXPECT_EQ(sink.frames_written(), 4u);
  EXPECT_TRUE(fs::exists(out.path() / "frames" / "manifest.json"));
}

TEST(FrameSink, GifMovieIsWritten) {
  if (MovieWriter::find_ffmpeg().empty()) GTEST_SKIP() << "ffmpeg is not on PATH";
  ScratchDir out("gif");
  RenderSection render = small_section();
  render.movie = "run.gif";
  run_sink(render, out.path(), 3);
  const std::string gif = read_file(out.path() / "run.gif");
  EXPECT_EQ(gif.substr(0, 6), "GIF89a");
}

TEST(FrameSink, WithoutFfmpegStillWritesTheFramesAndSaysSo) {
  ScratchDir out("no_ffmpeg"), empty_path("empty_path");
  const std::string saved_path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", empty_path.str().c_str(), 1);
  RenderSection render = small_section();
  render.movie = "run.mp4";
  std::unique_ptr<FrameSink> sink;
  try {
    sink = std::make_unique<FrameSink>(render, out.str());
  } catch (...) {
    ::setenv("PATH", saved_path.c_str(), 1);
    throw;
  }
  ::setenv("PATH", saved_path.c_str(), 1);
  for (int i = 0; i < 3; ++i) sink->consume(small_scene(i));
  sink->finish();
  EXPECT_FALSE(sink->movie_written());
  EXPECT_NE(sink->movie_status().find("ffmpeg not found"), std::string::npos)
      << sink->movie_status();
  EXPECT_EQ(sink->frames_written(), 3u);
  EXPECT_FALSE(fs::exists(out.path() / "run.mp4"));
}

TEST(FrameSink, UnwritableOutputFolderIsAClearError) {
  ScratchDir out("unwritable");
  std::ofstream(out.path() / "a_file") << "not a folder";
  try {
    FrameSink sink(small_section(), (out.path() / "a_file").string());
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot create"), std::string::npos) << e.what();
  }
}

TEST(FrameSink, FactoryMakesAWorkingSink) {
  ScratchDir out("factory");
  std::unique_ptr<SnapshotSink> sink = make_frame_sink(small_section(), out.str());
  sink->consume(small_scene(0));
  sink->finish();
  EXPECT_TRUE(fs::exists(out.path() / "frames" / "frame_000000.png"));
}

}  // namespace
}  // namespace saltation::render
