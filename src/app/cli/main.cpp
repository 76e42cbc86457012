// saltation: the command line. `saltation run SCENE` simulates a scene and writes its outputs.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include "app/live/live.h"
#include "app/live/terminal.h"
#include "app/replay/replay.h"
#include "app/replay/trajectory.h"
#include "app/serve/serve.h"
#include "app/study/study.h"
#include "app/sweep/compare.h"
#include "app/sweep/sweep.h"
#include "core/bed.h"
#include "core/errors.h"
#include "core/run.h"
#include "core/scene.h"
#ifdef SALTATION_HAVE_RENDER
#include "render/frame_sink.h"
#endif

namespace fs = std::filesystem;
using namespace saltation;

namespace {

void print_progress(const Progress& p) {
  const double rate = p.wall > 0 ? p.t / p.wall : 0;
  const double left = rate > 0 ? (p.duration - p.t) / rate : 0;
  std::fprintf(stderr,
               "\r  t = %7.3f / %.3f s  q~ = %.4f  airborne %4d  %.3g sim-s/s  eta %5.0f s ", p.t,
               p.duration, p.q_tilde, p.airborne, rate, left);
  std::fflush(stderr);
}

struct RunArgs {
  std::string scene;
  std::vector<std::string> sets;
  std::string out;
  std::string bed_cache = default_bed_cache();
  bool no_bed_cache = false;
  bool frames = false;
  bool no_render = false;
  bool quiet = false;
  // Render shortcuts (each is the same as a --set render.KEY=VALUE).
  std::optional<double> fps;
  std::string size, color_by, movie;
  std::string
      trajectory;  // --trajectory FILE: grain states at render.fps (src/app/replay/trajectory.h)
};

// An empty path (--out "$UNSET") would quietly mean the default folder, or the working directory.
void refuse_empty_paths(CLI::App& app) {
  static const CLI::Validator not_empty(
      [](std::string& value) {
        return value.empty() ? std::string("must not be empty") : std::string();
      },
      "PATH");
  for (CLI::App* command : app.get_subcommands({})) {
    for (const char* name : {"--out", "--trajectory", "--movie"})
      if (CLI::Option* option = command->get_option_no_throw(name)) option->check(not_empty);
    refuse_empty_paths(*command);
  }
}

// CLI11 takes the word after an option as its value even when that word is an option
// (`--out --frames` ran into a folder named --frames, `--trajectory -q` recorded into a file
// named -q). A value that names an option of its command, or starts with --, is refused.
void refuse_options_as_values(CLI::App& app) {
  for (CLI::App* command : app.get_subcommands({})) {
    const CLI::Validator not_an_option(
        [command](std::string& value) {
          const bool option =
              value.rfind("--", 0) == 0 || (value.size() > 1 && value[0] == '-' &&
                                            command->get_option_no_throw(value) != nullptr);
          if (!option) return std::string();
          return "got " + value + ", an option, not a value (a file of that name: ./" + value + ")";
        },
        "VALUE");
    for (CLI::Option* option : command->get_options())
      if (option->get_type_size() > 0 && option->nonpositional()) option->check(not_an_option);
    refuse_options_as_values(*command);
  }
}

int run_command(const RunArgs& a) {
  std::vector<std::string> sets = a.sets;
  if (a.frames) sets.push_back("render.enabled=true");
  // Every value goes to the scene reader, which checks it like the key (0, -1 and nan were
  // ignored; std::to_string wrote 1e300 as 301 digits, which TOML does not read as a number).
  if (a.fps) {
    char fps[32];
    std::snprintf(fps, sizeof fps, "%.17g", *a.fps);
    sets.push_back(std::string("render.fps=") + fps);
  }
  if (!a.color_by.empty()) sets.push_back("render.color_by=\"" + a.color_by + "\"");
  if (!a.movie.empty()) sets.push_back("render.movie=\"" + a.movie + "\"");
  if (!a.size.empty()) {
    const auto x = a.size.find('x');
    if (x == std::string::npos) {
      std::fprintf(stderr,
                   "saltation: --size: expected WIDTHxHEIGHT in pixels, e.g. 1920x576 (got %s)\n",
                   a.size.c_str());
      return kExitBadInput;
    }
    sets.push_back("render.width=" + a.size.substr(0, x));
    sets.push_back("render.height=" + a.size.substr(x + 1));
  }
  std::unique_ptr<Run> run;
  Scene scene;
  fs::path out;
  std::string trajectory;  // where --trajectory goes
  try {
    scene = load_scene(a.scene, sets);
    if (a.no_render) scene.render.enabled = false;
    out = a.out.empty() ? fs::path("out") / scene.name : fs::path(a.out);
    // A trajectory that cannot be written is bad input too: said now, not after the bed.
    if (!a.trajectory.empty()) trajectory = trajectory_path(a.trajectory, out.string());
    // --frames is the quick way to see a run: without a movie named (no [render] table, or
    // render.movie empty) it also makes <scene name>.mp4, so the frames need no ffmpeg by hand.
    // Without ffmpeg on PATH the frame sink says so and writes the PNGs only.
    if (a.frames && scene.render.enabled && scene.render.movie.empty())
      scene.render.movie = scene.name + ".mp4";
    RunOptions opt;
    opt.bed_cache = a.no_bed_cache ? "" : a.bed_cache;
    opt.frames = scene.render.enabled || !trajectory.empty();
    if (!a.quiet)
      std::fprintf(stderr, "saltation: preparing %s (bed of %d grains)\n", scene.name.c_str(),
                   scene.grains.count);
    // Ctrl-C, SIGTERM or SIGHUP end the run where it is, with its outputs so far; a second one
    // leaves at once.
    term::install_signal_handlers();
    run = std::make_unique<Run>(scene, opt);
    run->stop_when([] { return term::pending_signal() != 0; });
  } catch (const InputError& e) {
    std::fprintf(stderr, "saltation: %s\n", e.what());
    return kExitBadInput;
  } catch (const NumericalError& e) {
    // While the bed settled: nothing of the run is computed yet, so no folder is made.
    std::fprintf(stderr, "saltation: %s (while the bed settled)\n", e.what());
    return kExitNumerical;
  }
  if (const int signal = term::pending_signal()) {
    std::fprintf(stderr, "saltation: %s while the bed settled: nothing written\n",
                 term::signal_name(signal).c_str());
    return 128 + signal;
  }
  // The input is good: only now does the output folder appear.
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) {
    std::fprintf(stderr, "saltation: cannot create output folder %s: %s\n", out.c_str(),
                 ec.message().c_str());
    return kExitBadInput;
  }
  const Model& m = run->model();
  if (!a.quiet) {
    std::string effects;
    for (const auto& e : run->world().effects()) effects += (effects.empty() ? "" : ", ") + e;
    const char* bed = scene.grains.count == 0 ? "no generated"
                      : run->bed().from_cache ? "cached"
                                              : "newly settled";
    std::fprintf(
        stderr,
        "saltation: %s: N = %zu mobile + %zu floor grains, dt = %.3g s (t_c/%.0f), %s bed\n",
        scene.name.c_str(), run->world().grains().mobile(), run->world().grains().n_fixed, m.dt,
        m.t_contact / m.dt, bed);
    if (m.wind_on) std::fprintf(stderr, "  wind: theta = %.4g, u* = %.4g m/s\n", m.theta, m.u_star);
    std::fprintf(stderr, "  effects: %s\n", effects.c_str());
    for (const auto& w : run->warnings())
      std::fprintf(stderr, "saltation: warning: %s\n", w.c_str());
  }
  std::vector<std::unique_ptr<SnapshotSink>> sinks;
  if (scene.render.enabled) {
#ifdef SALTATION_HAVE_RENDER
    try {
      sinks.push_back(make_frame_sink(scene.render, out.string()));
    } catch (const std::exception& e) {
      std::fprintf(stderr, "saltation: renderer: %s\n", e.what());
      return kExitFailure;
    }
#else
    std::fprintf(stderr, "saltation: warning: built without the renderer; no frames\n");
#endif
  }
  try {
    if (!trajectory.empty()) {
      // A relative FILE lands in the output folder, as every other output; the summary says
      // where.
      sinks.push_back(make_trajectory_sink(trajectory, scene, run->model()));
      run->add_to_summary("trajectory", trajectory);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation: %s\n", e.what());
    return exit_status(e);
  }
  std::vector<SnapshotSink*> raw;
  for (auto& s : sinks) raw.push_back(s.get());
  const bool tty = isatty(STDERR_FILENO) && !a.quiet;
  nlohmann::json summary;
  try {
    summary = run->execute(out.string(), raw,
                           tty ? print_progress : std::function<void(const Progress&)>{});
  } catch (const std::exception& e) {
    if (tty) std::fputc('\n', stderr);
    std::fprintf(stderr, "saltation: %s\n", e.what());
    return exit_status(e);
  }
  if (tty) std::fputc('\n', stderr);
#ifdef SALTATION_HAVE_RENDER
  // Where the movie went (or why it did not), as `saltation render` says it. A failed movie
  // costs the movie only: every other output is written, and the exit status says it (1).
  bool movie_failed = false;
  if (scene.render.enabled && !scene.render.movie.empty() && !sinks.empty())
    if (const auto* frames = dynamic_cast<const render::FrameSink*>(sinks.front().get())) {
      movie_failed = frames->movie_failed();
      if (!a.quiet || movie_failed)
        std::fprintf(stderr, "saltation: %s\n", frames->movie_status().c_str());
    }
#else
  const bool movie_failed = false;
#endif
  if (run->interrupted()) {
    const int signal = term::pending_signal();
    std::fprintf(stderr, "saltation: %s: %s\nsaltation: outputs up to there are in %s\n",
                 term::signal_name(signal).c_str(),
                 summary["interrupted"].get<std::string>().c_str(), out.c_str());
    return 128 + signal;
  }
  if (run->failed()) {
    std::fprintf(stderr, "saltation: %s\nsaltation: outputs up to the failure are in %s\n",
                 summary["error"].get<std::string>().c_str(), out.c_str());
    return kExitNumerical;
  }
  // Said even with --quiet, like the window below: the run's numbers hold hard-wall collisions.
  if (run->world().wall_rescues() > 0)
    std::fprintf(stderr, "saltation: warning: %s\n", run->world().wall_rescue_warning().c_str());
  const auto& sat = summary["saturated_flux"];
  // A window too short to measure is said even with --quiet: the summary has no number to read.
  if (sat["window"] != "ok")
    std::fprintf(stderr, "saltation: warning: %s\n",
                 run->window_warning(run->recorder().saturated_flux()).c_str());
  if (!a.quiet) {
    std::fprintf(stderr, "saltation: done in %.1f s (%.3g particle-steps/s)",
                 summary["wall_seconds"].get<double>(),
                 summary["particle_steps_per_second"].get<double>());
    if (sat["error"].is_number())
      std::fprintf(stderr, "; saturated q~ = %.4g +- %.2g over [%.2f, %.2f] s",
                   sat["q_tilde"].get<double>(), sat["error"].get<double>(),
                   sat["t_start"].get<double>(), sat["t_end"].get<double>());
    if (summary["settled"].get<bool>())
      std::fprintf(stderr, "; flux stopped at t = %.3f s", summary["settling_time"].get<double>());
    std::fprintf(stderr, "\nsaltation: outputs in %s/\n", out.c_str());
  }
  return movie_failed ? kExitFailure : kExitOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "saltation: grain-by-grain simulation of wind-blown sand (Carneiro, Paehtz & Herrmann, PRL "
      "2011)"};
  app.set_version_flag("--version", std::string("saltation ") + SALTATION_VERSION);
  app.require_subcommand(1);

