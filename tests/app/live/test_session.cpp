// What a live session makes of its frames: snapshots, and recordings that are each their own
// numbered sequence with a movie.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "app/cli_harness.h"

namespace fs = std::filesystem;

namespace {

using namespace saltation::testing::cli;

fs::path temp(const std::string& name) {
  return saltation::testing::cli::temp("live-session", name);
}

}  // namespace

TEST(Live, ScriptSnapshotsAndRecordingWriteFrames) {
  const fs::path out = temp("frames");
  const Streams r = run_with_input(
      "live " + scene("test_small_bed.toml") +
          " --set render.width=160 --set render.height=96 --set render.fps=100 --out " +
          out.string(),
      "snapshot start.png\ncaption grains in the wind\nrecord on\nrun 0.05\nrecord off\nrun 0.02\n"
      "snapshot sub/end.png\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(fs::exists(out / "start.png"));
  EXPECT_TRUE(fs::exists(out / "sub" / "end.png"));
  const fs::path frames = out / "recording_1" / "frames";
  const auto manifest = read_json(frames / "manifest.json");
  ASSERT_GE(manifest["frames"].size(), 5u);
  EXPECT_LE(manifest["frames"].size(), 6u);
  for (const auto& f : manifest["frames"]) {
    EXPECT_TRUE(fs::exists(frames / f["file"].get<std::string>()));
    EXPECT_EQ(f["caption"], "grains in the wind");
  }
  EXPECT_NE(read_text(out / "start.png"), read_text(out / "sub" / "end.png"));
  fs::remove_all(out);
}

TEST(Live, EachRecordingIsItsOwnSequenceFromZeroWithAMovie) {
  const fs::path out = temp("recordings");
  const bool ffmpeg = std::system("command -v ffmpeg > /dev/null 2>&1") == 0;
  // Two recordings; the second is still on when the script ends.
  const Streams r = run_with_input(
      "live " + scene("test_small_bed.toml") +
          " --set render.width=160 --set render.height=96 --set render.fps=100 --out " +
          out.string(),
      "run 0.03\nrecord on\nrun 0.05\nrecord off\nrun 0.02\nrecord on\nrun 0.03\n");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_FALSE(fs::exists(out / "frames")) << "no frames numbered from the session's start";
  const std::vector<std::pair<int, std::size_t>> expected = {{1, 5}, {2, 3}};
  for (const auto& [n, count] : expected) {
    const std::string name = "recording_" + std::to_string(n);
    const fs::path dir = out / name;
    const auto manifest = read_json(dir / "frames" / "manifest.json");
    ASSERT_NEAR(static_cast<double>(manifest["frames"].size()), static_cast<double>(count), 1)
        << name;
    for (std::size_t k = 0; k < manifest["frames"].size(); ++k) {
      const auto& f = manifest["frames"][k];
      EXPECT_EQ(f["index"], k) << name;
      char file[32];
      std::snprintf(file, sizeof file, "frame_%06zu.png", k);
      EXPECT_EQ(f["file"], file) << name;
      EXPECT_TRUE(fs::exists(dir / "frames" / file)) << name << "/" << file;
    }
    const fs::path movie = dir / (name + ".mp4");
    // Where it went, on stderr once the session is over.
    EXPECT_NE(r.err.find("recording " + std::to_string(n) + ": "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find((dir / "frames").string()), std::string::npos) << r.err;
    if (!ffmpeg) {
      EXPECT_NE(r.err.find("ffmpeg not on PATH"), std::string::npos) << r.err;
      continue;
    }
    ASSERT_TRUE(fs::exists(movie)) << r.err;
    EXPECT_EQ(manifest["movie_written"], true);
    EXPECT_NE(r.err.find(movie.string()), std::string::npos) << r.err;
    if (std::system("command -v ffprobe > /dev/null 2>&1") == 0) {
      const fs::path count_file = temp("recording-count");
      std::system(("ffprobe -v error -count_frames -select_streams v:0 -show_entries "
                   "stream=nb_read_frames -of csv=p=0 " +
                   movie.string() + " > " + count_file.string())
                      .c_str());
      EXPECT_EQ(std::stoul("0" + read_text(count_file)), manifest["frames"].size()) << name;
      fs::remove(count_file);
    }
  }
  const auto s = read_json(out / "summary.json");
  ASSERT_EQ(s["session"]["recordings"].size(), 2u);
  EXPECT_EQ(s["session"]["recordings"][0]["folder"], (out / "recording_1").string());
  // A second session into the same folder goes on with recording_3, and mixes nothing.
  const std::string second = read_text(out / "recording_2" / "frames" / "manifest.json");
  const Streams again = run_with_input(
      "live " + scene("test_small_bed.toml") +
          " --set render.width=160 --set render.height=96 --set render.fps=100 --out " +
          out.string(),
      "record on\nrun 0.02\n");
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_TRUE(fs::exists(out / "recording_3" / "frames" / "frame_000000.png"));
  EXPECT_EQ(read_text(out / "recording_2" / "frames" / "manifest.json"), second);
  fs::remove_all(out);
}
