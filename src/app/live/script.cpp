#include "app/live/script.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

#include "core/scene.h"
#include "core/text.h"

namespace saltation {

bool parse_number(const std::string& text, double& out) {
  if (text.empty()) return false;
  char* end = nullptr;
  out = std::strtod(text.c_str(), &end);
  return end && *end == '\0' && std::isfinite(out);
}

std::optional<bool> parse_bool(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(),
                 [](unsigned char c) { return std::tolower(c); });
  if (text == "true" || text == "on" || text == "1" || text == "yes") return true;
  if (text == "false" || text == "off" || text == "0" || text == "no") return false;
  return std::nullopt;
}

std::vector<std::string> split_overlays(const std::string& text) {
  std::vector<std::string> out;
  if (text == "none" || text.empty()) return out;
  std::stringstream s(text);
  std::string item;
  while (std::getline(s, item, ',')) {
    if (item.empty()) continue;
    out.push_back(item);
  }
  return out;
}

std::vector<ScriptCommand> parse_script(const std::string& text, const std::string& source) {
  std::vector<ScriptCommand> out;
  std::istringstream in(text);
  std::string raw;
  int line = 0;
  auto fail = [&](const std::string& what) {
    throw std::runtime_error(source + ":" + std::to_string(line) + ": " + what);
  };
  while (std::getline(in, raw)) {
    ++line;
    if (!raw.empty() && raw.back() == '\r') raw.pop_back();
    const std::size_t first = raw.find_first_not_of(" \t");
    if (first == std::string::npos || raw[first] == '#') continue;
    std::string body = raw.substr(first);
    const std::size_t name_end = body.find_first_of(" \t");
    ScriptCommand c;
    c.line = line;
    c.name = body.substr(0, name_end);
    std::string rest = name_end == std::string::npos ? "" : body.substr(name_end);
    const std::size_t rest_start = rest.find_first_not_of(" \t");
    rest = rest_start == std::string::npos ? "" : rest.substr(rest_start);
    while (!rest.empty() && (rest.back() == ' ' || rest.back() == '\t')) rest.pop_back();
    if (c.name == "caption" || c.name == "snapshot") {
      if (!rest.empty()) c.args.push_back(rest);
    } else {
      // Words, up to a trailing comment.
      std::istringstream words(rest);
      std::string w;
      while (words >> w) {
        if (w[0] == '#') break;
        c.args.push_back(w);
      }
    }
    const auto nargs = c.args.size();
    double v = 0;
    if (c.name == "set") {
      if (nargs != 2) fail("set takes a key and a value, e.g. 'set wind.shields 0.05'");
      const std::string& key = c.args[0];
      const std::string& value = c.args[1];
      if (key == "wind.shields") {
        if (!parse_number(value, v) || v < 0 || v > kMaxShields)
          fail(key + ": expected a number from 0 to " + format("%g", kMaxShields) + " (got '" +
               value + "')");
      } else if (key == "wind.lift") {
        if (!parse_number(value, v) || v < 0)
          fail(key + ": expected a number >= 0 (got '" + value + "')");
      } else if (key == "perturbation.probability") {
        if (!parse_number(value, v) || v < 0 || v > 1)
          fail(key + ": expected a probability in [0, 1] (got '" + value + "')");
      } else if (key == "perturbation.interval") {
        if (!parse_number(value, v) || v <= 0)
          fail(key + ": expected seconds > 0 (got '" + value + "')");
      } else if (key == "wind.feedback") {
        if (!parse_bool(value)) fail(key + ": expected true or false (got '" + value + "')");
      } else if (key == "render.color_by") {
        if (std::find(kColorByNames.begin(), kColorByNames.end(), value) == kColorByNames.end())
          fail(key + ": expected speed, vx, vy or height (got '" + value + "')");
      } else if (key == "render.overlays") {
        for (const auto& o : split_overlays(value))
          if (std::find(kOverlayNames.begin(), kOverlayNames.end(), o) == kOverlayNames.end())
            fail(key + ": unknown overlay '" + o +
                 "' (a comma list of wind, concentration, momentum, h0, or none)");
      } else {
        fail("set: unknown key '" + key +
             "' (wind.shields, wind.lift, wind.feedback, perturbation.probability, "
             "perturbation.interval, render.color_by, render.overlays)");
      }
    } else if (c.name == "perturb") {
      if (nargs > 1 || (nargs == 1 && (!parse_number(c.args[0], v) || v < 0 || v > 1)))
        fail("perturb takes an optional probability in [0, 1]");
    } else if (c.name == "run") {
      if (nargs != 1 || !parse_number(c.args[0], v) || v <= 0)
        fail("run takes the simulated seconds to run, > 0 (e.g. 'run 0.5')");
    } else if (c.name == "snapshot") {
      if (nargs != 1) fail("snapshot takes a file name (e.g. 'snapshot start.png')");
    } else if (c.name == "record") {
      if (nargs != 1 || (c.args[0] != "on" && c.args[0] != "off")) fail("record takes on or off");
    } else if (c.name == "print" || c.name == "quit") {
      if (nargs != 0) fail(c.name + " takes no arguments");
    } else if (c.name == "caption") {
      // any text, or none to clear
    } else {
      fail("unknown command '" + c.name +
           "' (set, perturb, run, snapshot, record, print, caption, quit; # for comments)");
    }
    out.push_back(std::move(c));
  }
  return out;
}

void check_script(const std::vector<ScriptCommand>& cmds, const Scene& scene,
                  const std::string& source, bool can_render) {
  for (const auto& c : cmds) {
    const std::string where = source + ":" + std::to_string(c.line) + ": ";
    if (c.name == "set" && c.args[0].rfind("wind.", 0) == 0 && !scene.wind.enabled)
      throw std::runtime_error(where + c.args[0] + ": the scene has no [wind] table");
    if (c.name == "set" && c.args[0] == "wind.lift" && scene.wind.drag == DragLaw::kNone &&
        c.args[1] != "0")
      throw std::runtime_error(where +
                               "wind.lift: lift needs a drag law (the scene has wind.drag = none)");
    if ((c.name == "snapshot" || (c.name == "record" && c.args[0] == "on")) && !can_render)
      throw std::runtime_error(where + c.name + ": this build has no renderer");
  }
}

}  // namespace saltation
