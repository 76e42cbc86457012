#include "app/serve/control.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <vector>

namespace saltation::serve {

namespace {

using json = nlohmann::json;

std::string number_text(double v) {
  char s[40];
  std::snprintf(s, sizeof s, "%.17g", v);
  return s;
}

/// The lesson line, checked as a lesson's would be.
ScriptCommand lesson_line(const std::string& line) {
  std::vector<ScriptCommand> parsed = parse_script(line, "control");
  if (parsed.size() != 1) throw std::runtime_error("control: expected one command");
  return parsed.front();
}

double number(const json& j, const char* key, const std::string& cmd) {
  if (!j.contains(key)) throw std::runtime_error(cmd + ": \"" + key + "\" is missing");
  const json& v = j.at(key);
  if (!v.is_number())
    throw std::runtime_error(cmd + ": \"" + key + "\" must be a number (got " + v.dump() + ")");
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw std::runtime_error(cmd + ": \"" + key + "\" must be finite");
  return x;
}

std::optional<bool> flag(const json& j, const std::string& cmd) {
  if (!j.contains("on")) return std::nullopt;
  if (!j.at("on").is_boolean())
    throw std::runtime_error(cmd + ": \"on\" must be true or false (got " + j.at("on").dump() +
                             ")");
  return j.at("on").get<bool>();
}

std::string text(const json& j, const char* key, const std::string& cmd) {
  if (!j.contains(key)) throw std::runtime_error(cmd + ": \"" + key + "\" is missing");
  if (!j.at(key).is_string()) throw std::runtime_error(cmd + ": \"" + key + "\" must be a string");
  std::string s = j.at(key).get<std::string>();
  for (char& c : s)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  return s;
}

Control parse(const json& j) {
  if (!j.is_object())
    throw std::runtime_error("a control is a JSON object, e.g. {\"cmd\":\"perturb\"}");
  if (!j.contains("cmd") || !j.at("cmd").is_string())
    throw std::runtime_error("a control needs \"cmd\", one of: " + std::string(kControlNames));
  Control c;
  c.cmd = j.at("cmd").get<std::string>();
  const std::string& cmd = c.cmd;
  if (cmd == "theta") {
    c.line = lesson_line("set wind.shields " + number_text(number(j, "value", cmd)));
  } else if (cmd == "perturb") {
    c.line = lesson_line(j.contains("value") ? "perturb " + number_text(number(j, "value", cmd))
                                             : "perturb");
  } else if (cmd == "lift" || cmd == "perturbation" || cmd == "color_lock" || cmd == "pause") {
    c.on = flag(j, cmd);
  } else if (cmd == "feedback") {
    c.on = flag(j, cmd);
    if (c.on) c.line = lesson_line(std::string("set wind.feedback ") + (*c.on ? "on" : "off"));
  } else if (cmd == "resume" || cmd == "step" || cmd == "view_reset" || cmd == "snapshot") {
    // no arguments
  } else if (cmd == "speed") {
    // 0: as fast as the machine goes; otherwise simulated seconds per wall second.
    c.value = number(j, "value", cmd);
    if (c.value < 0 || c.value > kMaxSpeed)
      throw std::runtime_error(
          "speed: expected simulated seconds per wall second from 0 (as fast "
          "as it goes) to " +
          number_text(kMaxSpeed) + " (got " + number_text(c.value) + ")");
  } else if (cmd == "color_by") {
    c.line = lesson_line("set render.color_by " + text(j, "value", cmd));
  } else if (cmd == "overlays") {
    std::string list;
    if (j.contains("value") && j.at("value").is_array()) {
      for (const json& o : j.at("value")) {
        if (!o.is_string()) throw std::runtime_error("overlays: a list of names");
        list += (list.empty() ? "" : ",") + o.get<std::string>();
      }
    } else {
      list = text(j, "value", cmd);
    }
    if (list.empty()) list = "none";
    if (list.find(' ') != std::string::npos)
      throw std::runtime_error("overlays: a comma list without spaces, e.g. wind,h0");
    c.line = lesson_line("set render.overlays " + list);
  } else if (cmd == "zoom") {
    c.value = number(j, "factor", cmd);
    if (c.value < 0.01 || c.value > 100)
      throw std::runtime_error("zoom: \"factor\" from 0.01 to 100 (got " + number_text(c.value) +
                               ")");
  } else if (cmd == "pan") {
    c.value = j.contains("dx") ? number(j, "dx", cmd) : 0.0;
    c.value2 = j.contains("dy") ? number(j, "dy", cmd) : 0.0;
    if (std::abs(c.value) > 10 || std::abs(c.value2) > 10)
      throw std::runtime_error("pan: \"dx\" and \"dy\" from -10 to 10 (fifths of the view)");
  } else if (cmd == "record") {
    const std::optional<bool> on = flag(j, cmd);
    if (!on) throw std::runtime_error("record: \"on\" (true or false) is missing");
    c.line = lesson_line(std::string("record ") + (*on ? "on" : "off"));
  } else if (cmd == "caption") {
    std::string t = j.contains("text") ? text(j, "text", cmd) : "";
    if (t.size() > 200) throw std::runtime_error("caption: at most 200 characters");
    c.line = lesson_line("caption " + t);
  } else if (cmd == "line") {
    // A lesson line as typed (set, perturb, record, caption, print); `run` and `quit` belong to
    // a lesson, not to one line of the page, and `snapshot FILE` writes where the page says.
    const std::string t = text(j, "text", cmd);
    if (t.size() > 300) throw std::runtime_error("line: at most 300 characters");
    c.line = lesson_line(t);
    const std::string& name = c.line->name;
    if (name == "run" || name == "quit" || name == "snapshot")
      throw std::runtime_error("line: '" + name +
                               "' is not a control (set, perturb, record, caption, print)");
  } else if (cmd == "lesson") {
    // One of the lessons compiled in (the session says which exist).
    c.name = text(j, "name", cmd);
    if (c.name.empty() || c.name.size() > 40 ||
        c.name.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_-") != std::string::npos)
      throw std::runtime_error("lesson: \"name\" is a lesson's name, e.g. onset");
  } else if (cmd == "lesson_stop") {
    // no arguments
  } else {
    throw std::runtime_error("unknown control '" + cmd + "' (" + kControlNames + ")");
  }
  return c;
}

}  // namespace

std::optional<Control> parse_control(std::string_view text, std::string& error) {
  try {
    const json j = json::parse(text.begin(), text.end());
    return parse(j);
  } catch (const json::exception&) {
    error = "not JSON: a control is a JSON object, e.g. {\"cmd\":\"theta\",\"value\":0.02}";
  } catch (const std::exception& e) {
    error = e.what();
    // parse_script says where: "control:1: ..."; the page has no lines.
    if (error.rfind("control:1: ", 0) == 0) error = error.substr(11);
  }
  return std::nullopt;
}

}  // namespace saltation::serve
