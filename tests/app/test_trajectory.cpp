// Recorded trajectories: `run --trajectory` writes the documented binary file, and
// `saltation render` replays it into frames identical, byte for byte, to those rendered during
// the run; other render settings give other frames; a file cut short replays up to its last
// whole frame; `live --trajectory` records too.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace fs = std::filesystem;

namespace {

struct Result {
  int status;
  std::string output;
};

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() / ("saltation-traj-" + name + "-" + std::to_string(::getpid()));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

Result saltation(const std::string& args, const std::string& input = "") {
  const fs::path log = temp("log"), in = temp("in");
  std::ofstream(in) << input;
  const std::string cmd = std::string(SALTATION_EXE) + " " + args + " < " + in.string() + " > " +
                          log.string() + " 2>&1";
  const int raw = std::system(cmd.c_str());
  Result r{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, slurp(log)};
  fs::remove(log), fs::remove(in);
  return r;
}

std::string scene(const std::string& name) {
  return std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/" + name;
}

/// The header and the frame times and grain counts of a trajectory, read as the format says.
struct Parsed {
  nlohmann::json header;
  std::vector<double> t;
  std::vector<std::uint32_t> grains;
};

Parsed parse(const std::string& bytes) {
  Parsed p;
  std::size_t pos = 0;
  auto take = [&](void* dst, std::size_t n) {
    if (pos + n > bytes.size()) throw std::runtime_error("short");
    std::memcpy(dst, bytes.data() + pos, n);
    pos += n;
  };
  char magic[8];
  std::uint32_t version = 0, length = 0;
  take(magic, 8);
  EXPECT_EQ(std::string(magic, 8), "SALTTRJ1");
  take(&version, 4);
  EXPECT_EQ(version, 1u);
  take(&length, 4);
  p.header = nlohmann::json::parse(bytes.substr(pos, length));
  pos += length;
  while (pos < bytes.size()) {
    char tag[4];
    std::uint32_t size = 0;
    take(tag, 4);
    EXPECT_EQ(std::string(tag, 4), "FRAM");
    take(&size, 4);
    const std::size_t start = pos;
    std::int64_t frame = 0;
    double t = 0;
    std::uint32_t n = 0;
    take(&frame, 8);
    take(&t, 8);
    pos += 4 * 8;  // theta, u*, q~, h0
    take(&n, 4);
    EXPECT_EQ(frame, static_cast<std::int64_t>(p.t.size()));
    p.t.push_back(t);
    p.grains.push_back(n);
    pos = start + size;
  }
  return p;
}

const std::string kRender =
    " --set render.fps=100 --set render.width=320 --set render.height=160"
    " --set 'render.overlays=[\"wind\",\"h0\",\"concentration\"]' --set render.color_by=\\\"vx\\\"";

}  // namespace

