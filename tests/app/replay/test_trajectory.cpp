// Recorded trajectories: `run --trajectory` writes the documented binary file, and
// `saltation render` replays it into frames identical, byte for byte, to those rendered during
// the run; other render settings give other frames; a file cut short replays up to its last
// whole frame; a file changed after it was written is refused, whichever byte changed;
// `live --trajectory` records too.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <new>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_harness.h"
#include "app/replay/trajectory.h"
#include "core/provenance.h"

namespace fs = std::filesystem;
using saltation::testing::cli::Result;

namespace {

fs::path temp(const std::string& name) {
  return saltation::testing::cli::temp("traj", name);
}

std::string slurp(const fs::path& p) {
  return saltation::testing::cli::read_text(p);
}

void write(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

/// The program with `args`, `input` on its standard input.
Result run_saltation(const std::string& args, const std::string& input = "") {
  const fs::path in = temp("in");
  write(in, input);
  Result r = saltation::testing::cli::run(args + " < " + in.string());
  fs::remove(in);
  return r;
}

std::string scene(const std::string& name) {
  return std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/" + name;
}

/// The header and the frame times and grain counts of a trajectory, read as the format says
/// (the checksums included).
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
  EXPECT_EQ(version, 2u);
  take(&length, 4);
  p.header = nlohmann::json::parse(bytes.substr(pos, length));
  pos += length;
  std::uint64_t sum = 0;
  take(&sum, 8);
  EXPECT_EQ(sum, saltation::fingerprint(bytes.substr(0, pos - 8))) << "header checksum";
  while (pos < bytes.size()) {
    const std::size_t frame_start = pos;
    char tag[4];
    std::uint32_t size = 0, inverted = 0;
    take(tag, 4);
    EXPECT_EQ(std::string(tag, 4), "FRAM");
    take(&size, 4);
    take(&inverted, 4);
    EXPECT_EQ(inverted, ~size);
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
    take(&sum, 8);
    EXPECT_EQ(sum, saltation::fingerprint(bytes.substr(frame_start, pos - 8 - frame_start)))
        << "frame " << p.t.size() - 1 << " checksum";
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
  Result r = run_saltation("run " + lesson.string() + " --set run.duration=0.04" + kRender +
                           " --out " + run.string() + " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  r = run_saltation("render " + traj.string() + " --out " + replay.string() + " -q");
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

// A relative --trajectory lands in the output folder, like every other output, for run and live,
// and summary.json says where it went.
TEST(Trajectory, ARelativeTrajectoryLandsInTheOutputFolderAndTheSummaryNamesIt) {
  const fs::path run = temp("relative_run"), live = temp("relative_live");
  Result r = run_saltation("run " + scene("test_small_bed.toml") +
                           " --set run.duration=0.01 --set render.fps=100 --no-render --out " +
                           run.string() + " --trajectory rec.traj -q");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(run / "rec.traj"));
  nlohmann::json s;
  std::ifstream(run / "summary.json") >> s;
  EXPECT_EQ(s["trajectory"], (run / "rec.traj").string());
  r = run_saltation("live " + scene("test_small_bed.toml") + " --out " + live.string() +
                        " --trajectory sub/rec.traj -q",
                    "run 0.01\n");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(live / "sub" / "rec.traj"));
  std::ifstream(live / "summary.json") >> s;
  EXPECT_EQ(s["session"]["trajectory"], (live / "sub" / "rec.traj").string());
  fs::remove_all(run), fs::remove_all(live);
}

// A trajectory that could not be written (a full device, a folder, a folder that is not there,
// a relative path out of the output folder) was found out after the bed had settled, with exit 1
// and the output folder left behind. Now it is bad input, said before the bed is prepared.
TEST(Trajectory, AnUnwritableTrajectoryIsRefusedBeforeTheBedAndLeavesNoFolder) {
  const fs::path out = temp("unwritable-out"), folder = temp("unwritable-folder");
  fs::remove_all(out);
  fs::create_directories(folder);
  for (const std::string& file :
       {std::string("/dev/full"), folder.string(), (folder / "missing" / "x.traj").string(),
        std::string("../x.traj"), std::string("."), std::string("sub/")}) {
    for (const std::string command : {"run", "live"}) {
      SCOPED_TRACE(command + " --trajectory " + file);
      const Result r = run_saltation(command + " " + scene("test_small_bed.toml") +
                                         " --set run.duration=0.02 --set render.fps=100 --out " +
                                         out.string() + " --trajectory '" + file + "'",
                                     "run 0.02\n");
      EXPECT_EQ(r.status, 2) << r.output;
      EXPECT_NE(r.output.find("--trajectory " + file + ": "), std::string::npos) << r.output;
      EXPECT_EQ(r.output.find("preparing"), std::string::npos) << "the bed was prepared first";
      EXPECT_FALSE(fs::exists(out));
    }
  }
  const Result full = run_saltation("run " + scene("test_small_bed.toml") + " --out " +
                                    out.string() + " --trajectory /dev/full");
  EXPECT_NE(full.output.find("No space left on device"), std::string::npos) << full.output;
  // A file in a folder that is there: written, and nothing else is left beside it (the check
  // writes a byte into the folder and takes it back).
  const Result r = run_saltation("run " + scene("test_small_bed.toml") +
                                 " --set run.duration=0.02 --set render.fps=100 -q --out " +
                                 out.string() + " --trajectory " + (folder / "x.traj").string());
  EXPECT_EQ(r.status, 0) << r.output;
  std::vector<std::string> beside;
  for (const auto& e : fs::directory_iterator(folder)) beside.push_back(e.path().filename());
  EXPECT_EQ(beside, std::vector<std::string>{"x.traj"});
  fs::remove_all(out), fs::remove_all(folder);
}

TEST(Trajectory, ReplayedFramesEqualTheFramesOfTheRunByteForByte) {
  const fs::path run = temp("run"), replay = temp("replay"), traj = temp("run.traj");
  Result r =
      run_saltation("run " + scene("test_small_bed.toml") + " --set run.duration=0.06" + kRender +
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

  r = run_saltation("render " + traj.string() + " --out " + replay.string() + " -q");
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
  r = run_saltation(
      "render " + traj.string() + " --out " + other.string() +
      " --set render.color_by=\\\"speed\\\" --set render.width=200 --set render.height=100 -q");
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream(other / "frames" / "manifest.json") >> b;
  EXPECT_EQ(b["frames"].size(), 6u);
  EXPECT_EQ(b["width"], 200);
  EXPECT_NE(slurp(run / "frames" / "frame_000003.png"),
            slurp(other / "frames" / "frame_000003.png"));
  r = run_saltation("render " + traj.string() + " --out " + other.string() +
                    " --set wind.shields=0.2");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("only render.* keys"), std::string::npos) << r.output;
  r = run_saltation("render " + traj.string() + " --set render.colr_by=vx");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("did you mean render.color_by"), std::string::npos) << r.output;
  fs::remove_all(run), fs::remove_all(replay), fs::remove_all(other);
  fs::remove(traj);
}

TEST(Trajectory, AFileCutShortReplaysItsWholeFramesAndABadFileIsRefused) {
  const fs::path run = temp("cut-run"), traj = temp("cut.traj"), replay = temp("cut-replay");
  Result r = run_saltation("run " + scene("test_small_bed.toml") +
                           " --set run.duration=0.04 --set render.fps=100 --out " + run.string() +
                           " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string bytes = slurp(traj);
  std::ofstream(traj, std::ios::binary | std::ios::trunc) << bytes.substr(0, bytes.size() - 100);
  r = run_saltation("render " + traj.string() + " --out " + replay.string() +
                    " --set render.width=64 --set render.height=32");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("cut short"), std::string::npos) << r.output;
  nlohmann::json m;
  std::ifstream(replay / "frames" / "manifest.json") >> m;
  EXPECT_EQ(m["frames"].size(), 3u);  // 4 recorded, the last one cut
  std::ofstream(traj, std::ios::trunc) << "not a trajectory\n";
  r = run_saltation("render " + traj.string() + " --out " + replay.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find("not a saltation trajectory"), std::string::npos) << r.output;
  r = run_saltation("export " + traj.string() + " --format xyz");
  EXPECT_EQ(r.status, 2);
  fs::remove_all(run), fs::remove_all(replay);
  fs::remove(traj);
}

/// The length of the trajectory's header JSON.
std::uint32_t header_length(const std::string& bytes) {
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + 12, sizeof length);
  return length;
}

