#include "app/replay/replay.h"

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/replay/export.h"
#include "app/replay/trajectory.h"
#include "core/errors.h"
#include "core/scene.h"
#ifdef SALTATION_HAVE_RENDER
#include "render/frame_sink.h"
#endif

namespace saltation {

namespace fs = std::filesystem;
using json = nlohmann::json;

namespace {

// ---- render (replay) -----------------------------------------------------------------------

struct ReplayArgs {
  std::string trajectory;
  std::string out;
  std::vector<std::string> sets;
  bool quiet = false;
};

std::string toml_value(const json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  if (v.is_number_integer()) return std::to_string(v.get<long long>());
  if (v.is_number()) {
    std::string s = v.dump();  // shortest round trip
    if (s.find_first_of(".eE") == std::string::npos) s += ".0";
    return s;
  }
  if (v.is_string()) return v.dump();  // JSON string escapes are TOML basic-string escapes
  if (v.is_array()) {
    std::string s = "[";
    for (const auto& e : v) s += (s.size() > 1 ? ", " : "") + toml_value(e);
    return s + "]";
  }
  return "\"\"";
}

int render_command(const ReplayArgs& a) {
#ifndef SALTATION_HAVE_RENDER
  (void)a;
  std::fprintf(stderr, "saltation render: built without the renderer\n");
  return kExitFailure;
#else
  std::unique_ptr<TrajectoryReader> reader;
  RenderSection render;
  try {
    reader = std::make_unique<TrajectoryReader>(a.trajectory);
    const json rj = reader->header().value("render", json::object());
    for (const auto& set : a.sets)
      if (set.rfind("render.", 0) != 0)
        throw std::runtime_error(
            "--set " + set + ": only render.* keys change a replay (the simulation is recorded)");
    // The recorded render table as TOML, with the overrides checked by the scene reader.
    std::string toml = "[render]\n";
    for (const auto& [key, value] : rj.items())
      if (key != "enabled") toml += key + " = " + toml_value(value) + "\n";
    Scene scene = parse_scene(toml, a.trajectory + " (render table)", a.sets);
    render = scene.render;
    render.enabled = true;
  } catch (const std::exception& e) {  // the trajectory or the render table is bad input
    std::fprintf(stderr, "saltation render: %s\n", e.what());
    return kExitBadInput;
  }
  const std::string scene_name = reader->header().value("scene", std::string("trajectory"));
  const fs::path out = a.out.empty() ? fs::path("out") / (scene_name + "-replay") : fs::path(a.out);
  long frames = 0;
  bool movie_failed = false;
  try {
    std::error_code ec;
    fs::create_directories(out, ec);
    auto sink = make_frame_sink(render, out.string(), /*beside_simulation=*/false);
    Snapshot s;
    while (reader->next(s)) {
      sink->consume(std::move(s));
      ++frames;
    }
    sink->finish();
    // A failed movie costs the movie only (the frames are written), and the exit status says it.
    if (auto* fsink = dynamic_cast<render::FrameSink*>(sink.get());
        fsink && !render.movie.empty()) {
      movie_failed = fsink->movie_failed();
      if (!a.quiet || movie_failed)
        std::fprintf(stderr, "saltation render: movie: %s\n", fsink->movie_status().c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation render: %s\n", e.what());
    return exit_status(e);
  }
  if (reader->truncated())
    std::fprintf(
        stderr,
        "saltation render: warning: %s ends inside a frame (cut short); %ld whole frames read\n",
        a.trajectory.c_str(), frames);
  if (!a.quiet)
    std::fprintf(stderr, "saltation render: %ld snapshots of %s rendered into %s/frames/\n", frames,
                 a.trajectory.c_str(), out.c_str());
  return movie_failed ? kExitFailure : kExitOk;
#endif
}

// ---- export --------------------------------------------------------------------------------

struct ExportArgs {
  std::string trajectory;
  std::string format;
  std::string out;
  bool quiet = false;
};

int export_command(const ExportArgs& a) {
  std::unique_ptr<TrajectoryReader> reader;
  try {
    reader = std::make_unique<TrajectoryReader>(a.trajectory);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation export: %s\n", e.what());
    return kExitBadInput;
  }
  const fs::path traj(a.trajectory);
  const fs::path out = a.out.empty() ? traj.parent_path() / (traj.stem().string() + "_" + a.format)
                                     : fs::path(a.out);
  long frames = 0;
  std::string where;
  try {
    std::error_code ec;
    fs::create_directories(out, ec);
    if (a.format == "xyz") {
      where = (out / (traj.stem().string() + ".xyz")).string();
      frames = export_xyz(*reader, where);
    } else {
      where = out.string() + "/frame_*.vtk";
      frames = export_vtk(*reader, out.string());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation export: %s\n", e.what());
    return exit_status(e);
  }
  if (reader->truncated())
    std::fprintf(stderr, "saltation export: warning: %s ends inside a frame (cut short)\n",
                 a.trajectory.c_str());
  if (!a.quiet) std::fprintf(stderr, "saltation export: %ld frames to %s\n", frames, where.c_str());
  return 0;
}

}  // namespace

// ---- Registration --------------------------------------------------------------------------

struct ReplayCommands::State {
  ReplayArgs render;
  ExportArgs exp;
  CLI::App* render_app = nullptr;
  CLI::App* export_app = nullptr;
};

bool ReplayCommands::parsed() const {
  return state && (state->render_app->parsed() || state->export_app->parsed());
}

int ReplayCommands::run() const {
  if (state->render_app->parsed()) return render_command(state->render);
  if (state->export_app->parsed()) return export_command(state->exp);
  return 0;
}

ReplayCommands add_replay_commands(CLI::App& app) {
  ReplayCommands c;
  c.state = std::make_shared<ReplayCommands::State>();
  auto& st = *c.state;

  CLI::App* rend = app.add_subcommand("render",
                                      "Re-render a recorded trajectory (run --trajectory) through "
                                      "the frame sink, without simulating");
  rend->add_option("trajectory", st.render.trajectory, "Trajectory file")->required();
  rend->add_option("--out", st.render.out, "Output folder (default: out/<scene name>-replay/)");
  rend->add_option(
      "--set", st.render.sets,
      "Override a render key, e.g. --set render.color_by=vx (default: the recorded run's table)");
  rend->add_flag("-q,--quiet", st.render.quiet, "Print only errors");
  st.render_app = rend;

  CLI::App* exp = app.add_subcommand(
      "export",
      "Convert a recorded trajectory to extended XYZ (OVITO) or legacy VTK polydata (ParaView)");
  exp->add_option("trajectory", st.exp.trajectory, "Trajectory file")->required();
  exp->add_option("--format", st.exp.format, "xyz or vtk")
      ->required()
      ->check(CLI::IsMember({"xyz", "vtk"}));
  exp->add_option("--out", st.exp.out,
                  "Output folder (default: next to the trajectory, <name>_<format>/)");
  exp->add_flag("-q,--quiet", st.exp.quiet, "Print only errors");
  st.export_app = exp;
  return c;
}

}  // namespace saltation
