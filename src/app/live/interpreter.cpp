#include "app/live/interpreter.h"

#include <cstdio>
#include <optional>

#include "app/live/terminal.h"

namespace saltation::live {

bool execute(Session& s, const ScriptCommand& c) {
  double v = 0;
  if (c.name == "set") {
    const std::string& key = c.args[0];
    const std::string& value = c.args[1];
    if (key == "wind.shields") {
      parse_number(value, v);
      s.set_shields(v, "set");
    } else if (key == "wind.lift") {
      parse_number(value, v);
      s.set_lift(v);
    } else if (key == "wind.feedback") {
      s.set_feedback(*parse_bool(value));
    } else if (key == "perturbation.probability") {
      parse_number(value, v);
      s.set_perturbation(v);
    } else if (key == "perturbation.interval") {
      parse_number(value, v);
      s.set_perturbation_interval(v);
    } else if (key == "render.color_by") {
      s.set_color_by(value);
    } else if (key == "render.overlays") {
      s.set_overlays(split_overlays(value));
    }
  } else if (c.name == "perturb") {
    std::optional<double> p;
    if (!c.args.empty()) {
      parse_number(c.args[0], v);
      p = v;
    }
    s.perturb(p);
  } else if (c.name == "snapshot") {
    s.write_snapshot(c.args[0]);
  } else if (c.name == "record") {
    s.set_recording(c.args[0] == "on");
  } else if (c.name == "print") {
    std::printf("%s\n", s.print_line().c_str());
    std::fflush(stdout);
  } else if (c.name == "caption") {
    s.set_caption(c.args.empty() ? "" : c.args[0]);
  } else if (c.name == "quit") {
    return false;
  }
  return true;
}

double run_seconds(const ScriptCommand& c) {
  double v = 0;
  parse_number(c.args[0], v);
  return v;
}

EndReason run_script(Session& s, const std::vector<ScriptCommand>& commands) {
  EndReason reason = EndReason::kScriptEnd;
  for (const ScriptCommand& c : commands) {
    if (term::pending_signal()) break;
    if (c.name == "run") {
      s.log("run " + c.args[0]);
      if (!s.advance(s.now() + run_seconds(c))) break;
    } else if (!execute(s, c)) {
      reason = EndReason::kQuit;
      break;
    }
  }
  if (const int sig = term::pending_signal()) reason = end_by_signal(sig);
  return reason;
}

}  // namespace saltation::live
