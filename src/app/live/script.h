// The lessons of `saltation live`: scripts of one command per line, parsed and checked as a
// whole before anything runs.
#pragma once

#include <optional>
#include <string>
#include <vector>

namespace saltation {

struct Scene;

/// A scripted lesson, one command per line (blank lines and # comments ignored):
///   set KEY VALUE     wind.shields, wind.lift, wind.feedback, perturbation.probability,
///                     perturbation.interval, render.color_by, render.overlays (comma list)
///   perturb [C]       lift surface grains now (probability C; default the periodic one or 0.2)
///   run SECONDS       simulate that long
///   snapshot FILE     a PNG of the current state (relative to the output folder)
///   record on|off     a recording: DIR/recording_N/frames/ at render.fps (simulated time),
///                     and its movie DIR/recording_N/recording_N.mp4 when it stops
///   print             one status line on stdout: t, theta, u*, q~, airborne
///   caption [TEXT]    caption on the frames from now on (none without text)
///   quit              end here
struct ScriptCommand {
  int line = 0;
  std::string name;
  std::vector<std::string> args;  // words after the name (caption and snapshot: the rest as one)
};

/// Parses and checks a script; throws std::runtime_error "SOURCE:LINE: what is wrong".
std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& source);

/// Checks what a parsed script asks of this scene and build (a wind, a drag law for lift, a
/// renderer for snapshots and recordings), before anything runs; throws as parse_script.
void check_script(const std::vector<ScriptCommand>& cmds, const Scene& scene,
                  const std::string& source, bool can_render);

/// A number of the whole text (finite); false when the text is not one.
bool parse_number(const std::string& text, double& out);
/// true/on/1/yes or false/off/0/no, any case.
std::optional<bool> parse_bool(std::string text);
/// A comma list of overlays; "none" or "" for none.
std::vector<std::string> split_overlays(const std::string& text);

}  // namespace saltation
