// The command line as a user meets it: help, version, bad input (exit 2, nothing written), a
// small run and its outputs, a numerical failure (exit 3, outputs so far kept), a grain too fast
// for a wall (exit 0 with a warning), and an interrupted run (exit 128 + the signal, outputs so
// far kept).
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "app/cli_harness.h"

namespace fs = std::filesystem;

namespace {

using ::saltation::testing::cli::Result;

fs::path temp(const std::string& name) {
  return ::saltation::testing::cli::temp("cli", name);
}

/// Runs the program with `args`; `env` (e.g. "PATH=...") goes in front of the command.
Result cli(const std::string& args, const std::string& env = "") {
  return ::saltation::testing::cli::run(args, env);
}

std::string scene(const std::string& name) {
  return std::string(SALTATION_SOURCE_DIR) + "/assets/scenes/" + name;
}

fs::path write_scene(const std::string& name, const std::string& text) {
  const fs::path p = temp(name + ".toml");
  std::ofstream(p) << text;
  return p;
}

bool have(const std::string& program) {
  return std::system(("command -v " + program + " > /dev/null 2>&1").c_str()) == 0;
}

std::string first_line(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  return line;
}

}  // namespace

TEST(Cli, HelpAndVersion) {
  const Result help = cli("--help");
  EXPECT_EQ(help.status, 0);
  EXPECT_NE(help.output.find("run"), std::string::npos);
  const Result run_help = cli("run --help");
  EXPECT_EQ(run_help.status, 0);
  EXPECT_NE(run_help.output.find("--set"), std::string::npos);
  EXPECT_NE(run_help.output.find("--out"), std::string::npos);
  const Result version = cli("--version");
  EXPECT_EQ(version.status, 0);
  EXPECT_NE(version.output.find("saltation 0."), std::string::npos);
}

