// Reads a scene from TOML (plus --set overrides), checks every value and names file, line and key
// in every message. The keys are a table (`fields()`): one entry per dotted key, with its reader
// and its limits, so the file and --set go through exactly the same checks.
#include "core/scene.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <utility>

#include "core/text.h"

namespace saltation {

// Lines in key_lines are 1-based; 0 marks a key whose value came from --set (see apply_override).
std::string Scene::where(const std::string& key) const {
  const auto it = key_lines.find(key);
  if (it != key_lines.end() && it->second <= 0) return "--set " + key;
  if (source.empty()) return key;
  if (it == key_lines.end()) return source + ": " + key;
  return source + ":" + std::to_string(it->second) + ": " + key;
}

namespace {

[[noreturn]] void fail(const std::string& at, const std::string& what) {
  throw SceneError{at + ": " + what};
}

// A value the user wrote: the shortest text that reads back as the same double.
std::string fmt(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  if (std::strtod(buf, nullptr) == v) return buf;
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

// A limit (possibly computed, like width * d_mean): readable rather than exact.
std::string fmt_bound(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string in_quotes(const std::string& s) {
  return "\"" + s + "\"";
}

std::string type_name(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "table";
    case toml::node_type::array:
      return "array";
    case toml::node_type::string:
      return "string";
    case toml::node_type::integer:
      return "integer";
    case toml::node_type::floating_point:
      return "float";
    case toml::node_type::boolean:
      return "boolean";
    case toml::node_type::date:
      return "date";
    case toml::node_type::time:
      return "time";
    case toml::node_type::date_time:
      return "date-time";
    default:
      return "nothing";
  }
}

// ---------------------------------------------------------------------------------------------
// Limits: the bounds a number must keep; a message names only the bound that was broken.

struct Bound {
  enum Op { kGt, kGe, kLt, kLe } op;
  double value;
  std::string name;  // what the bound is, when it comes from another key ("domain.width * ...")

  bool holds(double v) const {
    switch (op) {
      case kGt:
        return v > value;
      case kGe:
        return v >= value;
      case kLt:
        return v < value;
      case kLe:
        return v <= value;
    }
    return false;
  }
  const char* symbol() const {
    static const char* const kSymbols[] = {">", ">=", "<", "<="};
    return kSymbols[op];
  }
};

class Limits {
 public:
  explicit Limits(std::string unit = "") : unit_(std::move(unit)) {}
  Limits gt(double v, std::string name = "") const {
    return with({Bound::kGt, v, std::move(name)});
  }
  Limits ge(double v, std::string name = "") const {
    return with({Bound::kGe, v, std::move(name)});
  }
  Limits lt(double v, std::string name = "") const {
    return with({Bound::kLt, v, std::move(name)});
  }
  Limits le(double v, std::string name = "") const {
    return with({Bound::kLe, v, std::move(name)});
  }
  Limits even() const {
    Limits l = *this;
    l.even_ = true;
    return l;
  }

  void check(double v, const std::string& at) const {
    for (const Bound& b : bounds_) {
      if (b.holds(v)) continue;
      std::string limit = b.name.empty() ? fmt_bound(b.value) : b.name + " = " + fmt_bound(b.value);
      if (!unit_.empty()) limit += " " + unit_;
      fail(at, std::string("must be ") + b.symbol() + " " + limit + " (got " + fmt(v) + ")");
    }
    if (even_ && std::fmod(v, 2.0) != 0) fail(at, "must be even (got " + fmt(v) + ")");
  }

 private:
  Limits with(Bound b) const {
    Limits l = *this;
    l.bounds_.push_back(std::move(b));
    return l;
  }
  std::string unit_;
  std::vector<Bound> bounds_;
  bool even_ = false;
};

// ---------------------------------------------------------------------------------------------
// Readers: one TOML value to one C++ value, or a type error naming the key.

double read_real(const toml::node& n, const std::string& at) {
  double v = 0;
  if (const auto* f = n.as_floating_point()) {
    v = f->get();
  } else if (const auto* i = n.as_integer()) {
    v = static_cast<double>(i->get());
  } else {
    fail(at, "expected a number (got " + type_name(n) + ")");
  }
  if (!std::isfinite(v)) fail(at, "must be a finite number (got " + fmt(v) + ")");
  return v;
}

double read_real(const toml::node& n, const std::string& at, const Limits& limits) {
  const double v = read_real(n, at);
  limits.check(v, at);
  return v;
}

std::int64_t read_integer(const toml::node& n, const std::string& at) {
  const auto* i = n.as_integer();
  if (!i) fail(at, "expected an integer (got " + type_name(n) + ")");
  return i->get();
}

bool read_bool(const toml::node& n, const std::string& at) {
  const auto* b = n.as_boolean();
  if (!b) fail(at, "expected true or false (got " + type_name(n) + ")");
  return b->get();
}

std::string read_string(const toml::node& n, const std::string& at) {
  const auto* s = n.as_string();
  if (!s) fail(at, "expected a string (got " + type_name(n) + ")");
  return s->get();
}

// A string that must be one of `names`.
std::string read_word(const toml::node& n, const std::string& at,
                      const std::vector<std::string>& names) {
  std::string word = read_string(n, at);
  if (std::find(names.begin(), names.end(), word) == names.end())
    fail(at, "must be one of " + join(names) + " (got " + in_quotes(word) + ")");
  return word;
}

template <class E>
using Choices = std::vector<std::pair<std::string, E>>;

template <class E>
E read_choice(const toml::node& n, const std::string& at, const Choices<E>& choices) {
  std::vector<std::string> names;
  for (const auto& c : choices) names.push_back(c.first);
  const std::string word = read_word(n, at, names);
  for (const auto& c : choices)
    if (c.first == word) return c.second;
  return choices.front().second;  // not reached: read_word accepted a listed name
}

// ---------------------------------------------------------------------------------------------
// The keys. Each Field reads one dotted key into the Scene; `at` is where() of that key.

using Apply = std::function<void(Scene&, const toml::node&, const std::string& at)>;

struct Field {
  std::string key;
  Apply apply;
};

// KEY(run, seed) gives both the dotted name "run.seed" and an accessor for s.run.seed, so the
// name in the file and the member it fills cannot drift apart.
#define KEY(table, member)                     \
#table "." #member, [](Scene & s) -> auto& { \
    return s.table.member;                     \
  }

template <class Ref>
Field real(const char* key, Ref ref, Limits limits = Limits()) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            ref(s) = read_real(n, at, limits);
          }};
}