/// The trajectory's bytes with its header replaced by `header` (with its checksum; the frames
/// kept).
std::string with_header(const std::string& bytes, const nlohmann::json& header) {
  const std::string text = header.dump();
  std::string out = bytes.substr(0, 12);
  const auto n = static_cast<std::uint32_t>(text.size());
  out.append(reinterpret_cast<const char*>(&n), sizeof n);
  out += text;
  const std::uint64_t sum = saltation::fingerprint(out);
  out.append(reinterpret_cast<const char*>(&sum), sizeof sum);
  return out + bytes.substr(16 + header_length(bytes) + 8);
}

// Item 13 and 15 of the robustness issue: a header of the wrong types, a scene name that leads
// out of the output folder, or a frame length past the end of the file is a bad file (exit 2)
// or a cut one, never a crash or a 4 GiB allocation.
TEST(Trajectory, HostileHeadersAndLengthsAreRefusedNotCrashedOn) {
  const fs::path run = temp("hostile-run"), traj = temp("hostile.traj");
  const fs::path replay = temp("hostile-replay");
  Result r = run_saltation("run " + scene("test_small_bed.toml") +
                           " --set run.duration=0.02 --set render.fps=100 --out " + run.string() +
                           " --trajectory " + traj.string() + " -q");
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string bytes = slurp(traj);
  const nlohmann::json header = parse(bytes).header;

  // A box of no size (the trajectory fuzz, issue 15) made the replay's view fail with exit 1.
  for (const auto& [key, value] :
       std::vector<std::pair<std::string, nlohmann::json>>{{"scene", 5},
                                                           {"scene", "../../escape"},
                                                           {"render", "wide"},
                                                           {"parameters", 1},
                                                           {"height", 0},
                                                           {"width", -8e-3},
                                                           {"d_mean", 0},
                                                           {"width", "wide"}}) {
    nlohmann::json bad = header;
    bad[key] = value;
    std::ofstream(traj, std::ios::binary | std::ios::trunc) << with_header(bytes, bad);
    r = run_saltation("render " + traj.string() + " --out " + replay.string());
    EXPECT_EQ(r.status, 2) << key << " = " << value << ": " << r.output;
    EXPECT_NE(r.output.find(traj.string() + ": bad trajectory header: \"" + key + "\""),
              std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(replay)) << key;
  }
  // Not an object at all, and a parameter of the wrong type: named too.
  for (const nlohmann::json& bad : {nlohmann::json::array({1, 2}), nlohmann::json(5)}) {
    std::ofstream(traj, std::ios::binary | std::ios::trunc) << with_header(bytes, bad);
    r = run_saltation("export " + traj.string() + " --format xyz --out " + replay.string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("bad trajectory header: it must be a JSON object"), std::string::npos)
        << r.output;
  }
  nlohmann::json bad = header;
  bad["parameters"]["u_star_max"] = "fast";
  std::ofstream(traj, std::ios::binary | std::ios::trunc) << with_header(bytes, bad);
  r = run_saltation("render " + traj.string() + " --out " + replay.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("\"parameters.u_star_max\" must be a number"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(replay));

  // The first frame's length (after its tag) says 4 GiB: with its inverted copy left as it was,
  // the frame is damaged; with the copy changed too, it reads as a frame cut short.
  std::string huge = bytes;
  const std::size_t first_frame = 16 + header_length(bytes) + 8;
  const std::uint32_t four_gib = 0xffffffffu, inverted = 0;
  std::memcpy(huge.data() + first_frame + 4, &four_gib, sizeof four_gib);
  write(traj, huge);
  r = run_saltation("export " + traj.string() + " --format xyz --out " + replay.string() + ".xyz");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(traj.string() + ": damaged trajectory: frame 0"), std::string::npos)
      << r.output;
  std::memcpy(huge.data() + first_frame + 8, &inverted, sizeof inverted);
  write(traj, huge);
  r = run_saltation("export " + traj.string() + " --format xyz --out " + replay.string() + ".xyz");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("cut short"), std::string::npos) << r.output;
  fs::remove_all(run), fs::remove_all(replay);
  fs::remove(traj), fs::remove_all(replay.string() + ".xyz");
}