  RunArgs ra;
  CLI::App* run = app.add_subcommand("run", "Simulate a scene and write its outputs");
  run->add_option("scene", ra.scene, "Scene file (TOML), e.g. assets/scenes/onset.toml")
      ->required();
  run->add_option("--set", ra.sets,
                  "Override a scene key, e.g. --set wind.shields=0.05 (repeatable)");
  run->add_option("--out", ra.out, "Output folder (default: out/<scene name>/)");
  run->add_option(
      "--bed-cache", ra.bed_cache,
      "Folder of settled beds to reuse (default: $SALTATION_BED_CACHE or ~/.cache/saltation/beds)");
  run->add_flag("--no-bed-cache", ra.no_bed_cache, "Settle the bed anew and keep no copy");
  run->add_flag("--frames", ra.frames,
                "Render frames even if the scene has no [render] table; without a movie named "
                "(render.movie) also make <scene name>.mp4 in the output folder (needs ffmpeg "
                "on PATH)");
  run->add_flag("--no-render", ra.no_render,
                "Do not render, even if the scene has a [render] table");
  run->add_flag("-q,--quiet", ra.quiet, "Print only errors");
  run->add_option("--fps", ra.fps, "Frames per simulated second (render.fps)");
  run->add_option("--size", ra.size,
                  "Frame size WIDTHxHEIGHT in pixels (render.width, render.height)");
  run->add_option("--color-by", ra.color_by, "speed, vx, vy or height (render.color_by)");
  run->add_option("--movie", ra.movie,
                  "Movie file name in the output folder, .mp4 or .gif (render.movie)");
  run->add_option(
      "--trajectory", ra.trajectory,
      "Record the grain states at render.fps into this file (for saltation render/export)");