// A lesson that raises the wind later: the run's colour range covers the largest u* from the
// first frame, and the replay draws it the same.
TEST(Trajectory, ReplayOfALessonKeepsTheRunsColourRange) {
  const fs::path lesson = temp("lesson.toml"), run = temp("lesson_run"),
                 replay = temp("lesson_replay"), traj = temp("lesson.traj");
  std::ofstream(lesson) << slurp(scene("test_small_bed.toml"))
                        << "\n[[event]]\nt = 0.03\nshields = 0.4\n";
  Result r = saltation("run " + lesson.string() + " --set run.duration=0.04" + kRender +
                       " --out " + run.string() + " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  r = saltation("render " + traj.string() + " --out " + replay.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json a, b;
  std::ifstream(run / "frames" / "manifest.json") >> a;
  std::ifstream(replay / "frames" / "manifest.json") >> b;
  EXPECT_EQ(a["color_range"], b["color_range"]);
  EXPECT_EQ(slurp(run / "frames" / "frame_000000.png"),
            slurp(replay / "frames" / "frame_000000.png"));
  for (const auto& p : {run, replay}) fs::remove_all(p);
  fs::remove(lesson);
  fs::remove(traj);
}

TEST(Trajectory, ReplayedFramesEqualTheFramesOfTheRunByteForByte) {
  const fs::path run = temp("run"), replay = temp("replay"), traj = temp("run.traj");
  Result r =
      saltation("run " + scene("test_small_bed.toml") + " --set run.duration=0.06" + kRender +
                " --out " + run.string() + " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  // The file is what trajectory.h documents.
  const Parsed p = parse(slurp(traj));
  EXPECT_EQ(p.header["scene"], "test_small_bed");
  EXPECT_DOUBLE_EQ(p.header["d_mean"].get<double>(), 200e-6);
  EXPECT_DOUBLE_EQ(p.header["width"].get<double>(), 40 * 200e-6);
  EXPECT_EQ(p.header["render"]["color_by"], "vx");
  ASSERT_EQ(p.t.size(), 6u);  // 0.06 s x 100 frames/s
  for (std::size_t k = 0; k < p.t.size(); ++k)
    EXPECT_NEAR(p.t[k], 0.01 * static_cast<double>(k), 1e-5);
  for (auto n : p.grains) EXPECT_EQ(n, 124u + 38u);  // mobile + floor

  r = saltation("render " + traj.string() + " --out " + replay.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(run / "frames")) {
    if (e.path().extension() != ".png") continue;
    ++frames;
    const fs::path other = replay / "frames" / e.path().filename();
    ASSERT_TRUE(fs::exists(other)) << other;
    EXPECT_EQ(slurp(e.path()), slurp(other)) << e.path().filename() << " differs";
  }
  EXPECT_EQ(frames, 6);
  nlohmann::json a, b;
  std::ifstream(run / "frames" / "manifest.json") >> a;
  std::ifstream(replay / "frames" / "manifest.json") >> b;
  EXPECT_EQ(a["frames"], b["frames"]);
  EXPECT_TRUE(fs::exists(replay / "contact_sheet.png"));

  // Other view settings: the same frames, drawn differently; only render.* keys may change.
  const fs::path other = temp("other");
  r = saltation(
      "render " + traj.string() + " --out " + other.string() +
      " --set render.color_by=\\\"speed\\\" --set render.width=200 --set render.height=100 -q");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream(other / "frames" / "manifest.json") >> b;
  EXPECT_EQ(b["frames"].size(), 6u);
  EXPECT_EQ(b["width"], 200);
  EXPECT_NE(slurp(run / "frames" / "frame_000003.png"),
            slurp(other / "frames" / "frame_000003.png"));
  r = saltation("render " + traj.string() + " --out " + other.string() + " --set wind.shields=0.2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("only render.* keys"), std::string::npos) << r.output;
  r = saltation("render " + traj.string() + " --set render.colr_by=vx");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("did you mean render.color_by"), std::string::npos) << r.output;
  fs::remove_all(run), fs::remove_all(replay), fs::remove_all(other);
  fs::remove(traj);
}

TEST(Trajectory, AFileCutShortReplaysItsWholeFramesAndABadFileIsRefused) {
  const fs::path run = temp("cut-run"), traj = temp("cut.traj"), replay = temp("cut-replay");
  Result r = saltation("run " + scene("test_small_bed.toml") +
                       " --set run.duration=0.04 --set render.fps=100 --out " + run.string() +
                       " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string bytes = slurp(traj);
  std::ofstream(traj, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 100);
  r = saltation("render " + traj.string() + " --out " + replay.string() +
                " --set render.width=64 --set render.height=32");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("cut short"), std::string::npos) << r.output;
  nlohmann::json m;
  std::ifstream(replay / "frames" / "manifest.json") >> m;
  EXPECT_EQ(m["frames"].size(), 3u);  // 4 recorded, the last one cut
  std::ofstream(traj, std::ios::trunc) << "not a trajectory\n";
  r = saltation("render " + traj.string() + " --out " + replay.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("not a saltation trajectory"), std::string::npos) << r.output;
  r = saltation("export " + traj.string() + " --format xyz");
  EXPECT_EQ(r.status, 2);
  fs::remove_all(run), fs::remove_all(replay);
  fs::remove(traj);
}

/// The trajectory's bytes with its header replaced by `header` (the frames kept).
std::string with_header(const std::string& bytes, const nlohmann::json& header) {
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, sizeof length);
  const std::string text = header.dump();
  std::string out = bytes.substr(0, 12);
  const auto n = static_cast<std::uint32_t>(text.size());
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  return out + text + bytes.substr(16 + length);
}

// Item 13 and 15 of the robustness issue: a header of the wrong types, a scene name that leads
// out of the output folder, or a frame length past the end of the file is a bad file (exit 2)
// or a cut one, never a crash or a 4 GiB allocation.
TEST(Trajectory, HostileHeadersAndLengthsAreRefusedNotCrashedOn) {
  const fs::path run = temp("hostile-run"), traj = temp("hostile.traj");
  const fs::path replay = temp("hostile-replay");
  Result r = saltation("run " + scene("test_small_bed.toml") +
                       " --set run.duration=0.02 --set render.fps=100 --out " + run.string() +
                       " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string bytes = slurp(traj);
  const nlohmann::json header = parse(bytes).header;

  for (const auto& [key, value] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"scene", 5}, {"scene", "../../escape"}, {"render", "wide"}, {"parameters", 1}}) {
    nlohmann::json bad = header;
    bad[key] = value;
    std::ofstream(traj, std::ios::binary | std::ios::trunc) << with_header(bytes, bad);
    r = saltation("render " + traj.string() + " --out " + replay.string());
    EXPECT_EQ(r.status, 2) << key << " = " << value << ": " << r.output;
    EXPECT_NE(r.output.find("bad trajectory header"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(replay)) << key;
  }

  // The first frame's length (after its tag) says 4 GiB.
  std::string huge = bytes;
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, sizeof length);
  const std::uint32_t four_gib = 0xffffffffu;
  std::memcpy(huge.data() + 16 + length + 4, &four_gib, sizeof four_gib);
  std::ofstream(traj, std::ios::binary | std::ios::trunc) << huge;
  r = saltation("export " + traj.string() + " --format xyz --out " + replay.string() + ".xyz");
  EXPECT_NE(r.output.find("cut short"), std::string::npos) << r.output;
  EXPECT_TRUE(r.status == 0 || r.status == 2) << r.output;
  fs::remove_all(run), fs::remove_all(replay);
  fs::remove(traj), fs::remove_all(replay.string() + ".xyz");
}