// A byte changed inside a frame: render and export refuse the file (exit 2) before writing
// anything, naming the file and the frame.
TEST(Trajectory, ADamagedFileIsRefusedByRenderAndExport) {
  const fs::path run = temp("damaged-run"), traj = temp("damaged.traj");
  const fs::path replay = temp("damaged-replay"), exported = temp("damaged-xyz");
  Result r = run_saltation("run " + scene("test_small_bed.toml") +
                           " --set run.duration=0.02 --set render.fps=100 --no-render -q --out " +
                           run.string() + " --trajectory " + traj.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::string bytes = slurp(traj);
  ASSERT_GE(parse(bytes).t.size(), 2u);
  // A grain's x in frame 1: past the frame's head (12 bytes), index, five doubles, count.
  std::size_t frame1 = 16 + header_length(bytes) + 8;
  std::uint32_t length = 0;
  std::memcpy(&length, bytes.data() + frame1 + 4, sizeof length);
  frame1 += 12 + length + 8;
  bytes[frame1 + 12 + 52 + 40] ^= 0x10;
  write(traj, bytes);
  const std::string named = traj.string() + ": damaged trajectory: frame 1 ";
  r = run_saltation("render " + traj.string() + " --out " + replay.string() +
                    " --set render.width=64 --set render.height=32");
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(replay));
  r = run_saltation("export " + traj.string() + " --format xyz --out " + exported.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(named), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(exported));
  fs::remove_all(run), fs::remove(traj);
}