template <class Ref>
Field integer(const char* key, Ref ref, Limits limits = Limits()) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            const std::int64_t v = read_integer(n, at);
            limits.check(static_cast<double>(v), at);
            if (v < INT_MIN || v > INT_MAX)
              fail(at, "must fit in a 32-bit integer (got " + std::to_string(v) + ")");
            ref(s) = static_cast<int>(v);
          }};
}

// A random seed: any integer >= 0 (fills std::uint64_t or std::optional<std::uint64_t>).
template <class Ref>
Field seed(const char* key, Ref ref) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            const std::int64_t v = read_integer(n, at);
            if (v < 0) fail(at, "must be >= 0 (got " + std::to_string(v) + ")");
            ref(s) = static_cast<std::uint64_t>(v);
          }};
}

template <class Ref>
Field boolean(const char* key, Ref ref) {
  return {key,
          [=](Scene& s, const toml::node& n, const std::string& at) { ref(s) = read_bool(n, at); }};
}

template <class Ref, class E>
Field choice(const char* key, Ref ref, Choices<E> choices) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            ref(s) = read_choice(n, at, choices);
          }};
}

template <class Ref>
Field word(const char* key, Ref ref, std::vector<std::string> names) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            ref(s) = read_word(n, at, names);
          }};
}

template <class Ref>
Field text(const char* key, Ref ref) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            ref(s) = read_string(n, at);
          }};
}

template <class Ref>
Field words(const char* key, Ref ref, std::vector<std::string> names) {
  return {key, [=](Scene& s, const toml::node& n, const std::string& at) {
            const auto* list = n.as_array();
            if (!list) fail(at, "expected an array of strings (got " + type_name(n) + ")");
            std::vector<std::string> out;
            for (std::size_t i = 0; i < list->size(); ++i)
              out.push_back(read_word(*list->get(i), at + "[" + std::to_string(i) + "]", names));
            ref(s) = std::move(out);
          }};
}

// The scene's name names its output; a path separator in it would escape the output folder.
Field scene_name() {
  return {"scene.name", [](Scene& s, const toml::node& n, const std::string& at) {
            const std::string name = read_string(n, at);
            if (name.empty() || name == "." || name == ".." ||
                name.find_first_of("/\\") != std::string::npos)
              fail(at, "must be a non-empty name without / or \\, not . or .. (got " +
                           in_quotes(name) + ")");
            s.name = name;
          }};
}