TEST(Trajectory, LiveSessionsRecordToo) {
  const fs::path out = temp("live"), traj = temp("live.traj");
  Result r = saltation("live " + scene("test_small_bed.toml") + " --set render.fps=100 --out " +
                           out.string() + " --trajectory " + traj.string(),
                       "run 0.02\nset wind.lift 0.425\nrun 0.03\n");
  ASSERT_EQ(r.status, 0) << r.output;
  const Parsed p = parse(slurp(traj));
  ASSERT_EQ(p.t.size(), 6u);  // t = 0, 0.01, ..., 0.05
  for (std::size_t k = 0; k < p.t.size(); ++k)
    EXPECT_NEAR(p.t[k], 0.01 * static_cast<double>(k), 1e-5) << k;
  nlohmann::json s;
  std::ifstream(out / "summary.json") >> s;
  EXPECT_EQ(s["session"]["trajectory"], traj.string());
  fs::remove_all(out);
  fs::remove(traj);
}

// After the tests above: app/trajectory.h brings in namespace saltation, which would make the
// file's saltation() helper ambiguous.
#include "app/trajectory.h"

TEST(Trajectory, RenderSettingsRoundTripThroughTheHeader) {
  saltation::RenderSection r;
  r.fps = 1000, r.playback_fps = 25, r.trails = 0.05, r.title = "Onset";
  const saltation::RenderSection back = saltation::render_from_json(saltation::render_to_json(r));
  EXPECT_EQ(back.playback_fps, 25);
  EXPECT_EQ(back.trails, 0.05);
  EXPECT_EQ(back.title, "Onset");
  // A file from before playback_fps existed played in real time, and still does.
  nlohmann::json old = saltation::render_to_json(r);
  old.erase("playback_fps");
  EXPECT_EQ(saltation::render_from_json(old).playback_fps, 1000);
}