  StudyOptions sa;
  bool study_no_bed_cache = false;
  sa.bed_cache = default_bed_cache();
  CLI::App* study = app.add_subcommand("study", "Studies of the numerics");
  study->require_subcommand(1);
  CLI::App* accuracy = study->add_subcommand(
      "accuracy",
      "What accuracy costs: a grid over dt, stiffness, wind update, T_w, skin and grid; "
      "writes accuracy.csv, accuracy.md and accuracy.png");
  accuracy->add_flag("--reduced", sa.reduced, "CI-sized grid and runs (a few minutes)");
  accuracy->add_option(
      "--out", sa.out_dir,
      "Output folder (default: out/study; --out docs replaces the committed study)");
  accuracy->add_option("--jobs", sa.jobs, "Points run in parallel (default: the number of cores)");
  accuracy->add_option("--scene", sa.scene,
                       "Scene of the flux runs (default: assets/scenes/onset.toml)");
  accuracy->add_option("--bed-cache", sa.bed_cache, "Folder of settled beds to reuse");
  accuracy->add_flag("--no-bed-cache", study_no_bed_cache, "Settle every bed anew");
  accuracy->add_flag("-q,--quiet", sa.quiet, "Print only errors");

  saltation::sweep::SweepCommands sweep_commands(app);  // sweep, merge, figures
  const saltation::sweep::CompareCommand compare_command(app);
  const LiveCommand live_command = add_live_command(app);
  const ReplayCommands replay_commands = add_replay_commands(app);  // render, export
  const ServeCommand serve_command = add_serve_command(app);

  refuse_empty_paths(app);
  refuse_options_as_values(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : kExitBadInput;
  }
  if (run->parsed()) return run_command(ra);
  if (live_command.parsed()) return live_command.run();
  if (serve_command.parsed()) return serve_command.run();
  if (replay_commands.parsed()) return replay_commands.run();
  if (const int status = sweep_commands.execute(); status >= 0) return status;
  if (const int status = compare_command.execute(); status >= 0) return status;
  if (accuracy->parsed()) {
    if (study_no_bed_cache) sa.bed_cache.clear();
    sa.command = "saltation";
    for (int i = 1; i < argc; ++i) sa.command += std::string(" ") + argv[i];
    return run_accuracy_study(sa);
  }
  return 0;
}
