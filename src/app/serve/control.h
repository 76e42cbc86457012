// The controls of `saltation serve`: JSON messages from the page, e.g. {"cmd":"theta",
// "value":0.02}, checked and turned into what they do. Those that a lesson can say too become a
// lesson line ("set wind.shields 0.02", "perturb", "record on", ...) checked by parse_script and
// carried out by the interpreter, so the terminal, the lessons and the page have one way to do
// each thing and one set of limits; the rest (pause, step, speed, toggles, zoom) are the live
// view's keys, carried out on the same Session.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "app/live/script.h"

namespace saltation::serve {

/// The commands, as the page and the README list them.
inline constexpr const char* kControlNames =
    "theta, perturb, lift, feedback, perturbation, pause, resume, step, speed, color_by, "
    "overlays, color_lock, zoom, view_reset, pan, record, snapshot, caption, line, lesson, "
    "lesson_stop";

/// The largest simulation speed a control may ask (simulated seconds per wall second).
constexpr double kMaxSpeed = 1000;

struct Control {
  std::string cmd;
  std::optional<ScriptCommand> line;  // when it is a lesson line
  double value = 0;                   // speed, zoom factor; pan dx
  double value2 = 0;                  // pan dy
  std::optional<bool> on;             // toggles: absent = flip
  std::string name;                   // lesson
};

/// Parses and checks one control message; nullopt and `error` set when it is not one (malformed
/// JSON, unknown command, a value of the wrong type, NaN, out of range). Needs no session:
/// the server checks messages on its own thread and answers the sender at once.
std::optional<Control> parse_control(std::string_view text, std::string& error);

}  // namespace saltation::serve