std::vector<Field> make_fields() {
  const Limits unit_interval = Limits().ge(0).le(1);
  const Limits restitution = Limits().gt(0).le(1);
  const Limits pixels = Limits().ge(16).le(8192).even();
  return {
      scene_name(),
      real(KEY(run, duration), Limits("s").gt(0)),
      real(KEY(run, dt), Limits("s").ge(0)),
      real(KEY(run, dt_fraction), Limits().gt(0).le(0.5)),
      seed(KEY(run, seed)),
      real(KEY(run, output_interval), Limits("s").gt(0)),
      real(KEY(run, gravity), Limits("m/s^2").ge(0)),
      boolean(KEY(run, stop_when_settled)),
      real(KEY(run, settle_window), Limits("s").gt(0)),
      real(KEY(run, skin), Limits("D_mean").gt(0).le(5)),
      integer(KEY(run, dilute_steps), Limits().ge(0).le(1000000)),
      boolean(KEY(run, calibrate_damping)),
      word(KEY(run, preset), {"draft", "standard", "reference"}),
      real(KEY(domain, width), Limits("D_mean").ge(4)),
      real(KEY(domain, height), Limits("D_mean").ge(4)),
      integer(KEY(grains, count), Limits().ge(0).le(10000000)),
      real(KEY(grains, d_mean), Limits("m").gt(0).le(0.1)),
      real(KEY(grains, d_sigma), Limits().ge(0).le(0.5)),
      real(KEY(grains, density), Limits("kg/m^3").gt(0)),
      choice(KEY(grains, floor), Choices<Floor>{{"rough", Floor::kRough}, {"flat", Floor::kFlat}}),
      seed(KEY(grains, bed_seed)),
      integer(KEY(trigger, count), Limits().ge(0).le(1000000)),
      real(KEY(trigger, height_min), Limits("D_mean").ge(0)),
      real(KEY(trigger, height_max), Limits("D_mean").ge(0)),
      choice(KEY(trigger, start),
             Choices<TriggerStart>{{"rest", TriggerStart::kRest}, {"wind", TriggerStart::kWind}}),
      real(KEY(contact, stiffness), Limits().gt(0)),
      real(KEY(contact, restitution), restitution),
      real(KEY(contact, wall_restitution), restitution),
      choice(KEY(contact, damping),
             Choices<Damping>{{"normal", Damping::kNormal}, {"full", Damping::kFull}}),
      choice(KEY(contact, mass),
             Choices<ContactMass>{{"own", ContactMass::kOwn}, {"reduced", ContactMass::kReduced}}),
      boolean(KEY(wind, enabled)),
      real(KEY(wind, shields), Limits().ge(0).le(kMaxShields)),
      boolean(KEY(wind, feedback)),
      choice(KEY(wind, drag),
             Choices<DragLaw>{
                 {"cheng", DragLaw::kCheng}, {"durst", DragLaw::kDurst}, {"none", DragLaw::kNone}}),
      choice(KEY(wind, drag_integrator),
             Choices<DragIntegrator>{{"exponential", DragIntegrator::kExponential},
                                     {"explicit", DragIntegrator::kExplicit}}),
      choice(KEY(wind, drag_precision), Choices<DragPrecision>{{"double", DragPrecision::kDouble},
                                                               {"single", DragPrecision::kSingle}}),
      real(KEY(wind, lift), Limits().ge(0)),
      boolean(KEY(wind, exposure)),
      real(KEY(wind, relaxation), Limits("s").gt(0)),
      integer(KEY(wind, update_interval), Limits().ge(1)),
      real(KEY(wind, grid), Limits("D_mean").gt(0)),
      real(KEY(wind, kappa), Limits().gt(0)),
      real(KEY(wind, roughness), Limits("D_mean").gt(0)),
      real(KEY(fluid, density), Limits("kg/m^3").gt(0)),
      real(KEY(fluid, viscosity), Limits("kg/(m s)").gt(0)),
      real(KEY(perturbation, probability), unit_interval),
      real(KEY(perturbation, interval), Limits("s").gt(0)),
      real(KEY(perturbation, lift_height), Limits("D_mean").gt(0)),
      real(KEY(measure, start), Limits("s")),
      real(KEY(measure, profile_interval), Limits("s").gt(0)),
      real(KEY(measure, profile_bin), Limits("D_mean").gt(0)),
      integer(KEY(measure, blocks), Limits().ge(2)),
      real(KEY(measure, stop_flux), Limits().ge(0)),
      boolean(KEY(output, grains)),
      boolean(KEY(render, enabled)),
      // A frame a microsecond at most: more frames than steps say nothing new.
      real(KEY(render, fps), Limits("frames/s").gt(0).le(1e6)),
      real(KEY(render, playback_fps), Limits("frames/s").gt(0).le(1000)),
      real(KEY(render, trails), Limits("s").ge(0).le(1)),
      text(KEY(render, title)),
      integer(KEY(render, width), pixels),
      integer(KEY(render, height), pixels),
      word(KEY(render, color_by), kColorByNames),
      words(KEY(render, overlays), kOverlayNames),
      text(KEY(render, movie)),
      real(KEY(render, color_min)),
      real(KEY(render, color_max)),
      real(KEY(render, t_start), Limits("s").ge(0)),
      real(KEY(render, t_end), Limits("s")),
      real(KEY(render, view_x), Limits("D_mean")),
      real(KEY(render, view_y), Limits("D_mean")),
      real(KEY(render, view_width), Limits("D_mean")),
      real(KEY(render, view_height), Limits("D_mean")),
  };
}
#undef KEY

