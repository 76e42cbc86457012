#include "core/bed.h"

#include <algorithm>
#include <cinttypes>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>

#include "core/atomic_file.h"
#include "core/provenance.h"
#include "core/rng.h"
#include "core/world.h"

namespace saltation {

namespace {

double draw_diameter(Rng& rng, const GrainsSection& gs) {
  return gs.d_mean * std::clamp(1.0 + gs.d_sigma * rng.normal(), 0.5, 1.5);
}

// One row of touching-or-nearly grains along the wall, spread evenly over the periodic width.
void lay_floor(Rng& rng, const Scene& sc, const Model& m, Grains& g) {
  std::vector<double> d;
  double sum = 0;
  for (;;) {
    const double di = draw_diameter(rng, sc.grains);
    if (sum + di > m.width) break;
    d.push_back(di);
    sum += di;
  }
  const double gap = (m.width - sum) / static_cast<double>(d.size());
  double x = 0;
  for (double di : d) {
    g.add(x + 0.5 * di, 0.5 * di, 0, 0, di, m.rho_s, true);
    x += di + gap;
  }
}

// Mobile grains on a loose jittered lattice above the floor, ready to fall.
void place_loose(Rng& rng, const Scene& sc, const Model& m, Grains& g) {
  const int count = sc.grains.count;
  const double pitch = 1.6 * m.d_mean;  // > largest diameter (1.5 D): no initial overlap
  const int cols = std::max(1, static_cast<int>(m.width / pitch));
  const int rows = (count + cols - 1) / cols;
  const double y_start = (sc.grains.floor == Floor::kRough ? 1.5 : 0.5) * m.d_mean + pitch;
  if (y_start + rows * pitch > m.height - m.d_mean) {
    std::ostringstream s;
    s << sc.where("grains.count") << ": " << count << " grains do not fit the domain for settling ("
      << rows << " rows of " << cols << " need " << (y_start + rows * pitch) / m.d_mean
      << " D_mean; domain.height is " << sc.domain.height << "); raise domain.height";
    throw SceneError{s.str()};
  }
  for (int n = 0; n < count; ++n) {
    const int r = n / cols, c = n % cols;
    const double x = (c + 0.5) * (m.width / cols) + rng.uniform(-0.05, 0.05) * m.d_mean;
    const double y = y_start + r * pitch + rng.uniform(-0.05, 0.05) * m.d_mean;
    g.add(std::fmod(x + m.width, m.width), y, 0, 0, draw_diameter(rng, sc.grains), m.rho_s, false);
  }
}

// Settle under gravity, with a viscous damping that only speeds this preparation up.
void settle(const Model& m, Grains& g, BedInfo& info) {
  Model quiet = m;  // gravity, contacts and walls only
  quiet.wind_on = false;
  quiet.effects = Effects{};
  World world(quiet, std::move(g));
  world.set_settling_damping(100.0);  // 1/s: terminal speed g/c = 0.1 m/s, decay time 10 ms
  const double v_stop = 0.01 * m.rest_speed;
  const long check_every = std::max(1L, static_cast<long>(1e-3 / m.dt));
  for (;;) {
    for (long k = 0; k < check_every; ++k) world.step();
    const Grains& w = world.grains();
    double v2 = 0;
    for (std::size_t i = w.n_fixed; i < w.size(); ++i)
      v2 = std::max(v2, w.vx[i] * w.vx[i] + w.vy[i] * w.vy[i]);
    if ((world.time() > 0.02 && v2 < v_stop * v_stop) || world.time() > kSettleTimeMax) break;
  }
  info.settle_time = world.time();
  info.settle_steps = world.steps();
  info.wall_rescues = world.wall_rescues();
  info.fastest_wall_rescue = world.fastest_wall_rescue();
  g = world.grains();
  std::fill(g.vx.begin(), g.vx.end(), 0.0);
  std::fill(g.vy.begin(), g.vy.end(), 0.0);
  std::fill(g.ax_old.begin(), g.ax_old.end(), 0.0);
  std::fill(g.ay_old.begin(), g.ay_old.end(), 0.0);
}

// A cache file: the recipe (bed_key), a line per grain, a line "rescues <count> <fastest m/s>"
// when the settling had hard-wall collisions (so that a bed from the cache says so too; beds
// without them keep the format of older versions), and a last line "end <grains> <fingerprint of
// all lines before it>", so a file cut short or changed is never taken for a bed.

/// The bed in the file, when the file is whole and made from this recipe (its settling's wall
/// rescues into `info`); otherwise nothing, and `problem` says why when the file exists but cannot
/// be used.
std::optional<Grains> read_cache(const std::string& path, const std::string& key, double rho_s,
                                 BedInfo& info, std::string& problem) {
  std::ifstream in(path);
  if (!in) return std::nullopt;  // not made yet
  std::string header;
  if (!std::getline(in, header) || header != key) {
    problem = path + " holds another bed's recipe";
    return std::nullopt;
  }
  std::string body = header + '\n', line;
  Grains out;
  long rescues = 0;
  double fastest = 0;
  while (std::getline(in, line)) {
    if (line.starts_with("end ")) {
      std::size_t count = 0;
      char sum[17] = {};
      if (std::sscanf(line.c_str(), "end %zu %16s", &count, sum) == 2 && count == out.size() &&
          fingerprint_hex(body) == sum && !std::getline(in, line)) {
        info.wall_rescues = rescues;
        info.fastest_wall_rescue = fastest;
        return out;
      }
      break;
    }
    if (line.starts_with("rescues ")) {
      if (std::sscanf(line.c_str(), "rescues %ld %la", &rescues, &fastest) != 2) break;
      body += line + '\n';
      continue;
    }
    double x, y, d;
    int fixed;
    if (std::sscanf(line.c_str(), "%la %la %la %d", &x, &y, &d, &fixed) != 4) break;
    out.add(x, y, 0, 0, d, rho_s, fixed != 0);
    body += line + '\n';
  }
  problem =
      in.eof()
          ? path + " ends without its checksum line (cut short, or written by an older saltation)"
          : path + " is damaged (cut short or changed)";
  return std::nullopt;
}

/// Writes the bed (whole or not at all); returns why it could not, "" when written.
std::string write_cache(const std::string& path, const std::string& key, const Grains& g,
                        const BedInfo& info) {
  std::string text = key + '\n';
  char buf[128];
  for (std::size_t i = 0; i < g.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%a %a %a %d\n", g.x[i], g.y[i], g.d[i], g.is_fixed(i) ? 1 : 0);
    text += buf;
  }
  if (info.wall_rescues > 0) {
    std::snprintf(buf, sizeof buf, "rescues %ld %a\n", info.wall_rescues, info.fastest_wall_rescue);
    text += buf;
  }
  text += "end " + std::to_string(g.size()) + " " + fingerprint_hex(text) + "\n";
  try {
    write_file_atomically(path, text);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

std::string bed_key(const Scene& sc, const Model& m) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "saltation-bed v1 count=%d d_mean=%a d_sigma=%a density=%a width=%a height=%a "
                "floor=%d seed=%" PRIu64 " k=%a gamma=%a gamma_w=%a damping=%d mass=%d g=%a dt=%a",
                sc.grains.count, m.d_mean, sc.grains.d_sigma, m.rho_s, m.width, m.height,
                static_cast<int>(sc.grains.floor), sc.grains.bed_seed.value_or(sc.run.seed),
                m.grain.k, m.grain.gamma, m.bottom.gamma, static_cast<int>(m.damping),
                static_cast<int>(m.mass), m.gravity, m.dt);
  return buf;
}

Grains make_bed(const Scene& sc, const Model& m, const std::string& cache_dir, BedInfo* info_out) {
  BedInfo info;
  Grains g;
  if (sc.grains.count > 0) {
    const std::string key = bed_key(sc, m);
    if (!cache_dir.empty()) {
      char name[64];
      std::snprintf(name, sizeof name, "bed-%s.txt", fingerprint_hex(key).c_str());
      info.cache_file = (std::filesystem::path(cache_dir) / name).string();
      if (std::optional<Grains> cached =
              read_cache(info.cache_file, key, m.rho_s, info, info.cache_problem)) {
        g = std::move(*cached);
        info.from_cache = true;
      }
    }
    if (!info.from_cache) {
      Rng rng(sc.grains.bed_seed.value_or(sc.run.seed));
      if (sc.grains.floor == Floor::kRough) lay_floor(rng, sc, m, g);
      place_loose(rng, sc, m, g);
      settle(m, g, info);
      if (!cache_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(cache_dir, ec);
        const std::string problem = ec ? "cannot create " + cache_dir + ": " + ec.message()
                                       : write_cache(info.cache_file, key, g, info);
        if (!problem.empty())
          info.cache_problem += (info.cache_problem.empty() ? "" : "; ") + problem;
      }
    }
  }
  // Explicit grains: frozen ones join the floor (which comes first), mobile ones follow.
  Grains all;
  for (const GrainSpec& s : sc.grains.explicit_grains)
    if (s.fixed) all.add(s.x, s.y, 0, 0, s.d > 0 ? s.d : m.d_mean, m.rho_s, true);
  for (std::size_t i = 0; i < g.size(); ++i)
    if (g.is_fixed(i)) all.add(g.x[i], g.y[i], 0, 0, g.d[i], m.rho_s, true);
  for (std::size_t i = 0; i < g.size(); ++i)
    if (!g.is_fixed(i)) all.add(g.x[i], g.y[i], 0, 0, g.d[i], m.rho_s, false);
  for (const GrainSpec& s : sc.grains.explicit_grains)
    if (!s.fixed) all.add(s.x, s.y, s.vx, s.vy, s.d > 0 ? s.d : m.d_mean, m.rho_s, false);
  if (info_out) *info_out = info;
  return all;
}

std::string default_bed_cache() {
  namespace fs = std::filesystem;
  if (const char* env = std::getenv("SALTATION_BED_CACHE")) return env;
  if (const char* xdg = std::getenv("XDG_CACHE_HOME"))
    return (fs::path(xdg) / "saltation" / "beds").string();
  if (const char* home = std::getenv("HOME"))
    return (fs::path(home) / ".cache" / "saltation" / "beds").string();
  return "";
}

}  // namespace saltation
