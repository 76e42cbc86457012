// Seeded fuzz tests of what the program reads, through the program:
// - scenes: the shipped scenes, each mutated a few times over (a line deleted or duplicated, a
//   character replaced, a number replaced by an edge value), run for 2 ms;
// - trajectories: a recorded trajectory mutated with its checksums made to match again (header
//   keys of the wrong type, missing or nested junk, edge values in the frames' numbers, counts
//   that disagree with the payload, frames dropped, doubled or reordered) or left broken (bytes
//   flipped, inserted or deleted, the file cut, a length made huge), then rendered or exported;
// - the command line of `saltation run` on a small scene, its options mutated (edge numbers,
//   huge integers, empty strings, missing values, unknown flags).
// Whatever the input, the program must end with 0 (ran), 2 (bad input) or 3 (numerical
// failure), never crash, hang or throw past main; on 2 it must leave no output folder; and it
// must write nothing but the output folder (and the bed cache). SALTATION_FUZZ_CASES and
// SALTATION_FUZZ_SEED replace the number of cases and the seed of each (a longer run by hand);
// CI runs the defaults.
#include <gtest/gtest.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <set>
#include <string>
#include <vector>

#include "app/cli_harness.h"
#include "core/provenance.h"

namespace fs = std::filesystem;

namespace {

namespace cli = ::saltation::testing::cli;

// ---- The harness of both fuzz tests ----------------------------------------------------------

/// A fuzz test's number of cases and seed: its defaults, or SALTATION_FUZZ_CASES and
/// SALTATION_FUZZ_SEED when they are set (a value that is not a whole number fails the test).
struct Settings {
  int cases;
  std::uint64_t seed;
};

Settings settings(int cases, std::uint64_t seed) {
  auto read = [](const char* name, std::uint64_t least, std::uint64_t most, std::uint64_t& value) {
    const char* text = std::getenv(name);
    if (!text || !*text) return;
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(text, &end, 10);
    if (*end != '\0' || errno == ERANGE || text[0] == '-' || v < least || v > most) {
      ADD_FAILURE() << name << "=" << text << ": not a whole number from " << least << " to "
                    << most << " (the default is " << value << ")";
      return;
    }
    value = v;
  };
  std::uint64_t n = static_cast<std::uint64_t>(cases);
  read("SALTATION_FUZZ_CASES", 1, 1000000, n);
  read("SALTATION_FUZZ_SEED", 0, std::numeric_limits<std::uint64_t>::max(), seed);
  return {static_cast<int>(n), seed};
}

/// What the cases ended with.
struct Tally {
  int ran = 0, refused = 0, numerical = 0, other = 0;
  void print(const char* what, const Settings& s, double seconds) const {
    std::printf(
        "fuzz: %d %s in %.1f s (seed %llu): %d ran, %d refused (exit 2), %d numerical failures, "
        "%d other\n",
        s.cases, what, seconds, static_cast<unsigned long long>(s.seed), ran, refused, numerical,
        other);
  }
};

std::set<std::string> entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

/// The checks of every case, run with `root` as the working folder and `out` as the output
/// folder: a known exit status; bad input named (`input`, the file read, or a --set; "" for the
/// command line, which names no file) and leaving no output folder; nothing written in root but the
/// output folder (`keep` are the inputs). Clears root for the next case.
void check_case(const cli::Result& r, const fs::path& root, const std::string& input,
                const std::set<std::string>& keep, Tally& tally) {
  const bool known = r.status == 0 || r.status == 2 || r.status == 3;
  ++(r.status == 0   ? tally.ran
     : r.status == 2 ? tally.refused
     : r.status == 3 ? tally.numerical
                     : tally.other);
  // A run that hangs is killed (timeout's 137); a signal ends it with 128 + the signal.
  EXPECT_TRUE(known) << "exit status " << r.status;
  if (r.status == 2) {
    EXPECT_FALSE(fs::exists(root / "out")) << "bad input left an output folder";
    // The value refused came from the file or from the case's own --set (run.duration).
    if (!input.empty())
      EXPECT_TRUE(r.output.find(input) != std::string::npos ||
                  r.output.find("--set ") != std::string::npos)
          << "the message names neither " << input << " nor a --set";
  }
  std::set<std::string> left = entries(root);
  for (const std::string& name : keep) left.erase(name);
  left.erase("out");
  EXPECT_TRUE(left.empty()) << "written outside the output folder: " << *left.begin();
  for (const std::string& name : left) fs::remove_all(root / name);
  fs::remove_all(root / "out");
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// ---- Scenes ----------------------------------------------------------------------------------

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::string line;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(line);
      line.clear();
    } else {
      line += c;
    }
  }
  if (!line.empty()) lines.push_back(line);
  return lines;
}