TEST(Trajectory, LiveSessionsRecordToo) {
  const fs::path out = temp("live"), traj = temp("live.traj");
  Result r = run_saltation("live " + scene("test_small_bed.toml") + " --set render.fps=100 --out " +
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

// ---- The file itself, written and read in this process -----------------------------------

namespace {

using saltation::Snapshot;
using saltation::TrajectoryReader;

// The largest allocation a test allows while it reads a damaged file: a corrupt length must
// not become a 4 GiB allocation, and the cap keeps a reader that tried from making it.
std::atomic<std::size_t> allocation_cap{std::numeric_limits<std::size_t>::max()};

struct AllocationCap {
  explicit AllocationCap(std::size_t bytes) { allocation_cap = bytes; }
  ~AllocationCap() { allocation_cap = std::numeric_limits<std::size_t>::max(); }
};

}  // namespace

void* operator new(std::size_t n) {
  if (n > allocation_cap.load(std::memory_order_relaxed)) throw std::bad_alloc();
  if (void* p = std::malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}

namespace {

/// Frame k of a made-up run: every field distinct, one grain more per frame (grains are added
/// during a run), a floor of two fixed grains.
Snapshot frame_at(long k) {
  Snapshot s;
  s.frame = k;
  s.t = 0.01 * static_cast<double>(k);
  s.theta = 0.1 + 0.001 * static_cast<double>(k);
  s.u_star = 0.3;
  s.q_tilde = 0.5 * static_cast<double>(k);
  s.h0 = 1e-3;
  for (long i = 0; i < 4 + k; ++i) {
    const auto f = static_cast<float>(i + 10 * k);
    s.x.push_back(1e-4f * f), s.y.push_back(2e-4f * f);
    s.vx.push_back(0.1f * f), s.vy.push_back(-0.2f * f);
    s.d.push_back(2e-4f + 1e-6f * f);
    s.fixed.push_back(i < 2);
  }
  for (int j = 0; j < 3; ++j) {
    const auto f = static_cast<float>(j + 10 * k);
    s.profile_y.push_back(1e-3f * f), s.wind_u.push_back(0.5f * f);
    s.wind_u_log.push_back(0.4f * f), s.concentration.push_back(0.01f * f);
    s.momentum.push_back(3.0f * f);
  }
  return s;
}

const nlohmann::json kHeader = {
    {"scene", "flips"}, {"width", 8e-3}, {"height", 4e-3}, {"d_mean", 2e-4}};

std::vector<Snapshot> record(const fs::path& path, int frames) {
  std::vector<Snapshot> out;
  saltation::TrajectorySink sink(path.string(), kHeader);
  for (long k = 0; k < frames; ++k) {
    out.push_back(frame_at(k));
    sink.consume(frame_at(k));
  }
  sink.finish();
  return out;
}

struct ReadBack {
  nlohmann::json header;
  std::vector<Snapshot> frames;
  bool truncated = false;
};

ReadBack read_all(const fs::path& path) {
  TrajectoryReader reader(path.string());
  ReadBack r{reader.header(), {}, false};
  Snapshot s;
  while (reader.next(s)) r.frames.push_back(s);
  r.truncated = reader.truncated();
  EXPECT_EQ(reader.frames(), static_cast<long>(r.frames.size()));
  return r;
}

/// True when every recorded field of the frames is the same.
bool same(const std::vector<Snapshot>& a, const std::vector<Snapshot>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t k = 0; k < a.size(); ++k) {
    const Snapshot &p = a[k], &q = b[k];
    if (p.frame != q.frame || p.t != q.t || p.theta != q.theta || p.u_star != q.u_star ||
        p.q_tilde != q.q_tilde || p.h0 != q.h0 || p.x != q.x || p.y != q.y || p.vx != q.vx ||
        p.vy != q.vy || p.d != q.d || p.fixed != q.fixed || p.profile_y != q.profile_y ||
        p.wind_u != q.wind_u || p.wind_u_log != q.wind_u_log ||
        p.concentration != q.concentration || p.momentum != q.momentum)
      return false;
  }
  return true;
}

/// Where each frame starts in the file, and (last) where the file ends.
std::vector<std::size_t> frame_starts(const std::string& bytes) {
  std::vector<std::size_t> starts;
  for (std::size_t pos = 16 + header_length(bytes) + 8; pos < bytes.size();) {
    starts.push_back(pos);
    std::uint32_t length = 0;
    std::memcpy(&length, bytes.data() + pos + 4, sizeof length);
    pos += 12 + length + 8;
  }
  starts.push_back(bytes.size());
  return starts;
}

}  // namespace

TEST(TrajectoryFile, FramesRoundTripBitForBit) {
  const fs::path path = temp("roundtrip.traj");
  const std::vector<Snapshot> frames = record(path, 3);
  const ReadBack r = read_all(path);
  EXPECT_EQ(r.header, kHeader);
  EXPECT_TRUE(same(r.frames, frames));
  EXPECT_FALSE(r.truncated);
  ASSERT_EQ(r.frames.size(), 3u);
  EXPECT_EQ(r.frames[2].width, 8e-3);
  EXPECT_EQ(r.frames[2].d_mean, 2e-4);
  fs::remove(path);
}

// Robustness issue 15: 47 of 61 byte-flipped files used to export other data with exit 0. Every
// byte is now under a check (the magic, the version, a checksum, or a length and its inverted
// copy), so every flip of every byte is refused, by an error that names the file and, in a
// frame, the frame.
TEST(TrajectoryFile, EveryFlippedByteIsRefusedNamingTheFileAndTheFrame) {
  const fs::path path = temp("flips-clean.traj"), bad = temp("flips.traj");
  const std::vector<Snapshot> frames = record(path, 3);
  const std::string bytes = slurp(path);
  const std::vector<std::size_t> starts = frame_starts(bytes);
  ASSERT_EQ(starts.size(), 4u);
  int flips = 0, refused = 0;
  for (std::size_t at = 0; at < bytes.size(); ++at) {
    for (const unsigned char mask : {0x01, 0x80, 0xff}) {
      std::string b = bytes;
      b[at] = static_cast<char>(b[at] ^ mask);
      write(bad, b);
      ++flips;
      try {
        const ReadBack r = read_all(bad);
        EXPECT_TRUE(same(r.frames, frames) && !r.truncated && r.header == kHeader)
            << "byte " << at << " ^ " << int{mask} << " changed the data silently";
      } catch (const std::runtime_error& e) {
        ++refused;
        const std::string what = e.what();
        EXPECT_EQ(what.rfind(bad.string() + ": ", 0), 0u) << what;
        if (at >= starts[0]) {
          const auto k = std::upper_bound(starts.begin(), starts.end(), at) - starts.begin() - 1;
          EXPECT_NE(what.find("damaged trajectory: frame " + std::to_string(k) + " "),
                    std::string::npos)
              << "byte " << at << ": " << what;
        }
      }
    }
  }
  EXPECT_EQ(refused, flips);
  std::printf("%d of %d flipped files (%zu bytes, 3 flips each) refused\n", refused, flips,
              bytes.size());
  fs::remove(path), fs::remove(bad);
}

TEST(TrajectoryFile, AFileCutAnywhereKeepsTheWholeFramesBeforeTheCut) {
  const fs::path path = temp("cut-clean.traj"), cut = temp("cut.traj");
  const std::vector<Snapshot> frames = record(path, 3);
  const std::string bytes = slurp(path);
  const std::vector<std::size_t> starts = frame_starts(bytes);
  for (std::size_t size = 0; size < bytes.size(); ++size) {
    write(cut, bytes.substr(0, size));
    if (size < starts[0]) {  // inside the header: not a trajectory to read
      EXPECT_THROW(TrajectoryReader{cut.string()}, std::runtime_error) << size;
      continue;
    }
    const auto whole = static_cast<std::size_t>(
        std::upper_bound(starts.begin(), starts.end(), size) - starts.begin() - 1);
    const ReadBack r = read_all(cut);
    EXPECT_TRUE(same(r.frames, {frames.begin(), frames.begin() + static_cast<long>(whole)}))
        << size;
    EXPECT_EQ(r.truncated, size != starts[whole]) << size;
  }
  fs::remove(path), fs::remove(cut);
}

TEST(TrajectoryFile, ACorruptLengthIsACleanErrorNotAHugeAllocation) {
  const fs::path path = temp("length-clean.traj"), bad = temp("length.traj");
  record(path, 3);
  const std::string bytes = slurp(path);
  const std::size_t frame1 = frame_starts(bytes)[1];
  auto with_u32 = [&](std::vector<std::pair<std::size_t, std::uint32_t>> changes) {
    std::string b = bytes;
    for (const auto& [at, v] : changes) std::memcpy(b.data() + at, &v, sizeof v);
    write(bad, b);
  };
  const AllocationCap cap(1 << 20);  // the file is 1 kB
  auto refusal = [&]() -> std::string {
    try {
      read_all(bad);
    } catch (const std::runtime_error& e) {
      return e.what();
    }
    return "(read)";
  };

  with_u32({{12, 0xfffffff0u}});  // the header's length
  EXPECT_NE(refusal().find(bad.string() + ": header"), std::string::npos) << refusal();
  with_u32({{frame1 + 4, 0xffffffffu}});  // frame 1's length, its inverted copy kept
  EXPECT_NE(refusal().find("frame 1 (at byte " + std::to_string(frame1) + ") has two lengths"),
            std::string::npos)
      << refusal();
  with_u32({{frame1 + 12 + 48, 0xffffffffu}});  // frame 1's grain count, inside its payload
  EXPECT_NE(refusal().find("frame 1 (at byte " + std::to_string(frame1) +
                           ") does not match its checksum"),
            std::string::npos)
      << refusal();
  // Both lengths agree on 4 GiB: a frame that runs past the end, read as one cut short.
  with_u32({{frame1 + 4, 0xffffffffu}, {frame1 + 8, 0u}});
  const ReadBack r = read_all(bad);
  EXPECT_EQ(r.frames.size(), 1u);
  EXPECT_TRUE(r.truncated);
  fs::remove(path), fs::remove(bad);
}

TEST(TrajectoryFile, AFileOfFormatVersion1IsRefusedAsWrittenByAnOlderSaltation) {
  const fs::path path = temp("v1.traj");
  record(path, 1);
  std::string bytes = slurp(path);
  const std::uint32_t one = 1;
  std::memcpy(bytes.data() + 8, &one, sizeof one);
  write(path, bytes);
  try {
    TrajectoryReader reader(path.string());
    ADD_FAILURE() << "read";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string() + ": trajectory format version 1, written by an older "
                                        "saltation"),
              std::string::npos)
        << what;
    EXPECT_NE(what.find("record it again"), std::string::npos) << what;
  }
  fs::remove(path);
}