TEST(Cli, UnknownKeyIsRefusedWithItsLineAndNoOutputFolder) {
  const fs::path bad = write_scene("typo", "[run]\nduration = 0.01\n[wind]\nshelds = 0.1\n");
  const fs::path out = temp("typo-out");
  const Result r = cli("run " + bad.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.output.find(bad.string() + ":4: wind.shelds"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("did you mean wind.shields"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  fs::remove(bad);
}

TEST(Cli, OutOfRangeValuesAndBadOverridesAreRefused) {
  const fs::path out = temp("range-out");
  for (const std::string& set :
       {"grains.d_mean=-2e-4", "wind.shields=-1", "run.seed=\\\"x\\\"", "run.dt=1e-3", "nokey=1",
        "wind.drag=stokes",
        // sizes that would overflow or exhaust memory (issue 15)
        "wind.grid=1e-8", "measure.profile_bin=1e-20", "domain.height=1e308", "domain.width=1e7",
        // dt so small that the bed's settling or the run would never end
        "run.dt=1e-9", "run.dt_fraction=1e-9", "contact.stiffness=1e9", "grains.d_mean=200e-60"}) {
    const Result r =
        cli("run " + scene("test_small_bed.toml") + " --set \"" + set + "\" --out " + out.string());
    EXPECT_EQ(r.status, 2) << set << ": " << r.output;
    EXPECT_FALSE(fs::exists(out)) << set;
  }
  const Result dt =
      cli("run " + scene("test_small_bed.toml") + " --set run.dt=1e-3 --out " + out.string());
  EXPECT_NE(dt.output.find("stability limit"), std::string::npos) << dt.output;
  // --fps goes through the scene's own check (0, -1 and nan were ignored, 1e300 misread).
  for (const char* fps : {"0", "-1", "nan", "-inf", "1e300"}) {
    const Result r =
        cli("run " + scene("test_small_bed.toml") + " --fps " + fps + " --out " + out.string());
    EXPECT_EQ(r.status, 2) << fps << ": " << r.output;
    EXPECT_NE(r.output.find("render.fps"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << fps;
  }
  // A device or a huge file is refused before it is read (it was read to a bad_alloc).
  const Result device = cli("run /dev/zero --out " + out.string());
  EXPECT_EQ(device.status, 2) << device.output;
  EXPECT_NE(device.output.find("not a regular file"), std::string::npos) << device.output;
  const Result missing = cli("run /nonexistent/scene.toml --out " + out.string());
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.output.find("/nonexistent/scene.toml"), std::string::npos);
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, SmallRunWritesItsOutputs) {
  const fs::path out = temp("small-out");
  const Result r = cli("run " + scene("test_small_bed.toml") +
                       " --set run.duration=0.03 --set output.grains=true --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(first_line(out / "timeseries.csv"),
            "t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta");
  EXPECT_EQ(first_line(out / "profiles.csv"),
            "y,y_above_h0,u,u_log,u_tau,concentration,momentum_transfer");
  EXPECT_EQ(first_line(out / "grains.csv"), "t,id,x,y,vx,vy,d");
  nlohmann::json s;
  std::ifstream(out / "summary.json") >> s;
  for (const char* key : {"u_star", "theta", "dt", "t_c", "k", "gamma", "gamma_wall", "restitution",
                          "restitution_wall", "N", "seed"})
    EXPECT_TRUE(s["parameters"].contains(key)) << key;
  EXPECT_EQ(s["parameters"]["N"], 124);
  EXPECT_EQ(s["effects"], (nlohmann::json{"gravity", "contacts", "walls", "drag_cheng",
                                          "wind_feedback", "wind_profile"}));
  for (const char* key :
       {"saturated_flux", "settling_time", "steps", "wall_seconds", "particle_steps_per_second"})
    EXPECT_TRUE(s.contains(key)) << key;
  EXPECT_TRUE(s["saturated_flux"].contains("error"));
  EXPECT_GT(s["steps"].get<long>(), 0);
  fs::remove_all(out);
}

TEST(Cli, NumericalBlowUpStopsWithExitThreeAndKeepsTheOutputs) {
  // Fine dust under the explicit drag at dt = 4 tau_p: the velocity grows fivefold a step.
  const fs::path out = temp("blowup-out");
  const Result r = cli("run " + scene("test_hard_dust.toml") +
                       " --set run.dt=1e-2 --set wind.drag_integrator=explicit --set "
                       "run.duration=1 --no-render --out " +
                       out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("grain 0"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("step"), std::string::npos) << r.output;
  nlohmann::json s;
  std::ifstream(out / "summary.json") >> s;
  EXPECT_EQ(s["status"], "failed");
  EXPECT_TRUE(fs::exists(out / "timeseries.csv"));
  fs::remove_all(out);
}

TEST(Cli, AGrainThrownThroughAWallComesBackAndTheRunSaysSo) {
  // 100 m/s at the lid (k_hat 1e5 stops 18.8 m/s within a diameter): a hard-wall collision, not
  // a grain through the wall. The run ends normally, and the summary and stderr warn of it. (A
  // guard at every output time, every 10 us here, used to find it past the lid: exit 3.)
  const fs::path fast = write_scene("fast-lid",
                                    "[run]\nduration = 0.002\noutput_interval = 0.00001\n"
                                    "[grains]\ncount = 0\nfloor = \"flat\"\n"
                                    "[trigger]\ncount = 0\n"
                                    "[[grain]]\nx = 0.01\ny = 0.005\nvy = 100\n");
  const fs::path out = temp("fast-lid-out");
  const Result r = cli("run " + fast.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  // The lid at 100 m/s, then the floor at e_top x 100 = 51 m/s (past 27.2 m/s there too).
  EXPECT_NE(r.output.find("warning: 2 wall impacts were too fast"), std::string::npos) << r.output;
  nlohmann::json s;
  std::ifstream(out / "summary.json") >> s;
  EXPECT_EQ(s["status"], "ok");
  bool said = false;
  for (const auto& w : s["warnings"])
    said = said || w.get<std::string>().find(
                       "2 wall impacts were too fast for the wall's spring (up to 100 m/s") !=
                       std::string::npos;
  EXPECT_TRUE(said) << s["warnings"].dump();
  fs::remove_all(out);
  fs::remove(fast);
}

TEST(Cli, NumericalFailureWhileTheBedSettlesExitsThreeAndMakesNoFolder) {
  // Gravity 10^8 times too strong throws the bed through the floor in its first settling step.
  const fs::path out = temp("settle-blowup");
  const Result r = cli("run " + scene("test_small_bed.toml") +
                       " --set run.gravity=1e9 --set run.duration=0.01 --no-render"
                       " --no-bed-cache --out " +
                       out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("while the bed settled"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("grain "), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("terminate"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
}

TEST(Cli, AFluxThatIsNotANumberIsANumericalFailure) {
  // Subnormal gravity: q_unit = rho_p sqrt((s - 1) g D^3) is 0 and q~ = 0 / 0. One grain and
  // no bed, which would take long to settle under no gravity.
  const fs::path nan_scene = write_scene("nan-flux",
                                         "[run]\nduration = 0.01\ngravity = 5e-324\n[grains]\n"
                                         "count = 0\n[trigger]\ncount = 0\n"
                                         "[[grain]]\nx = 0.01\ny = 0.005\n");
  const fs::path out = temp("nan-flux");
  const Result r = cli("run " + nan_scene.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 3) << r.output;
  EXPECT_NE(r.output.find("not a number"), std::string::npos) << r.output;
  nlohmann::json s;
  std::ifstream(out / "summary.json") >> s;
  EXPECT_EQ(s["status"], "failed");
  std::ifstream series(out / "timeseries.csv");
  const std::string text((std::istreambuf_iterator<char>(series)),
                         std::istreambuf_iterator<char>());
  EXPECT_EQ(text.find("nan"), std::string::npos) << text;
  fs::remove_all(out);
  fs::remove(nan_scene);
}

TEST(Cli, AMeasurementWindowWithoutSamplesOrErrorBarIsSaidNotReportedAsZero) {
  const fs::path out = temp("window");
  // measure.start after the end: no sample at all.
  Result r =
      cli("run " + scene("test_small_bed.toml") +
          " --set measure.start=1 --set run.duration=0.02 --no-render -q --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("warning: the measurement window"), std::string::npos) << r.output;
  nlohmann::json s;
  std::ifstream(out / "summary.json") >> s;
  EXPECT_EQ(s["saturated_flux"]["window"], "empty");
  EXPECT_TRUE(s["saturated_flux"]["q_tilde"].is_null());
  EXPECT_TRUE(s["saturated_flux"]["error"].is_null());
  EXPECT_NE(s["warnings"].back().get<std::string>().find("measure.start = 1 s"), std::string::npos);
  fs::remove_all(out);

  // One sample (the last, at t = 0.02 s, output every 0.01 s): a mean but no error bar.
  r = cli("run " + scene("test_small_bed.toml") +
          " --set measure.start=0.015 --set run.duration=0.02 --set run.output_interval=0.01"
          " --no-render -q --out " +
          out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  std::ifstream(out / "summary.json") >> s;
  EXPECT_EQ(s["saturated_flux"]["window"], "too short");
  EXPECT_EQ(s["saturated_flux"]["samples"], 1);
  EXPECT_TRUE(s["saturated_flux"]["q_tilde"].is_number());
  EXPECT_TRUE(s["saturated_flux"]["error"].is_null());
  fs::remove_all(out);
}

// Frames asked for but none due (render.t_start at or past the end, or too few frames a second
// for the window) left an empty frames/ folder and said nothing. They are refused like an empty
// render window, before any folder is made; without frames asked for, the run goes on.
TEST(Cli, FramesAskedForWithNoneDueAreRefusedBeforeAnyFolder) {
  const fs::path out = temp("no-frames");
  fs::remove_all(out);
  const std::string base = "run " + scene("test_small_bed.toml") +
                           " --set run.duration=0.02 --size 64x32 --out " + out.string() + " ";
  struct Case {
    std::string args, said;
  };
  for (const Case& c :
       {Case{"--frames --set render.t_start=0.02",
             "--set render.t_start: 0.02 s is at or past the end of the rendered time, 0.02 s "
             "(run.duration)"},
        Case{"--frames --set render.t_start=5", "allowed: render.t_start < 0.02 s"},
        Case{"--trajectory x.traj --no-render --set render.t_start=1", "--set render.t_start: "},
        Case{"--frames --fps 10", "render.fps: 10 frames/s over the 0.02 s"}}) {
    const Result r = cli(base + c.args);
    EXPECT_EQ(r.status, 2) << c.args << "\n" << r.output;
    EXPECT_NE(r.output.find(c.said), std::string::npos) << c.args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(out)) << c.args;
  }
  // No frames asked for: the window is not used, and the run goes on.
  const Result r = cli(base + "--no-render -q --set render.t_start=5");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "frames"));
  fs::remove_all(out);
}

// Issue 15 item 1: an ffmpeg that quits after 1000 bytes cost the whole run (exit 1, no time
// series, profiles or summary). Now it costs the movie: exit 1, everything else written.
TEST(Cli, AFailingMovieEncoderCostsTheMovieNotTheRun) {
  const fs::path bin = temp("fake-ffmpeg"), out = temp("fake-ffmpeg-out");
  fs::create_directories(bin);
  std::ofstream(bin / "ffmpeg") << "#!/bin/sh\nhead -c 1000 > /dev/null\nexit 1\n";
  fs::permissions(bin / "ffmpeg", fs::perms::owner_all);
  const Result r =
      cli("run " + scene("test_small_bed.toml") +
              " --set run.duration=0.05 --frames --size 64x32 --movie m.mp4 --out " + out.string(),
          "PATH=" + bin.string() + ":$PATH ");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("movie failed"), std::string::npos) << r.output;
  for (const char* file : {"timeseries.csv", "profiles.csv", "summary.json"})
    EXPECT_TRUE(fs::exists(out / file)) << file << "\n" << r.output;
  EXPECT_TRUE(fs::exists(out / "frames" / "manifest.json"));
  EXPECT_FALSE(fs::exists(out / "m.mp4")) << "a torn movie left behind";
  fs::remove_all(out), fs::remove_all(bin);
}

/// Whether a file is a whole PNG: the signature first and the IEND chunk last.
bool whole_png(const fs::path& p) {
  const std::string bytes = ::saltation::testing::cli::read_text(p);
  return bytes.size() > 20 && bytes.compare(1, 3, "PNG") == 0 &&
         bytes.compare(bytes.size() - 8, 4, "IEND") == 0;
}

// 18 of 18 kills once left no time series, profile, summary or manifest, and torn PNGs. Now INT
// and TERM end the run where it is: everything computed so far is written, the summary says the
// run was interrupted and where, every frame is whole, the movie is closed, and the exit status
// is the shell's for the signal (128 + its number).
TEST(Cli, InterruptedRunKeepsWhatItComputedAndSaysSo) {
  for (const int signal : {SIGINT, SIGTERM}) {
    SCOPED_TRACE(signal == SIGINT ? "SIGINT" : "SIGTERM");
    const fs::path out = temp("interrupted"), log = temp("interrupted.log");
    fs::remove_all(out);
    const pid_t child = ::saltation::testing::cli::spawn(
        {"run", scene("test_small_bed.toml"), "--set", "run.duration=100", "--frames", "--size",
         "64x32", "--bed-cache", temp("interrupted-beds").string(), "--out", out.string()},
        log);
    // Signalled once it has drawn a few frames.
    auto frames = [&] {
      int n = 0;
      std::error_code ec;
      for (const auto& f : fs::directory_iterator(out / "frames", ec))
        n += f.path().extension() == ".png";
      return n;
    };
    for (int i = 0; i < 12000 && frames() < 5; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_GE(frames(), 5) << ::saltation::testing::cli::read_text(log);
    ::kill(child, signal);
    const int status = ::saltation::testing::cli::wait_for(child);
    const std::string output = ::saltation::testing::cli::read_text(log);
    EXPECT_EQ(status, 128 + signal) << output;
    EXPECT_NE(output.find("outputs up to there are in"), std::string::npos) << output;

    nlohmann::json s;
    std::ifstream(out / "summary.json") >> s;
    EXPECT_EQ(s["status"], "interrupted");
    EXPECT_NE(s["interrupted"].get<std::string>().find("interrupted at t = "), std::string::npos);
    const double t_end = s["t_end"].get<double>();
    EXPECT_GT(t_end, 0.1);
    EXPECT_LT(t_end, 100);
    std::ifstream series(out / "timeseries.csv");
    std::string line;
    int rows = -1;  // the header
    while (std::getline(series, line)) ++rows;
    EXPECT_GT(rows, 10);
    EXPECT_TRUE(fs::exists(out / "profiles.csv"));
    EXPECT_TRUE(fs::exists(out / "frames" / "manifest.json"));
    for (const auto& f : fs::directory_iterator(out / "frames")) {
      EXPECT_EQ(f.path().string().find(".tmp-"), std::string::npos) << f.path();
      if (f.path().extension() == ".png") EXPECT_TRUE(whole_png(f.path())) << f.path();
    }
    if (have("ffmpeg")) EXPECT_GT(fs::file_size(out / "test_small_bed.mp4"), 0u) << output;
    fs::remove_all(out), fs::remove(log);
  }
  fs::remove_all(temp("interrupted-beds"));
}

TEST(Cli, RenderedRunDrawsTheScenesCaptionsAtTheirTimesAndNothingElseChanges) {
  std::ifstream base(scene("test_small_bed.toml"));
  std::stringstream text;
  text << base.rdbuf()
       << "\n[[event]]\nt = 0.01\ncaption = \"a gust\"\nt_end = 0.02\n"
          "[[event]]\nt = 0.03\ncaption = \"calm again\"\n";
  const fs::path captioned = write_scene("captions", text.str());
  const fs::path a = temp("captions-a"), b = temp("captions-b");
  const std::string args =
      " --frames --set run.duration=0.04 --set render.fps=100"
      " --set render.width=320 --set render.height=160 -q --out ";
  const Result ra = cli("run " + captioned.string() + args + a.string());
  ASSERT_EQ(ra.status, 0) << ra.output;
  ASSERT_EQ(cli("run " + scene("test_small_bed.toml") + args + b.string()).status, 0);
  nlohmann::json manifest;
  std::ifstream(a / "frames" / "manifest.json") >> manifest;
  ASSERT_EQ(manifest["frames"].size(), 4u);
  const std::vector<std::string> expected = {"", "a gust", "", "calm again"};
  auto slurp = [](const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  };
  for (std::size_t k = 0; k < 4; ++k) {
    const auto& f = manifest["frames"][k];
    EXPECT_EQ(f.value("caption", std::string()), expected[k]) << "frame " << k;
    const std::string file = f["file"].get<std::string>();
    // A caption draws over the frame; frames without one are those of the scene without events.
    if (expected[k].empty())
      EXPECT_EQ(slurp(a / "frames" / file), slurp(b / "frames" / file)) << "frame " << k;
    else
      EXPECT_NE(slurp(a / "frames" / file), slurp(b / "frames" / file)) << "frame " << k;
  }
  // Captions have no physical effect: the same time series and effects as without them.
  EXPECT_EQ(slurp(a / "timeseries.csv"), slurp(b / "timeseries.csv"));
  nlohmann::json sa, sb;
  std::ifstream(a / "summary.json") >> sa;
  std::ifstream(b / "summary.json") >> sb;
  EXPECT_EQ(sa["effects"], sb["effects"]);
  fs::remove_all(a);
  fs::remove_all(b);
  fs::remove(captioned);
}

TEST(Cli, RenderedRunWritesDurationTimesFpsFramesAndTheSameSeedGivesTheSameFrames) {
  const fs::path a = temp("frames-a"), b = temp("frames-b");
  const std::string args =
      "run " + scene("test_small_bed.toml") +
      " --set run.duration=0.05 --set render.fps=100 --set render.width=320"
      " --set render.height=160 --set 'render.overlays=[\"wind\",\"h0\",\"concentration\"]'"
      " --set render.movie=small.mp4 --out ";
  const Result ra = cli(args + a.string());
  ASSERT_EQ(ra.status, 0) << ra.output;
  ASSERT_EQ(cli(args + b.string()).status, 0);
  nlohmann::json manifest;
  std::ifstream(a / "frames" / "manifest.json") >> manifest;
  ASSERT_EQ(manifest["frames"].size(), 5u);  // 0.05 s x 100 frames/s
  int files = 0;
  for (const auto& entry : fs::directory_iterator(a / "frames"))
    files += entry.path().extension() == ".png";
  EXPECT_EQ(files, 5);
  for (std::size_t k = 0; k < 5; ++k) {
    const auto& f = manifest["frames"][k];
    EXPECT_EQ(f["index"], k);
    EXPECT_NEAR(f["t"].get<double>(), 0.01 * static_cast<double>(k), 1e-5);
    const fs::path png = a / "frames" / f["file"].get<std::string>();
    ASSERT_TRUE(fs::exists(png)) << png;
    std::ifstream fa(png, std::ios::binary),
        fb(b / "frames" / f["file"].get<std::string>(), std::ios::binary);
    std::stringstream sa, sb;
    sa << fa.rdbuf();
    sb << fb.rdbuf();
    EXPECT_EQ(sa.str(), sb.str()) << "frame " << k << " differs between two runs of the same seed";
  }
  EXPECT_TRUE(fs::exists(a / "contact_sheet.png"));
  if (std::system("command -v ffprobe > /dev/null 2>&1") == 0) {
    const fs::path count = temp("count");
    std::system(
        ("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames "
         "-of csv=p=0 " +
         (a / "small.mp4").string() + " > " + count.string())
            .c_str());
    EXPECT_EQ(first_line(count), "5");
    fs::remove(count);
  }
  fs::remove_all(a);
  fs::remove_all(b);
}

TEST(Cli, FramesAlsoMakeAMovieNamedAfterTheScene) {
  const Result help = cli("run --help");
  EXPECT_NE(help.output.find("<scene name>.mp4"), std::string::npos) << help.output;
  const std::string args = "run " + scene("test_small_bed.toml") +
                           " --frames --set run.duration=0.05 --set render.fps=100"
                           " --set render.width=320 --set render.height=160 --out ";
  // Without ffmpeg: the frames all the same, and a message saying why there is no movie.
  const fs::path bare = temp("frames-no-ffmpeg");
  const std::string path = std::getenv("PATH") ? std::getenv("PATH") : "";
  ::setenv("PATH", "/nonexistent", 1);  // the binary is called by its full path
  const Result r0 = cli(args + bare.string());
  ::setenv("PATH", path.c_str(), 1);
  ASSERT_EQ(r0.status, 0) << r0.output;
  EXPECT_TRUE(fs::exists(bare / "frames" / "frame_000004.png"));
  EXPECT_FALSE(fs::exists(bare / "test_small_bed.mp4"));
  EXPECT_NE(r0.output.find("ffmpeg not found"), std::string::npos) << r0.output;
  fs::remove_all(bare);

  if (!have("ffmpeg")) GTEST_SKIP() << "ffmpeg is not on PATH";
  const fs::path out = temp("frames-movie");
  const Result r = cli(args + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const fs::path movie = out / "test_small_bed.mp4";
  EXPECT_TRUE(fs::exists(movie)) << r.output;
  EXPECT_GT(fs::file_size(movie), 0u);
  EXPECT_NE(r.output.find(movie.string()), std::string::npos)
      << "says where the movie went: " << r.output;
  EXPECT_TRUE(fs::exists(out / "frames" / "frame_000004.png"));
  if (have("ffprobe")) {
    const fs::path count = temp("frames-movie-count");
    std::system(
        ("ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames "
         "-of csv=p=0 " +
         movie.string() + " > " + count.string())
            .c_str());
    EXPECT_EQ(first_line(count), "5");
    fs::remove(count);
  }
  // A movie named by the scene or --movie is kept as it is.
  const fs::path named = temp("frames-named");
  ASSERT_EQ(cli(args + named.string() + " --movie mine.gif -q").status, 0);
  EXPECT_TRUE(fs::exists(named / "mine.gif"));
  EXPECT_FALSE(fs::exists(named / "test_small_bed.mp4"));
  fs::remove_all(out);
  fs::remove_all(named);
}

TEST(Cli, FramesWithABadMovieNameAreRefused) {
  const fs::path out = temp("frames-bad-movie");
  const Result r = cli("run " + scene("test_small_bed.toml") +
                       " --frames --set run.duration=0.01 --movie clip.avi --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("render.movie: unsupported extension in 'clip.avi'"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
}

// The option parser took the word after an option for its value even when it was an option:
// `--out --frames` ran into a folder named --frames, `--trajectory -q` recorded into a file
// named -q. Found by Fuzz.MutatedRunOptions*. Such a value is refused, and nothing is written.
TEST(Cli, AnOptionIsNotTakenForTheValueOfTheOptionBeforeIt) {
  const fs::path work = temp("option-values");
  fs::remove_all(work);
  fs::create_directories(work);
  for (const std::string& args :
       {std::string("--out --frames"), std::string("--out --out"),
        std::string("--out o --trajectory -q"), std::string("--out o --movie --no-render"),
        std::string("--out o --color-by --frobnicate")}) {
    const Result r = cli("run " + scene("test_small_bed.toml") + " --set run.duration=0.01 " + args,
                         "cd " + work.string() + " && ");
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(", an option, not a value"), std::string::npos) << r.output;
  }
  EXPECT_TRUE(fs::is_empty(work));
  // A value that only starts with a dash is a value: --fps -1 reaches the scene's check.
  const Result fps = cli("run " + scene("test_small_bed.toml") + " --fps -1 --out o",
                         "cd " + work.string() + " && ");
  EXPECT_NE(fps.output.find("render.fps: must be > 0"), std::string::npos) << fps.output;
  fs::remove_all(work);
}

// A movie path, a scene named "..", or an empty --out once wrote outside the output folder (or
// into the working directory): each is refused before anything is written.
TEST(Cli, OutputsCannotLandOutsideTheOutputFolder) {
  const fs::path work = temp("escape");
  fs::remove_all(work);
  fs::create_directories(work / "a" / "b");
  const std::string run = "cd " + (work / "a" / "b").string() + " && ";
  for (const std::string& args : {std::string("--frames --movie ../../escape.mp4 --out out"),
                                  "--frames --movie " + (work / "abs.mp4").string() + " --out out",
                                  std::string("--set 'scene.name=\"..\"'"), std::string("--out ''"),
                                  std::string("--trajectory ''")}) {
    const Result r =
        cli("run " + scene("test_small_bed.toml") + " --set run.duration=0.01 " + args, run);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
  }
  // Nothing anywhere under the scratch folder but the two empty folders made above.
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::recursive_directory_iterator(work)) ++entries;
  EXPECT_EQ(entries, 2);
  fs::remove_all(work);
}

// The scene reader itself, for a check that must not run the scene. Included here, after every
// call of the cli() helper above: namespace saltation would make that name ambiguous.
#include "core/scene.h"

TEST(Cli, Fig2aRendersACaptionedSlowMotionMovieOfThePerturbations) {
  // The scene only, not its 12 s run: what `saltation run assets/scenes/fig2a.toml` will draw.
  const saltation::Scene s = saltation::load_scene(scene("fig2a.toml"));
  const saltation::RenderSection& r = s.render;
  ASSERT_TRUE(r.enabled) << "fig2a.toml needs a [render] table to make pictures";
  EXPECT_FALSE(r.movie.empty());
  EXPECT_TRUE(r.movie.ends_with(".mp4") || r.movie.ends_with(".gif")) << r.movie;
  // Slow enough to follow the hops (at least 5x), and only a window of the run.
  EXPECT_GE(r.fps / r.playback_fps, 5.0);
  ASSERT_GE(r.t_end, r.t_start);
  const double frames = (r.t_end - r.t_start) * r.fps;
  EXPECT_GT(frames, 100);
  EXPECT_LE(frames, 2000) << "a sensible cost: a window around the perturbations";
  std::vector<double> perturbations;
  for (const auto& e : s.events)
    if (e.kind == saltation::EventKind::kPerturb) perturbations.push_back(e.t);
  ASSERT_EQ(perturbations, (std::vector<double>{9.0, 10.0, 11.0}));
  for (double t : perturbations) {
    EXPECT_GE(t, r.t_start + 0.1) << "the window starts before the perturbation at " << t;
    EXPECT_LE(t, r.t_end - 0.5) << "and shows what follows it";
    // A caption names each perturbation while it acts (a frame later, and half a second on).
    for (double dt : {1.0 / r.fps, 0.5}) {
      const std::string caption = saltation::caption_at(s, t + dt);
      EXPECT_NE(caption.find("perturbation"), std::string::npos)
          << "t = " << t + dt << ": " << caption;
      EXPECT_NE(caption.find(std::to_string(static_cast<int>(t)) + " s"), std::string::npos)
          << "t = " << t + dt << ": " << caption;
    }
  }
  // Every rendered frame has a caption saying what is going on.
  for (double t = r.t_start; t < r.t_end; t += 0.1)
    EXPECT_FALSE(saltation::caption_at(s, t + 1e-6).empty()) << "t = " << t;
}