const std::vector<Field>& fields() {
  static const std::vector<Field> kFields = make_fields();
  return kFields;
}

const Field* find_field(const std::string& key) {
  for (const Field& f : fields())
    if (f.key == key) return &f;
  return nullptr;
}

std::string table_of(const std::string& key) {
  return key.substr(0, key.find('.'));
}
std::string leaf_of(const std::string& key) {
  return key.substr(key.rfind('.') + 1);
}

const std::vector<std::string> kGrainKeys = {"x", "y", "vx", "vy", "d", "fixed"};
const std::vector<std::string> kEventKeys = {"t",       "perturb", "probability",
                                             "shields", "t_end",   "caption"};

// The tables of the fields, in order, then the arrays of tables.
std::vector<std::string> table_names() {
  std::vector<std::string> names;
  for (const Field& f : fields()) {
    const std::string t = table_of(f.key);
    if (std::find(names.begin(), names.end(), t) == names.end()) names.push_back(t);
  }
  names.push_back("grain");
  names.push_back("event");
  return names;
}

bool is_table_name(const std::string& name) {
  const auto names = table_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

std::vector<std::string> keys_of(const std::string& table) {
  std::vector<std::string> keys;
  for (const Field& f : fields())
    if (table_of(f.key) == table) keys.push_back(leaf_of(f.key));
  return keys;
}

// ---------------------------------------------------------------------------------------------
// Suggestions for unknown keys.

std::size_t levenshtein(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

// "unknown key (did you mean X?)" when a candidate is close, else "unknown key (LISTING)".
// Close means at most 3 edits, and fewer than half the name for short names ("foo" is not "fps").
std::string unknown(const std::string& what, const std::string& key,
                    const std::vector<std::string>& candidates, const std::string& listing) {
  const std::size_t limit =
      std::min<std::size_t>(3, std::max<std::size_t>(1, leaf_of(key).size() / 2));
  const std::string* best = nullptr;
  std::size_t best_distance = limit + 1;
  for (const auto& c : candidates) {
    const std::size_t d = levenshtein(key, c);
    if (d < best_distance) {
      best = &c;
      best_distance = d;
    }
  }
  if (best) return "unknown " + what + " (did you mean " + *best + "?)";
  return "unknown " + what + " (" + listing + ")";
}

std::vector<std::string> all_keys() {
  std::vector<std::string> keys;
  for (const Field& f : fields()) keys.push_back(f.key);
  return keys;
}

std::string unknown_key(const std::string& key) {
  const std::string table = table_of(key);
  // Keys of the same table first, so a tie goes to the table the user wrote.
  std::vector<std::string> candidates;
  for (const auto& k : keys_of(table)) candidates.push_back(table + "." + k);
  for (const auto& k : all_keys())
    if (table_of(k) != table) candidates.push_back(k);
  return unknown("key", key, candidates, "[" + table + "] keys: " + join(keys_of(table)));
}

std::string tables_listing() {
  std::string out = "tables: ";
  for (const auto& t : table_names())
    out += (t == "scene" ? "[" : ", [") + (t == "grain" || t == "event" ? "[" + t + "]" : t) + "]";
  return out;
}

// A top-level name that is no table: maybe a misspelt table, maybe a key outside its table.
std::string unknown_top(const std::string& name, bool is_table) {
  if (is_table) return unknown("table", name, table_names(), tables_listing());
  std::vector<std::string> candidates;
  for (const auto& k : all_keys())
    if (leaf_of(k) == name) candidates.push_back(k);
  if (!candidates.empty())
    return "unknown key (keys go in a table: did you mean " + candidates.front() + "?)";
  return unknown("key", name, all_keys(), "keys go in a table; " + tables_listing());
}

std::string unknown_entry_key(const std::string& key, const std::string& prefix,
                              const std::vector<std::string>& names) {
  std::vector<std::string> candidates;
  for (const auto& n : names) candidates.push_back(prefix + "." + n);
  return unknown("key", key, candidates, "keys: " + join(names));
}

// ---------------------------------------------------------------------------------------------
// Reading the file.

void record(Scene& s, const std::string& key, const toml::node& node) {
  s.key_lines[key] = std::max(1, static_cast<int>(node.source().begin.line));
}

void read_table(Scene& s, const std::string& table, const toml::node& node) {
  const auto* tbl = node.as_table();
  if (!tbl) fail(s.where(table), "expected a table [" + table + "] (got " + type_name(node) + ")");
  for (auto&& [k, value] : *tbl) {
    const std::string key = table + "." + std::string(k.str());
    record(s, key, value);
    const Field* field = find_field(key);
    if (!field) fail(s.where(key), unknown_key(key));
    field->apply(s, value, s.where(key));
  }
}

// The entries of an array of tables ([[grain]], [[event]]), each recorded as "name[i]".
template <class ReadEntry>
void read_entries(Scene& s, const std::string& name, const toml::node& node, ReadEntry read_entry) {
  const auto* list = node.as_array();
  if (!list || !list->is_array_of_tables())
    fail(s.where(name), "expected [[" + name + "]] tables (got " + type_name(node) + ")");
  for (std::size_t i = 0; i < list->size(); ++i) {
    const std::string prefix = name + "[" + std::to_string(i) + "]";
    record(s, prefix, *list->get(i));
    read_entry(*list->get(i)->as_table(), prefix);
  }
}

// Calls on_key(name, value, at) for each key of an entry, after recording its line.
template <class OnKey>
void for_each_key(Scene& s, const toml::table& entry, const std::string& prefix, OnKey on_key) {
  for (auto&& [k, value] : entry) {
    const std::string key = prefix + "." + std::string(k.str());
    record(s, key, value);
    on_key(std::string(k.str()), value, s.where(key));
  }
}

// One [[grain]]; its position is checked against the domain once the scene is resolved.
GrainSpec read_grain(Scene& s, const toml::table& entry, const std::string& prefix) {
  GrainSpec g;
  for_each_key(s, entry, prefix,
               [&](const std::string& name, const toml::node& v, const std::string& at) {
                 if (name == "x")
                   g.x = read_real(v, at);
                 else if (name == "y")
                   g.y = read_real(v, at);
                 else if (name == "vx")
                   g.vx = read_real(v, at);
                 else if (name == "vy")
                   g.vy = read_real(v, at);
                 else if (name == "d")
                   g.d = read_real(v, at, Limits("m").ge(0));
                 else if (name == "fixed")
                   g.fixed = read_bool(v, at);
                 else
                   fail(at, unknown_entry_key(prefix + "." + name, prefix, kGrainKeys));
               });
  if (!entry.contains("x") || !entry.contains("y"))
    fail(s.where(prefix), "needs x and y (m, the centre of the grain)");
  return g;
}

// The checks of an [[event]] that involve several of its keys.
void check_event(const Scene& s, const toml::table& entry, const Event& e,
                 const std::string& prefix) {
  const bool perturb = entry.contains("perturb"), shields = entry.contains("shields"),
             caption = entry.contains("caption");
  if (!entry.contains("t")) fail(s.where(prefix), "needs a time t (s)");
  if (int{perturb} + int{shields} + int{caption} != 1)
    fail(s.where(prefix), "give exactly one of perturb = true, shields = X or caption = \"...\"");
  if (entry.contains("probability") && !perturb)
    fail(s.where(prefix + ".probability"), "only applies to a perturb event");
  if (entry.contains("t_end") && perturb)
    fail(s.where(prefix + ".t_end"),
         "only applies to a shields event (the end of a ramp) or a caption event (when it goes)");
  if (entry.contains("t_end"))
    Limits("s").gt(e.t, prefix + ".t").check(e.t_end, s.where(prefix + ".t_end"));
}

Event read_event(Scene& s, const toml::table& entry, const std::string& prefix) {
  Event e;
  for_each_key(s, entry, prefix,
               [&](const std::string& name, const toml::node& v, const std::string& at) {
                 if (name == "t") {
                   e.t = read_real(v, at, Limits("s").ge(0));
                 } else if (name == "perturb") {
                   if (!read_bool(v, at))
                     fail(at, "must be true (leave it out for a shields or caption event)");
                   e.kind = EventKind::kPerturb;
                 } else if (name == "probability") {
                   e.probability = read_real(v, at, Limits().ge(0).le(1));
                 } else if (name == "shields") {
                   e.shields = read_real(v, at, Limits().ge(0).le(kMaxShields));
                   e.kind = EventKind::kShields;
                 } else if (name == "caption") {
                   e.caption = read_string(v, at);  // "" is allowed: it clears the caption
                   e.kind = EventKind::kCaption;
                 } else if (name == "t_end") {
                   e.t_end = read_real(v, at, Limits("s"));
                 } else {
                   fail(at, unknown_entry_key(prefix + "." + name, prefix, kEventKeys));
                 }
               });
  check_event(s, entry, e, prefix);
  return e;  // kept in file order, so event[i] in messages is the i-th [[event]] of the file
}

void read_root(Scene& s, const toml::table& root) {
  for (auto&& [k, node] : root) {
    const std::string name(k.str());
    record(s, name, node);
    if (name == "grain") {
      read_entries(s, name, node, [&](const toml::table& entry, const std::string& prefix) {
        s.grains.explicit_grains.push_back(read_grain(s, entry, prefix));
      });
    } else if (name == "event") {
      read_entries(s, name, node, [&](const toml::table& entry, const std::string& prefix) {
        s.events.push_back(read_event(s, entry, prefix));
      });
    } else if (is_table_name(name)) {
      read_table(s, name, node);
    } else {
      fail(s.where(name), unknown_top(name, node.is_table()));
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Overrides.

std::string trim(const std::string& s) {
  const auto first = s.find_first_not_of(" \t");
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(" \t") - first + 1);
}

// A bare word (flat, my_run) is not TOML; it is taken as a string. Text that starts like a TOML
// string, array or table but does not parse is an error instead.
bool is_bare_word(const std::string& text) {
  return text.find_first_of("\n\r") == std::string::npos &&
         std::string("\"'[{").find(text.front()) == std::string::npos;
}

// The value of "key=value" as a table {v = value}, which keeps the node alive.
toml::table parse_value(const std::string& text, const std::string& at) {
  try {
    toml::table t = toml::parse(std::string_view("v = " + text), std::string_view("--set"));
    if (t.size() != 1 || !t.contains("v")) fail(at, "expected a single value (got " + text + ")");
    return t;
  } catch (const toml::parse_error& e) {
    if (!is_bare_word(text))
      fail(at, "invalid value " + text + " (" + std::string(e.description()) + ")");
  }
  toml::table t;
  t.insert("v", text);
  return t;
}

void apply_override(Scene& s, const std::string& arg) {
  const auto eq = arg.find('=');
  const std::string key = trim(arg.substr(0, eq));
  if (eq == std::string::npos || key.empty())
    fail("--set " + arg, "expected KEY=VALUE (e.g. wind.shields=0.05)");
  const std::string at = "--set " + key;
  const std::string head = key.substr(0, key.find_first_of(".["));
  if (head == "grain" || head == "event")
    fail(at, "[[" + head + "]] entries cannot be set with --set (write them in the scene file)");
  const Field* field = find_field(key);
  if (!field)
    fail(at, key.find('.') == std::string::npos ? unknown_top(key, false) : unknown_key(key));
  const std::string text = trim(arg.substr(eq + 1));
  if (text.empty()) fail(at, "missing value (expected KEY=VALUE)");
  const toml::table holder = parse_value(text, at);
  s.key_lines[key] = 0;  // where() now says "--set KEY" for this key
  field->apply(s, *holder.get("v"), s.where(key));
}

// ---------------------------------------------------------------------------------------------
// Checks that need the whole scene, after the file and the overrides.

bool given(const Scene& s, const std::string& key) {
  return s.key_lines.count(key) > 0;
}

// [wind] and [render] are switched on by their presence (in the file or any --set), unless an
// explicit enabled = ... says otherwise.
void resolve_presence(Scene& s, const std::string& table, bool& enabled) {
  const bool present = std::any_of(s.key_lines.begin(), s.key_lines.end(), [&](const auto& kv) {
    return kv.first == table || kv.first.rfind(table + ".", 0) == 0;
  });
  if (present && !given(s, table + ".enabled")) enabled = true;
}

void check_trigger_heights(const Scene& s) {
  const TriggerSection& t = s.trigger;
  if (t.height_min <= t.height_max) return;
  if (given(s, "trigger.height_min") && !given(s, "trigger.height_max"))
    Limits("D_mean")
        .le(t.height_max, "trigger.height_max")
        .check(t.height_min, s.where("trigger.height_min"));
  Limits("D_mean")
      .ge(t.height_min, "trigger.height_min")
      .check(t.height_max, s.where("trigger.height_max"));
}

// The force on an exposed cap is the drag law's (and the lift's, c_l C_d): the option needs the
// wind and a drag law, like lift. Checked here so that every command refuses it alike.
void check_exposure(const Scene& s) {
  if (!s.wind.exposure) return;
  if (!s.wind.enabled)
    fail(s.where("wind.exposure"), "needs the wind (a [wind] table; wind.enabled = false here)");
  if (s.wind.drag == DragLaw::kNone)
    fail(s.where("wind.exposure"),
         "the force on an exposed cap is the drag law's and needs one (wind.drag = cheng or "
         "durst)");
}

void check_render_window(const Scene& s) {
  const RenderSection& r = s.render;
  if (r.t_end >= 0 && r.t_end <= r.t_start)
    fail(s.where("render.t_end"), "must be > render.t_start = " + fmt_bound(r.t_start) +
                                      " s, or < 0 for the end of the run (got " + fmt(r.t_end) +
                                      ")");
}

void check_render_movie(const Scene& s) {
  // The movie goes into the output folder, like every output: a path would put it elsewhere.
  const std::string& movie = s.render.movie;
  if (movie.find_first_of("/\\") != std::string::npos || movie == "." || movie == "..")
    fail(s.where("render.movie"),
         "must be a file name in the output folder, without / or \\ (got '" + movie + "')");
  if (!movie.empty() && !movie_format_supported(movie))
    fail(s.where("render.movie"),
         "unsupported extension in '" + s.render.movie + "' (.mp4, .mkv, .mov or .gif)");
}

void check_explicit_grains(const Scene& s) {
  const double width = s.domain.width * s.grains.d_mean;
  const double height = s.domain.height * s.grains.d_mean;
  const Limits in_x = Limits("m").ge(0).lt(width, "domain.width * grains.d_mean");
  const Limits in_y = Limits("m").gt(0).lt(height, "domain.height * grains.d_mean");
  for (std::size_t i = 0; i < s.grains.explicit_grains.size(); ++i) {
    const std::string prefix = "grain[" + std::to_string(i) + "]";
    in_x.check(s.grains.explicit_grains[i].x, s.where(prefix + ".x"));
    in_y.check(s.grains.explicit_grains[i].y, s.where(prefix + ".y"));
  }
}

// The numerical presets (docs/accuracy.md has the study behind them). "standard" is the defaults
// of scene.h; a preset fills only the knobs that neither the scene nor a --set gives.
struct Preset {
  const char* name;
  double dt_fraction;   // run.dt_fraction
  int update_interval;  // wind.update_interval
  double grid;          // wind.grid, D_mean
  bool calibrate;       // run.calibrate_damping
};
constexpr Preset kPresets[] = {
    {"draft", 1.0 / 10, 10, 0.25, true},
    {"standard", 1.0 / 20, 10, 0.25, false},
    {"reference", 1.0 / 50, 1, 0.125, false},
};

void apply_preset(Scene& s) {
  for (const Preset& p : kPresets) {
    if (s.run.preset != p.name) continue;
    if (!given(s, "run.dt_fraction")) s.run.dt_fraction = p.dt_fraction;
    if (!given(s, "wind.update_interval")) s.wind.update_interval = p.update_interval;
    if (!given(s, "wind.grid")) s.wind.grid = p.grid;
    if (!given(s, "run.calibrate_damping")) s.run.calibrate_damping = p.calibrate;
  }
}

void resolve(Scene& s) {
  apply_preset(s);
  resolve_presence(s, "wind", s.wind.enabled);
  resolve_presence(s, "render", s.render.enabled);
  check_trigger_heights(s);
  check_exposure(s);
  check_render_window(s);
  check_render_movie(s);
  check_explicit_grains(s);
}

// A file cut short at a line end is a valid, shorter scene: the tables after the cut take their
// defaults, and nothing in the text can tell (TOML has no end marker). A cut inside a header, a
// string or an array does not parse. What is left is a cut inside a line that still parses, a
// number cut short (shields = 0.0 from 0.05) among them: the last line then has no newline, as a
// text file's last line has. Said as a warning, not refused: some editors save a last line
// without one.
std::string cut_short_warning(const std::string& text, const std::string& path) {
  if (text.empty())
    return path +
           " is empty: every key takes its default (if the file was cut short, its "
           "tables are lost)";
  if (text.back() == '\n') return "";
  const auto start = text.find_last_of('\n');
  const std::string last = start == std::string::npos ? text : text.substr(start + 1);
  const long line = std::count(text.begin(), text.end(), '\n') + 1;
  return path + ":" + std::to_string(line) + ": the last line ('" + last +
         "') does not end with a newline: if the file was cut short, its last value may be cut "
         "too and the tables after it lost; end the file with a newline when it is whole";
}

}  // namespace

Scene parse_scene(const std::string& toml_text, const std::string& path,
                  const std::vector<std::string>& overrides) {
  Scene s;
  s.source = path;
  s.name = std::filesystem::path(path).stem().string();
  toml::table root;
  try {
    root = toml::parse(std::string_view(toml_text), std::string_view(path));
  } catch (const toml::parse_error& e) {
    const auto& at = e.source().begin;
    throw SceneError{path + ":" + std::to_string(at.line) + ":" + std::to_string(at.column) +
                     ": invalid TOML: " + std::string(e.description())};
  }
  read_root(s, root);
  for (const auto& arg : overrides) apply_override(s, arg);
  resolve(s);
  if (std::string cut = cut_short_warning(toml_text, path); !cut.empty())
    s.warnings.push_back(std::move(cut));
  return s;
}

int mobile_grain_count(const Scene& scene) {
  const auto& grains = scene.grains.explicit_grains;
  const auto fixed =
      std::count_if(grains.begin(), grains.end(), [](const GrainSpec& g) { return g.fixed; });
  return scene.grains.count + static_cast<int>(grains.size() - fixed) + scene.trigger.count;
}

std::string caption_at(const Scene& scene, double t) {
  std::vector<const Event*> captions;
  for (const Event& e : scene.events)
    if (e.kind == EventKind::kCaption) captions.push_back(&e);
  // By start time; captions at the same time keep file order, so the later one wins.
  std::stable_sort(captions.begin(), captions.end(),
                   [](const Event* a, const Event* b) { return a->t < b->t; });
  std::string shown;
  for (std::size_t i = 0; i < captions.size(); ++i) {
    const Event& e = *captions[i];
    if (e.t > t) break;
    double end = std::numeric_limits<double>::infinity();
    if (e.t_end > e.t)
      end = e.t_end;
    else if (i + 1 < captions.size())
      end = captions[i + 1]->t;
    if (t < end) shown = e.caption;  // a later start overrides an earlier one still showing
  }
  return shown;
}

bool movie_format_supported(const std::string& file) {
  std::string ext = std::filesystem::path(file).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".mp4" || ext == ".mkv" || ext == ".mov" || ext == ".gif";
}

Scene load_scene(const std::string& path, const std::vector<std::string>& overrides) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw SceneError{path + ": no such scene file"};
  if (std::filesystem::is_directory(path, ec))
    throw SceneError{path + ": is a folder, not a scene file"};
  // A device (/dev/zero) or a huge file would be read to its end before any check.
  constexpr std::uintmax_t kMaxBytes = 1 << 20;
  if (!std::filesystem::is_regular_file(path, ec))
    throw SceneError{path + ": not a regular file (a scene is a TOML text file)"};
  if (const std::uintmax_t bytes = std::filesystem::file_size(path, ec); !ec && bytes > kMaxBytes)
    throw SceneError{path + ": " + std::to_string(bytes) + " bytes; a scene file is at most " +
                     std::to_string(kMaxBytes) + " (1 MiB)"};
  std::ifstream in(path, std::ios::binary);
  if (!in.is_open()) throw SceneError{path + ": cannot open the scene file"};
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scene(text.str(), path, overrides);
}

}  // namespace saltation