std::string text_of(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

// Values at the edges of what a number can be (and one integer past 64 bits).
const char* const kEdgeValues[] = {"0",
                                   "-1",
                                   "1e308",
                                   "1e-308",
                                   "nan",
                                   "inf",
                                   "-inf",
                                   "9223372036854775807",
                                   "99999999999999999999"};

// One mutation of the scene's lines; returns what it did, for the failure message.
std::string mutate(std::vector<std::string>& lines, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  if (lines.empty()) lines.push_back("");
  const std::size_t i = pick(lines.size());
  switch (pick(4)) {
    case 0: {
      const std::string what = "deleted line " + std::to_string(i + 1) + ": " + lines[i];
      lines.erase(lines.begin() + static_cast<long>(i));
      return what;
    }
    case 1:
      lines.insert(lines.begin() + static_cast<long>(i), lines[i]);
      return "duplicated line " + std::to_string(i + 1) + ": " + lines[i];
    case 2: {
      std::string& l = lines[i];
      const char c = static_cast<char>(32 + pick(95));  // printable ASCII
      if (l.empty()) {
        l = std::string(1, c);
      } else {
        l[pick(l.size())] = c;
      }
      return "changed a character of line " + std::to_string(i + 1) + " to " + l;
    }
    default: {
      // A number on a key's line (after the '='), replaced by an edge value.
      std::vector<std::size_t> candidates;
      static const std::regex number(R"(=\s*[-+]?[0-9][0-9.eE+-]*)");
      for (std::size_t k = 0; k < lines.size(); ++k)
        if (std::regex_search(lines[k], number)) candidates.push_back(k);
      if (candidates.empty()) return "nothing (no number)";
      const std::size_t k = candidates[pick(candidates.size())];
      const std::string value = kEdgeValues[pick(std::size(kEdgeValues))];
      lines[k] = std::regex_replace(lines[k], number, "= " + value,
                                    std::regex_constants::format_first_only);
      return "line " + std::to_string(k + 1) + " became " + lines[k];
    }
  }
}

TEST(Fuzz, MutatedScenesEndWithZeroTwoOrThreeAndWriteOnlyTheirOutputFolder) {
  // 400 cases of one or two mutations: 16 to 23 s on the shared two-core machine (three in four
  // are refused at load; a run settles its bed once per scene and bed parameters, then reuses it
  // from the cache). When written: 94 ran, 302 refused, 4 numerical failures (wind.shields =
  // 1e308, run.gravity = 9.2e18, an explicit grain at 1e308 m/s, a bed of dust on a spring too
  // soft to hold it). Since Shields numbers are bounded and a run must hold a step (issue 15):
  // 80 ran, 318 refused, 2 numerical failures (explicit grains at 1e308 m/s); the cases of
  // test_hard_dust.toml (dt = 10 ms) are refused as shorter than a step, which they ran before
  // without taking one.
  const Settings fuzz = settings(400, 20110901);
  std::vector<std::string> scenes;
  for (const auto& e : fs::directory_iterator(cli::source("assets/scenes")))
    if (e.path().extension() == ".toml") scenes.push_back(e.path().string());
  std::sort(scenes.begin(), scenes.end());
  ASSERT_FALSE(scenes.empty());
  const fs::path root = cli::temp("fuzz", "root");
  fs::remove_all(root);
  fs::create_directories(root / "cache");
  std::mt19937_64 rng(fuzz.seed);
  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  for (int n = 0; n < fuzz.cases; ++n) {
    const std::string& base = scenes[static_cast<std::size_t>(n) % scenes.size()];
    std::vector<std::string> lines = lines_of(cli::read_text(base));
    std::string what;
    const int mutations = 1 + static_cast<int>(rng() % 2);
    for (int m = 0; m < mutations; ++m) what += "\n  " + mutate(lines, rng);
    std::ofstream(root / "scene.toml") << text_of(lines);
    // The working folder is root, so an output that escapes the output folder shows up there.
    // A run that hangs is killed rather than stalling the suite.
    const cli::Result r = cli::run(
        "run scene.toml --set run.duration=0.002 --no-render -q --bed-cache cache --out out",
        "cd " + root.string() + " && timeout -s KILL 60 ");
    SCOPED_TRACE("case " + std::to_string(n) + " from " + fs::path(base).filename().string() + ":" +
                 what + "\noutput:\n" + r.output);
    // A numerical failure can be right (the scene asks for it) but deserves a look: say which.
    if (r.status == 3)
      std::printf("fuzz case %d (%s):%s\n  -> %s", n, fs::path(base).filename().c_str(),
                  what.c_str(), r.output.c_str());
    check_case(r, root, "scene.toml", {"scene.toml", "cache"}, tally);
  }
  tally.print("scene cases", fuzz, seconds_since(start));
  EXPECT_GT(tally.ran, 0) << "some mutations must leave a scene that runs";
  EXPECT_GT(tally.refused, 0) << "some mutations must be refused";
  fs::remove_all(root);
}

// ---- Trajectories ----------------------------------------------------------------------------

using json = nlohmann::json;

// The file as trajectory.h lays it out: the header, and the frames' payloads. seal() writes it
// with every checksum and length matching, so that a mutation of the content gets past them to
// the code that uses it.
struct Trajectory {
  std::uint32_t version = 2;
  std::string header;                 // the JSON text
  std::vector<std::string> payloads;  // each frame's payload
};

template <class T>
void put(std::string& b, T v) {
  b.append(reinterpret_cast<const char*>(&v), sizeof v);
}

template <class T>
T get(const std::string& b, std::size_t at) {
  T v{};
  std::memcpy(&v, b.data() + at, sizeof v);
  return v;
}

std::string seal(const Trajectory& t) {
  std::string b = "SALTTRJ1";
  put<std::uint32_t>(b, t.version);
  put<std::uint32_t>(b, static_cast<std::uint32_t>(t.header.size()));
  b += t.header;
  put<std::uint64_t>(b, saltation::fingerprint(b));
  for (const std::string& p : t.payloads) {
    std::string f = "FRAM";
    put<std::uint32_t>(f, static_cast<std::uint32_t>(p.size()));
    put<std::uint32_t>(f, ~static_cast<std::uint32_t>(p.size()));
    f += p;
    put<std::uint64_t>(f, saltation::fingerprint(f));
    b += f;
  }
  return b;
}

/// An intact file (as recorded) read back into its parts.
Trajectory unseal(const std::string& b) {
  Trajectory t;
  t.version = get<std::uint32_t>(b, 8);
  const auto length = get<std::uint32_t>(b, 12);
  t.header = b.substr(16, length);
  for (std::size_t at = 16 + length + 8; at + 12 <= b.size();) {
    const auto size = get<std::uint32_t>(b, at + 4);
    t.payloads.push_back(b.substr(at + 12, size));
    at += 12 + size + 8;
  }
  return t;
}

// A frame's payload: i64 index; f64 t, theta, u_star, q_tilde, h0; u32 n; f32 x, y, vx, vy, d
// [n]; u8 fixed[n]; u32 m; f32 profile_y, wind_u, wind_u_log, concentration, momentum [m].
struct Frame {
  std::int64_t index = 0;
  double scalars[5] = {};  // t, theta, u_star, q_tilde, h0
  std::vector<float> grains[5];
  std::vector<std::uint8_t> fixed;
  std::vector<float> profiles[5];
};

const char* const kScalarNames[] = {"t", "theta", "u_star", "q_tilde", "h0"};
const char* const kGrainNames[] = {"x", "y", "vx", "vy", "d"};
const char* const kProfileNames[] = {"profile_y", "wind_u", "wind_u_log", "concentration",
                                     "momentum"};

/// The payload's fields; none when its counts disagree with its length (a mutation before).
std::optional<Frame> decode(const std::string& p) {
  Frame f;
  std::size_t at = 0;
  auto fits = [&](std::size_t bytes) { return bytes <= p.size() - at; };
  auto take = [&](void* to, std::size_t bytes) {
    std::memcpy(to, p.data() + at, bytes);
    at += bytes;
  };
  if (!fits(52)) return std::nullopt;
  take(&f.index, 8);
  for (double& v : f.scalars) take(&v, 8);
  std::uint32_t n = 0, m = 0;
  take(&n, 4);
  if (!fits(21 * std::size_t{n} + 4)) return std::nullopt;
  for (auto& a : f.grains) {
    a.resize(n);
    take(a.data(), 4 * std::size_t{n});
  }
  f.fixed.resize(n);
  take(f.fixed.data(), n);
  take(&m, 4);
  if (p.size() - at != 20 * std::size_t{m}) return std::nullopt;
  for (auto& a : f.profiles) {
    a.resize(m);
    take(a.data(), 4 * std::size_t{m});
  }
  return f;
}

std::string encode(const Frame& f) {
  std::string p;
  put(p, f.index);
  for (double v : f.scalars) put(p, v);
  put(p, static_cast<std::uint32_t>(f.fixed.size()));
  for (const auto& a : f.grains) p.append(reinterpret_cast<const char*>(a.data()), 4 * a.size());
  p.append(f.fixed.begin(), f.fixed.end());
  put(p, static_cast<std::uint32_t>(f.profiles[0].size()));
  for (const auto& a : f.profiles) p.append(reinterpret_cast<const char*>(a.data()), 4 * a.size());
  return p;
}

const double kEdgeDoubles[] = {std::nan(""),
                               std::numeric_limits<double>::infinity(),
                               -std::numeric_limits<double>::infinity(),
                               0.0,
                               -0.0,
                               -1.0,
                               1e308,
                               -1e308,
                               5e-324,
                               1e-300,
                               1e30};
const float kEdgeFloats[] = {std::nanf(""),
                             std::numeric_limits<float>::infinity(),
                             -std::numeric_limits<float>::infinity(),
                             std::numeric_limits<float>::max(),
                             -std::numeric_limits<float>::max(),
                             1e-45f,
                             0.0f,
                             -1.0f,
                             1e30f,
                             1e10f,
                             -1e10f,
                             1e5f};
const std::int64_t kEdgeIndices[] = {std::numeric_limits<std::int64_t>::min(),
                                     std::numeric_limits<std::int64_t>::max(),
                                     -1,
                                     0,
                                     1000000,
                                     std::int64_t{1} << 40};

/// Values of every JSON type and at the edges of each, for header keys.
std::vector<json> junk_values() {
  return {5,
          -1,
          0,
          16,
          2.5,
          1e308,
          -1e308,
          5e-324,
          std::numeric_limits<std::int64_t>::max(),
          std::numeric_limits<std::int64_t>::min(),
          std::numeric_limits<std::uint64_t>::max(),
          "",
          "x",
          "..",
          "a/b",
          "speed",
          "height",
          "vx",
          "wind",
          "\n[run]\nduration = 1e9",
          "\"quoted\" \\ back",
          "caf\u00e9 \u2070",
          std::string(5000, 'x'),
          true,
          false,
          nullptr,
          json::array(),
          json::array({"wind", "h0", "concentration", "momentum"}),
          json::array({1, "a", nullptr, json::array({json::object()})}),
          json::object(),
          {{"a", {{"b", json::array({1, 2, {{"c", json::object()}}})}}}}};
}

const char* const kJunkKeys[] = {
    "", "a b", "fps\n[run]\nduration", "render.fps", "\"", "caf\u00e9", "=", "[wind]", "fps = 1 #"};

/// A key of the header to change: a top-level one, one of its render table or parameters, or a
/// new one; "" for the whole header.
std::vector<std::string> header_path(const json& header, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  auto key_of = [&](const json& object) -> std::string {
    if (!object.is_object() || object.empty() || pick(6) == 0)
      return kJunkKeys[pick(std::size(kJunkKeys))];
    auto it = object.begin();
    std::advance(it, static_cast<long>(pick(object.size())));
    return it.key();
  };
  auto member = [&](const char* key) {
    return header.is_object() && header.contains(key) ? header[key] : json::object();
  };
  switch (pick(8)) {
    case 0:
      return {};
    case 1:
    case 2:
    case 3:
      return {key_of(header)};
    case 4:
      return {"parameters", key_of(member("parameters"))};
    default:
      return {"render", key_of(member("render"))};
  }
}

/// One mutation that keeps the checksums: of the header or of the frames' content. Returns what
/// it did, for the failure message.
std::string mutate_sealed(Trajectory& t, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  static const std::vector<json> junk = junk_values();
  if (t.payloads.empty() && pick(2) == 0) {
    t.payloads.push_back(std::string());  // an empty frame: its payload is too short
    return "an empty frame";
  }
  // Without frames, only the header and the version can change.
  const std::size_t k = t.payloads.empty() ? 0 : pick(t.payloads.size());
  const std::string in_frame = " in frame " + std::to_string(k);
  switch (pick(t.payloads.empty() ? 5 : 14)) {
    case 0:
    case 1: {  // a header key set to a junk value
      json h = json::parse(t.header, nullptr, /*allow_exceptions=*/false);
      if (h.is_discarded()) return "nothing (the header is no JSON)";
      const std::vector<std::string> path = header_path(h, rng);
      const json& v = junk[pick(junk.size())];
      json* at = &h;
      for (const std::string& key : path) {
        if (!at->is_object()) *at = json::object();
        at = &(*at)[key];
      }
      *at = v;
      t.header = h.dump();
      std::string name;
      for (const std::string& key : path) name += (name.empty() ? "" : ".") + key;
      return "header " + (path.empty() ? "(whole)" : name) + " = " + v.dump().substr(0, 80);
    }
    case 2: {  // a header key removed
      json h = json::parse(t.header, nullptr, /*allow_exceptions=*/false);
      if (h.is_discarded()) return "nothing (the header is no JSON)";
      const std::vector<std::string> path = header_path(h, rng);
      if (path.empty()) return "nothing (the whole header kept)";
      json* at = &h;
      for (std::size_t i = 0; i + 1 < path.size(); ++i)
        if (at->is_object() && at->contains(path[i])) at = &(*at)[path[i]];
      if (at->is_object()) at->erase(path.back());
      t.header = h.dump();
      return "header without " + path.back();
    }
    case 3: {  // the header's text damaged (no longer JSON, mostly)
      std::string& text = t.header;
      const std::size_t i = text.empty() ? 0 : pick(text.size());
      switch (pick(3)) {
        case 0:
          text.resize(i);
          return "header text cut at " + std::to_string(i);
        case 1:
          if (!text.empty()) text[i] = static_cast<char>(rng());
          return "header text byte " + std::to_string(i) + " changed";
        default:
          text.insert(i, pick(2) ? "{\"a\":" : "\xff\xfe");
          return "header text with junk at " + std::to_string(i);
      }
    }
    case 4:
      t.version = pick(2) ? static_cast<std::uint32_t>(rng()) : static_cast<std::uint32_t>(pick(4));
      return "format version " + std::to_string(t.version);
    case 5: {  // a frame's time, theta, u*, q~ or h0 at an edge
      std::optional<Frame> d = decode(t.payloads[k]);
      if (!d) return "nothing (frame " + std::to_string(k) + " no longer decodes)";
      Frame& f = *d;
      const std::size_t i = pick(5);
      f.scalars[i] = kEdgeDoubles[pick(std::size(kEdgeDoubles))];
      t.payloads[k] = encode(f);
      return std::string(kScalarNames[i]) + " = " + std::to_string(f.scalars[i]) + in_frame;
    }
    case 6: {
      std::optional<Frame> d = decode(t.payloads[k]);
      if (!d) return "nothing (frame " + std::to_string(k) + " no longer decodes)";
      Frame& f = *d;
      f.index = kEdgeIndices[pick(std::size(kEdgeIndices))];
      t.payloads[k] = encode(f);
      return "frame index " + std::to_string(f.index) + in_frame;
    }
    case 7: {  // a grain's x, y, vx, vy or d (or every grain's) at an edge
      std::optional<Frame> d = decode(t.payloads[k]);
      if (!d) return "nothing (frame " + std::to_string(k) + " no longer decodes)";
      Frame& f = *d;
      const std::size_t a = pick(5);
      const float v = kEdgeFloats[pick(std::size(kEdgeFloats))];
      if (f.fixed.empty()) return "nothing (no grains)";
      const bool all = pick(4) == 0;
      const std::size_t i = pick(f.fixed.size());
      if (all)
        std::fill(f.grains[a].begin(), f.grains[a].end(), v);
      else
        f.grains[a][i] = v;
      t.payloads[k] = encode(f);
      return std::string(kGrainNames[a]) +
             (all ? " of every grain" : " of grain " + std::to_string(i)) + " = " +
             std::to_string(v) + in_frame;
    }
    case 8: {  // a profile value (or the whole profile) at an edge
      std::optional<Frame> d = decode(t.payloads[k]);
      if (!d) return "nothing (frame " + std::to_string(k) + " no longer decodes)";
      Frame& f = *d;
      if (f.profiles[0].empty()) return "nothing (no profile)";
      const std::size_t a = pick(5), i = pick(f.profiles[0].size());
      const float v = kEdgeFloats[pick(std::size(kEdgeFloats))];
      if (pick(3) == 0)
        std::fill(f.profiles[a].begin(), f.profiles[a].end(), v);
      else
        f.profiles[a][i] = v;
      t.payloads[k] = encode(f);
      return std::string(kProfileNames[a]) + " = " + std::to_string(v) + in_frame;
    }
    case 9: {  // fewer grains or profile nodes, consistently (none at all among them)
      std::optional<Frame> d = decode(t.payloads[k]);
      if (!d) return "nothing (frame " + std::to_string(k) + " no longer decodes)";
      Frame& f = *d;
      const bool grains = pick(2);
      const std::size_t n = grains ? f.fixed.size() : f.profiles[0].size();
      const std::size_t keep = n ? pick(n) : 0;
      if (grains) {
        for (auto& a : f.grains) a.resize(keep);
        f.fixed.resize(keep);
      } else {
        for (auto& a : f.profiles) a.resize(keep);
      }
      t.payloads[k] = encode(f);
      return std::string(grains ? "grains" : "profile nodes") + " cut to " + std::to_string(keep) +
             in_frame;
    }
    case 10: {  // a count that disagrees with the payload, or a payload cut or lengthened
      std::string& p = t.payloads[k];
      const std::uint32_t values[] = {0, 1, 0xffffffffu, 0x7fffffffu,
                                      static_cast<std::uint32_t>(rng())};
      const std::uint32_t v = values[pick(std::size(values))];
      if (p.size() >= 52) {
        const std::size_t profile_count = 52 + 21 * std::size_t{get<std::uint32_t>(p, 48)};
        if (pick(3) == 0) {
          std::memcpy(p.data() + 48, &v, 4);
          return "grain count " + std::to_string(v) + in_frame;
        }
        if (profile_count + 4 <= p.size() && pick(2) == 0) {
          std::memcpy(p.data() + profile_count, &v, 4);
          return "profile node count " + std::to_string(v) + in_frame;
        }
      }
      if (pick(2)) {
        const std::size_t cut = p.empty() ? 0 : pick(p.size());
        p.resize(cut);
        return "payload cut to " + std::to_string(cut) + " bytes" + in_frame;
      }
      p.append(1 + pick(64), static_cast<char>(rng()));
      return "payload lengthened" + in_frame;
    }
    case 11: {  // bytes of a payload changed
      std::string& p = t.payloads[k];
      if (p.empty()) return "nothing (an empty payload)";
      const int flips = 1 + static_cast<int>(pick(4));
      for (int i = 0; i < flips; ++i) p[pick(p.size())] = static_cast<char>(rng());
      return std::to_string(flips) + " bytes of the payload changed" + in_frame;
    }
    case 12: {  // frames dropped, doubled or out of order
      auto& f = t.payloads;
      switch (pick(5)) {
        case 0:
          f.erase(f.begin() + static_cast<long>(k));
          return "frame " + std::to_string(k) + " dropped";
        case 1:
          f.insert(f.begin() + static_cast<long>(k), f[k]);
          return "frame " + std::to_string(k) + " doubled";
        case 2:
          std::reverse(f.begin(), f.end());
          return "frames reversed";
        case 3:
          f.clear();
          return "no frames";
        default:
          std::swap(f[k], f[pick(f.size())]);
          return "two frames swapped";
      }
    }
    default: {  // every frame at one time, or times running backwards
      const bool same = pick(2);
      for (std::size_t i = 0; i < t.payloads.size(); ++i) {
        std::optional<Frame> f = decode(t.payloads[i]);
        if (!f) continue;
        f->scalars[0] = same ? 0.01 : -0.01 * static_cast<double>(i);
        t.payloads[i] = encode(*f);
      }
      return same ? "every frame at t = 0.01" : "times running backwards";
    }
  }
}

/// One mutation of the file's bytes, after the checksums: a byte changed, the file cut, bytes
/// inserted or deleted, or a length made huge.
std::string mutate_raw(std::string& b, const Trajectory& t, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  const std::size_t i = pick(b.size());
  switch (pick(5)) {
    case 0:
      b[i] = static_cast<char>(b[i] ^ static_cast<char>(1 + pick(255)));
      return "byte " + std::to_string(i) + " changed";
    case 1:
      b.resize(i);
      return "cut to " + std::to_string(i) + " bytes";
    case 2: {
      const std::size_t n = 1 + pick(16);
      std::string bytes;
      for (std::size_t j = 0; j < n; ++j) bytes += static_cast<char>(rng());
      b.insert(i, bytes);
      return std::to_string(n) + " bytes inserted at " + std::to_string(i);
    }
    case 3: {
      const std::size_t n = 1 + pick(std::min<std::size_t>(b.size() - i, 64));
      b.erase(i, n);
      return std::to_string(n) + " bytes deleted at " + std::to_string(i);
    }
    default: {
      // The header's length, or a frame's (its inverted copy kept, changed, or made to agree).
      std::vector<std::size_t> frames;
      for (std::size_t at = 16 + t.header.size() + 8, k = 0; k < t.payloads.size(); ++k) {
        frames.push_back(at);
        at += 12 + t.payloads[k].size() + 8;
      }
      const std::uint32_t huge = pick(2) ? 0xffffffffu : 0x7ffffff0u;
      if (frames.empty() || pick(4) == 0) {
        std::memcpy(b.data() + 12, &huge, 4);
        return "header length " + std::to_string(huge);
      }
      const std::size_t at = frames[pick(frames.size())];
      const std::uint32_t inverted = ~huge;
      const std::size_t which = pick(3);
      if (which != 1) std::memcpy(b.data() + at + 4, &huge, 4);
      if (which != 0) std::memcpy(b.data() + at + 8, &inverted, 4);
      return std::string(which == 0   ? "frame length"
                         : which == 1 ? "inverted frame length"
                                      : "both frame lengths") +
             " huge at byte " + std::to_string(at);
    }
  }
}

TEST(Fuzz, MutatedTrajectoriesEndWithZeroTwoOrThreeAndWriteOnlyTheirOutputFolder) {
  // 200 cases: 20 s on the shared two-core machine. When written: 111 ran, 89 refused. What it
  // found, each now a test of its own: a profile value of 1e10 or 1e30 whose dashed curve was
  // laid dash by dash far out of the frame (ShapeBatch.*, OverlayPass.AProfileNodeFarOut...), a
  // grain of 1e5 m drawn once per box it spans (Renderer.WildGrainsAndViewsAreDrawnInTime), a
  // header height of 0 that failed in the view with exit 1 (Trajectory.HostileHeaders...).
  const Settings fuzz = settings(200, 20110902);
  const fs::path root = cli::temp("fuzz", "trajectories");
  fs::remove_all(root);
  fs::create_directories(root);
  // The base: the small bed's first 30 ms at 200 frames/s (7 frames of 162 grains and a wind
  // profile), with trails and every overlay, drawn small.
  const cli::Result recorded =
      cli::run("run " + cli::source("assets/scenes/test_small_bed.toml") +
                   " --set run.duration=0.03 --set render.fps=200 --set render.width=96"
                   " --set render.height=64 --set render.trails=0.01"
                   " --set 'render.overlays=[\"wind\",\"h0\",\"concentration\",\"momentum\"]'"
                   " --no-render -q --bed-cache cache --out rec --trajectory base.traj",
               "cd " + root.string() + " && ");
  ASSERT_EQ(recorded.status, 0) << recorded.output;
  const Trajectory base = unseal(cli::read_text(root / "rec" / "base.traj"));
  ASSERT_GE(base.payloads.size(), 5u);
  fs::remove_all(root / "rec"), fs::remove_all(root / "cache");

  const char* const commands[] = {"render case.traj --out out -q", "render case.traj --out out -q",
                                  "export case.traj --format xyz --out out -q",
                                  "export case.traj --format vtk --out out -q"};
  std::mt19937_64 rng(fuzz.seed);
  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  for (int n = 0; n < fuzz.cases; ++n) {
    // Seven in ten get past the checksums (one or two changes of the content, sealed again);
    // the rest break the file's bytes, after a change of content or without one.
    Trajectory t = base;
    std::string what;
    const std::uint64_t kind = rng() % 10;
    const int sealed = kind < 7 ? 1 + static_cast<int>(rng() % 2) : static_cast<int>(rng() % 2);
    for (int m = 0; m < sealed; ++m) what += "\n  " + mutate_sealed(t, rng);
    std::string bytes = seal(t);
    if (kind >= 7) what += "\n  " + mutate_raw(bytes, t, rng);
    std::ofstream(root / "case.traj", std::ios::binary | std::ios::trunc) << bytes;
    const char* command = commands[rng() % std::size(commands)];
    const cli::Result r = cli::run(command, "cd " + root.string() + " && timeout -s KILL 60 ");
    SCOPED_TRACE("case " + std::to_string(n) + ": " + command + what + "\noutput:\n" + r.output);
    if (r.status == 3)
      std::printf("fuzz case %d (%s):%s\n  -> %s", n, command, what.c_str(), r.output.c_str());
    check_case(r, root, "case.traj", {"case.traj"}, tally);
  }
  tally.print("trajectory cases", fuzz, seconds_since(start));
  EXPECT_GT(tally.ran, 0) << "some mutations must leave a trajectory that replays";
  EXPECT_GT(tally.refused, 0) << "some mutations must be refused";
  fs::remove_all(root);
}

// ---- The command line of `saltation run` -----------------------------------------------------

// A token for the shell: in single quotes, a quote inside written '\''.
std::string shell_quoted(const std::string& token) {
  std::string q = "'";
  for (char c : token) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// Values at the edges of what an option can be given: numbers, huge integers, empty and odd text.
const std::vector<std::string> kOptionValues = {"0",
                                                "-1",
                                                "nan",
                                                "inf",
                                                "-inf",
                                                "1e308",
                                                "-1e308",
                                                "1e-308",
                                                "9223372036854775807",
                                                "99999999999999999999",
                                                "",
                                                " ",
                                                "abc",
                                                "1e3",
                                                "0.5",
                                                "\"",
                                                "'",
                                                "true",
                                                "[1]",
                                                "x\"\ny = \"z"};

// Keys whose edge values are refused or cheap: a key that changes the bed (grains.*, run.gravity,
// run.seed, contact.*) would settle a bed anew for each value, seconds apiece, and the scene
// fuzz above covers them; a key that could make a run long (render.fps with --frames at the full
// frame size) is kept to values that cannot.
const std::vector<std::string> kKeys = {"run.duration",
                                        "run.dt",
                                        "run.output_interval",
                                        "wind.shields",
                                        "wind.lift",
                                        "render.t_start",
                                        "render.t_end",
                                        "render.trails",
                                        "render.color_by",
                                        "measure.start",
                                        "measure.blocks",
                                        "trigger.count",
                                        "scene.name",
                                        "run.stop_when_settled",
                                        "nokey",
                                        "wind.shelds",
                                        "",
                                        "grain.x",
                                        "event[0].t"};

const std::vector<std::string> kColorWords = {"speed", "vx", "vy", "height", "VX", "speed "};
const std::vector<std::string> kSizes = {
    "64x32", "16x16", "0x0",   "x",       "64x",
    "x32",   "-2x-2", "65x32", "1e308x2", "99999999999999999999x16",
    "64X32"};
const std::vector<std::string> kFiles = {"t.traj",    "sub/t.traj", ".",    "..", "../t.traj",
                                         "/dev/full", "/dev/null",  "sub/", "",   "t.traj/"};
const std::vector<std::string> kMovies = {"m.mp4", "m.gif", "m.avi",    "../m.mp4", "/tmp/m.mp4",
                                          "",      ".mp4",  "a\"b.mp4", "m.MP4"};
const std::vector<std::string> kStray = {"--frobnicate", "-z",         "--",        "-",
                                         "---",          "--set",      "--fps",     "--out",
                                         "--help",       "extra.toml", "--frames=1"};

template <class Pick>
std::size_t any_of(const std::vector<std::size_t>& from, Pick& pick) {
  return from[pick(from.size())];
}

// The options of `saltation run` that take a value (the others are flags).
bool takes_value(const std::string& token) {
  static const std::set<std::string> kWithValue = {
      "--set", "--out", "--bed-cache", "--fps", "--size", "--color-by", "--movie", "--trajectory"};
  return kWithValue.count(token) > 0;
}

// One mutation of the command line (tokens[0] is "run"); returns what it did. An option the line
// has already (--out, --fps) gets a new value; others go in between two arguments (now and then
// anywhere, between an option and its value too).
std::string mutate_options(std::vector<std::string>& tokens, std::mt19937_64& rng) {
  auto pick = [&](std::size_t n) {
    return std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
  };
  auto any = [&](const std::vector<std::string>& from) { return from[pick(from.size())]; };
  auto set_value = [&](const std::string& option, const std::string& value) {
    const auto it = std::find(tokens.begin(), tokens.end(), option);
    if (it == tokens.end() || it + 1 == tokens.end()) return "nothing (no " + option + ")";
    *(it + 1) = value;
    return option + " " + shell_quoted(value);
  };
  std::vector<std::string> added;
  switch (pick(10)) {
    case 0: {
      const std::string key = any(kKeys);
      added = {"--set", pick(8) == 0 ? key : key + "=" + any(kOptionValues)};
      break;
    }
    case 1:
      return set_value("--fps", any(kOptionValues));
    case 2:
      added = {"--size", pick(3) == 0 ? any(kOptionValues) : any(kSizes)};
      break;
    case 3:
      added = {"--color-by", pick(2) == 0 ? any(kOptionValues) : any(kColorWords)};
      break;
    case 4:
      added = {"--movie", any(kMovies)};
      break;
    case 5:
      added = {"--trajectory", any(kFiles)};
      break;
    case 6:
      added = {any(std::vector<std::string>{"--frames", "--no-render", "-q", "--quiet"})};
      break;
    case 7:
      added = {any(kStray)};
      break;
    case 8: {
      // A token dropped (never the bed cache's: its default is outside root), which leaves an
      // option without its value or a value without its option.
      const std::size_t i = 1 + pick(tokens.size() - 1);
      if (tokens[i] == "--bed-cache" || tokens[i - 1] == "--bed-cache")
        return "nothing (the bed cache stays)";
      const std::string what = "dropped " + shell_quoted(tokens[i]);
      tokens.erase(tokens.begin() + static_cast<long>(i));
      return what;
    }
    default:
      // The same output folder written otherwise, or none.
      return set_value("--out", any(std::vector<std::string>{"out/", "./out", "", "out//"}));
  }
  std::vector<std::size_t> between;  // positions not between an option and its value
  for (std::size_t at = 1; at <= tokens.size(); ++at)
    if (!takes_value(tokens[at - 1])) between.push_back(at);
  const std::size_t at =
      pick(6) == 0 || between.empty() ? 1 + pick(tokens.size()) : any_of(between, pick);
  tokens.insert(tokens.begin() + static_cast<long>(at), added.begin(), added.end());
  std::string what = "added";
  for (const std::string& t : added) what += " " + shell_quoted(t);
  return what + " at " + std::to_string(at);
}

TEST(Fuzz, MutatedRunOptionsEndWithZeroTwoOrThreeAndWriteOnlyTheirOutputFolder) {
  // 250 command lines of one or two mutations: 17 s on the shared two-core machine (three in
  // four are refused by the option parser or the scene reader; the bed comes from the cache).
  // When written: 66 ran, 184 refused, no numerical failure. It found `--out --frames` (and
  // --trajectory -q, ...) taken as a folder or file named after the option
  // (Cli.AnOptionIsNotTakenForTheValueOfTheOptionBeforeIt).
  const Settings fuzz = settings(250, 20110902);
  const fs::path root = cli::temp("fuzz", "options");
  fs::remove_all(root);
  fs::create_directories(root / "cache");
  fs::copy_file(cli::source("assets/scenes/test_small_bed.toml"), root / "scene.toml");
  // Two frames due (at 2000 frames/s), should a mutation ask for them.
  const std::vector<std::string> base = {"run",   "scene.toml", "--set", "run.duration=0.001",
                                         "--fps", "2000",       "-q",    "--bed-cache",
                                         "cache", "--out",      "out"};
  std::mt19937_64 rng(fuzz.seed);
  Tally tally;
  const auto start = std::chrono::steady_clock::now();
  for (int n = 0; n < fuzz.cases; ++n) {
    std::vector<std::string> tokens = base;
    std::string what;
    const int mutations = 1 + static_cast<int>(rng() % 2);
    for (int m = 0; m < mutations; ++m) what += "\n  " + mutate_options(tokens, rng);
    std::string args;
    for (const std::string& t : tokens) args += (args.empty() ? "" : " ") + shell_quoted(t);
    // In root, so an output that escapes the output folder shows up there; the bed cache's
    // default is root's too, should --bed-cache be lost.
    const cli::Result r =
        cli::run(args, "cd " + root.string() + " && SALTATION_BED_CACHE=cache timeout -s KILL 60 ");
    SCOPED_TRACE("case " + std::to_string(n) + ":" + what + "\ncommand: saltation " + args +
                 "\noutput:\n" + r.output);
    check_case(r, root, "", {"scene.toml", "cache"}, tally);
  }
  tally.print("command lines", fuzz, seconds_since(start));
  EXPECT_GT(tally.ran, 0) << "some mutations must leave a command that runs";
  EXPECT_GT(tally.refused, 0) << "some mutations must be refused";
  fs::remove_all(root);
}

}  // namespace
