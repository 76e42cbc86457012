// The accuracy study (see study.h). Everything runs in this process through the core API: the
// flux runs are saltation::Run on the base scene with --set style overrides, the collision and
// gas checks are small Worlds built here (the same set-ups as tests/core/test_contacts.cpp).
// Points run in parallel threads; the cost of a run is the CPU time of its thread (robust on a
// shared machine), its wall time is reported beside it.
#include "app/study/study.h"

#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <thread>

#include "app/plot/plot.h"
#include "core/bed.h"
#include "core/contacts.h"
#include "core/errors.h"
#include "core/model.h"
#include "core/neighbors.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/text.h"
#include "core/world.h"

namespace saltation {
namespace {

namespace fs = std::filesystem;

constexpr double kFluxTolerance = 0.03;  // the standard preset: flux within 3% of the reference

// Whether a point's saturated flux is shown to be within kFluxTolerance of the reference.
bool within_tolerance_of(double diff, double err) {
  return std::abs(diff) + err <= kFluxTolerance;
}
constexpr double kLayer = 30;  // D_mean above h0: the layer of the wind-profile error

std::string num(double v) {
  return format("%.17g", v);
}

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// ---------------------------------------------------------------------------------------------
// The grid.

struct Value {
  std::string set;    // the override's value
  std::string label;  // as shown ("1/20")
};

struct Axis {
  std::string knob;   // name in the CSV
  std::string key;    // scene key
  std::string title;  // legend text
  std::vector<Value> full, reduced;
};

// Values on each axis; an axis value equal to the default is the default point itself.
std::vector<Axis> axes() {
  auto fr = [](int n) { return Value{num(1.0 / n), "1/" + std::to_string(n)}; };
  auto v = [](const std::string& s) { return Value{s, s}; };
  return {
      {"dt_fraction",
       "run.dt_fraction",
       "dt/t_c",
       {fr(10), fr(14), fr(20), fr(30), fr(50)},
       {fr(10)}},
      {"stiffness",
       "contact.stiffness",
       "stiffness k_hat (physics)",
       {v("1e4"), v("3e4"), v("1e5"), v("3e5"), v("1e6")},
       {v("3e4")}},
      {"update_interval",
       "wind.update_interval",
       "wind update interval (steps)",
       {v("1"), v("3"), v("10"), v("30"), v("100")},
       {v("30")}},
      {"relaxation",
       "wind.relaxation",
       "feedback relaxation T_w (s)",
       {v("3e-4"), v("1e-3"), v("3e-3"), v("1e-2")},
       {v("3e-3")}},
      {"skin",
       "run.skin",
       "neighbour skin (D)",
       {v("0.1"), v("0.3"), v("0.6"), v("1")},
       {v("0.6")}},
      {"grid",
       "wind.grid",
       "profile grid (D)",
       {v("0.125"), v("0.25"), v("0.5"), v("1")},
       {v("0.5")}},
      {"dilute_steps",
       "run.dilute_steps",
       "dilute phase (steps to half the skin; 0 = off)",
       {v("0"), v("10"), v("25"), v("50")},
       {v("0")}},
      {"preset", "run.preset", "presets", {v("draft")}, {v("draft")}},
  };
}

// The numerical knobs a point resolves to (after presets and overrides).
struct Knobs {
  double dt_fraction = 0, stiffness = 0, relaxation = 0, skin = 0, grid = 0;
  int update_interval = 0, dilute_steps = 0;
  std::string preset;

  static Knobs of(const Scene& s) {
    return {s.run.dt_fraction, s.contact.stiffness,    s.wind.relaxation,  s.run.skin,
            s.wind.grid,       s.wind.update_interval, s.run.dilute_steps, s.run.preset};
  }
  bool same_numerics(const Knobs& o) const {
    return dt_fraction == o.dt_fraction && stiffness == o.stiffness && relaxation == o.relaxation &&
           skin == o.skin && grid == o.grid && update_interval == o.update_interval &&
           dilute_steps == o.dilute_steps;
  }
  // What the collision and gas checks depend on.
  std::string contact_key() const {
    return num(dt_fraction) + "|" + num(stiffness) + "|" + num(skin);
  }
};

struct Point {
  std::string knob, label;        // "default", "reference", or an axis knob and its value
  std::vector<std::string> sets;  // overrides of the point
  Knobs knobs;
  std::vector<std::uint64_t> seeds;  // flux runs
  double estimate = 0;               // relative cost, to start the long runs first
  long same_as = -1;                 // a preset with the numerics of point same_as: not run again
};

struct Plan {
  bool reduced = false;
  double duration = 0, window_start = 0, gas_contact_times = 0;
  std::vector<std::uint64_t> seeds, skin_seeds, reference_seeds;
  std::vector<std::string> common;  // overrides of every flux run
  int timing_blocks = 0;            // timed blocks of steps after each flux run
};

Plan make_plan(bool reduced) {
  Plan p;
  p.reduced = reduced;
  if (reduced) {
    p.duration = 0.5, p.window_start = 0.25, p.gas_contact_times = 1000;
    p.seeds = p.skin_seeds = p.reference_seeds = {1};
    p.timing_blocks = 8;
  } else {
    p.timing_blocks = 30;
    // The flux settles within ~1 s at theta = 0.1; 2 x 4 s of stationary flux give ~1% error.
    p.duration = 5.0, p.window_start = 1.0, p.gas_contact_times = 5000;
    p.seeds = {1, 2};
    p.skin_seeds = {1, 2};  // bit-identical to the default, or else a measure of the scatter
    p.reference_seeds = {1, 2, 3, 4};  // the anchor of every flux error: twice the statistics
  }
  p.common = {"run.duration=" + num(p.duration), "measure.start=" + num(p.window_start),
              "render.enabled=false", "output.grains=false"};
  return p;
}

std::vector<std::string> with(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

/// What the base scene is, for the figure and the report: "onset.toml, θ = 0.1, 500 grains + 10
/// triggers, feedback on" (from the scene with the study's common overrides).
std::string scene_description(const Plan& plan, const std::string& path) {
  const Scene sc = load_scene(path, plan.common);
  std::string d = std::filesystem::path(path).filename().string();
  if (sc.wind.enabled) d += ", \u03b8 = " + format("%g", sc.wind.shields);
  d += ", " + std::to_string(sc.grains.count) + " grains";
  if (sc.trigger.count > 0) d += " + " + std::to_string(sc.trigger.count) + " triggers";
  if (sc.wind.enabled) d += sc.wind.feedback ? ", feedback on" : ", feedback off";
  return d;
}

std::vector<Point> make_points(const Plan& plan, const std::string& scene) {
  std::vector<Point> points;
  const Knobs def = Knobs::of(load_scene(scene, plan.common));
  auto add = [&](const std::string& knob, const std::string& label,
                 const std::vector<std::string>& sets, const std::vector<std::uint64_t>& seeds) {
    Point p{knob, label, sets, Knobs::of(load_scene(scene, with(plan.common, sets))), seeds, 0, -1};
    for (std::size_t k = 0; k < points.size(); ++k)
      if (points[k].knobs.same_numerics(p.knobs)) p.same_as = static_cast<long>(k);
    // Steps per simulated second relative to the default, and the dearer wind rebuilds.
    p.estimate = plan.duration * static_cast<double>(seeds.size()) *
                 (def.dt_fraction / p.knobs.dt_fraction) *
                 std::sqrt(p.knobs.stiffness / def.stiffness) *
                 (p.knobs.update_interval <= 1   ? 1.5
                  : p.knobs.update_interval <= 3 ? 1.15
                                                 : 1.0);
    points.push_back(std::move(p));
  };
  add("default", "default", {}, plan.seeds);
  add("reference", "reference", {"run.preset=reference"}, plan.reference_seeds);
  for (const Axis& a : axes()) {
    for (const Value& v : plan.reduced ? a.reduced : a.full) {
      const std::vector<std::string> sets = {a.key + "=" + v.set};
      const Knobs k = Knobs::of(load_scene(scene, with(plan.common, sets)));
      if (a.knob != "preset" && k.same_numerics(def)) continue;  // the default point itself
      add(a.knob, v.label, sets, a.knob == "skin" ? plan.skin_seeds : plan.seeds);
    }
  }
  return points;
}

// ---------------------------------------------------------------------------------------------
// Flux runs.

struct FluxRun {
  std::size_t point = 0;
  std::uint64_t seed = 0;
  bool failed = false;
  std::string error;
  double q = NAN, q_err = NAN;  // saturated q~ and its block-averaged error
  std::vector<double> series;   // q~ of every time-series row (for bit-identity)
  std::vector<double> u;        // time-averaged wind per profile bin (m/s)
  double bin = 0, h0 = 0, u_star = 0, d_mean = 0;
  double cpu = 0, wall = 0, t_end = 0, particle_steps = 0;
  double dt_over_tc = 0, dt = 0;
  double step_seconds = NAN;  // the fastest timed block after the run, per step
  double mobile = 0;
};

// Settling a bed is costly: runs that ask for the same bed wait for the first to settle it.
std::mutex& bed_lock(const std::string& key) {
  static std::mutex guard;
  static std::map<std::string, std::unique_ptr<std::mutex>> locks;
  std::lock_guard<std::mutex> g(guard);
  auto& m = locks[key];
  if (!m) m = std::make_unique<std::mutex>();
  return *m;
}

FluxRun flux_run(const std::string& scene_path, const Plan& plan, const Point& p, std::size_t index,
                 std::uint64_t seed, const std::string& bed_cache, const fs::path& tmp) {
  FluxRun r;
  r.point = index;
  r.seed = seed;
  try {
    const Scene scene = load_scene(
        scene_path, with(with(plan.common, p.sets), {"run.seed=" + std::to_string(seed)}));
    RunOptions opt;
    opt.bed_cache = bed_cache;
    std::unique_ptr<Run> run;
    {
      std::unique_lock<std::mutex> lock;
      if (!bed_cache.empty())
        lock = std::unique_lock<std::mutex>(bed_lock(bed_key(scene, resolve_model(scene))));
      run = std::make_unique<Run>(scene, opt);
    }
    const fs::path dir =
        tmp / (p.knob + "-" + std::to_string(index) + "-seed" + std::to_string(seed));
    fs::create_directories(dir);
    const double cpu0 = thread_cpu_seconds();
    const nlohmann::json summary = run->execute(dir.string());
    r.cpu = thread_cpu_seconds() - cpu0;
    fs::remove_all(dir);
    r.wall = summary["wall_seconds"].get<double>();
    r.t_end = summary["t_end"].get<double>();
    r.particle_steps = static_cast<double>(run->world().grains().mobile()) *
                       static_cast<double>(run->world().steps());
    r.dt_over_tc = run->model().dt / run->model().t_contact;
    r.dt = run->model().dt;
    r.mobile = static_cast<double>(run->world().grains().mobile());
    if (!run->failed()) {
      // Speed: short blocks of steps in the stationary state, timed by the thread's CPU clock
      // (time the thread waits for a core is not counted); the fastest block is the speed with
      // the least interference of the machine's other work (as the minimum of bench_step's
      // repetitions). A block holds several wind rebuilds.
      World& w = const_cast<World&>(run->world());
      const long block = std::max(400, 4 * scene.wind.update_interval);
      for (int b = 0; b < plan.timing_blocks; ++b) {
        const double t0 = thread_cpu_seconds();
        for (long k = 0; k < block; ++k) w.step();
        const double s = thread_cpu_seconds() - t0;
        if (!(s / static_cast<double>(block) >= r.step_seconds))
          r.step_seconds = s / static_cast<double>(block);
      }
      w.check();
    }
    r.u_star = run->model().u_star;
    r.d_mean = run->model().d_mean;
    if (run->failed()) {
      r.failed = true;
      r.error = summary["error"].get<std::string>();
      return r;
    }
    const SaturatedFlux sat = run->recorder().saturated_flux();
    r.q = sat.mean;
    r.q_err = sat.error;
    for (const Sample& s : run->recorder().samples()) r.series.push_back(s.q_tilde);
    const Profiles prof = run->recorder().profiles();
    r.u = prof.u;
    r.h0 = prof.h0_mean;
    r.bin = run->model().measure.profile_bin;
  } catch (const std::exception& e) {
    r.failed = true;
    r.error = e.what();
  }
  return r;
}

// ---------------------------------------------------------------------------------------------
// Collisions and the undamped gas (the set-ups of tests/core/test_contacts.cpp).

constexpr double kBox = 40;  // D_mean, the collision and gas box
constexpr int kPhases = 16;  // contact-start phases averaged over

struct ContactCheck {
  std::string key;
  std::vector<std::string> sets;  // run.dt_fraction, contact.stiffness, run.skin
  double e_grain = NAN,
         e_grain_spread = NAN;  // mean over phases of e/e_analytic - 1; max |single - 1|
  double e_wall = NAN, e_wall_spread = NAN;
  double energy = NAN;  // worst |dE/E| of the undamped gas
  double cpu = 0;
  std::string error;
};

std::string box_toml(double d) {
  return "[run]\ngravity = 0\n[domain]\nwidth = " + num(kBox) + "\nheight = " + num(kBox) +
         "\n[grains]\ncount = 0\nfloor = \"flat\"\nd_mean = " + num(d) + "\n[trigger]\ncount = 0\n";
}
std::string grain_toml(double x, double y, double vx, double vy) {
  return "[[grain]]\nx = " + num(x) + "\ny = " + num(y) + "\nvx = " + num(vx) +
         "\nvy = " + num(vy) + "\n";
}

// One impact: grains 0 and 1 (pair) or grain 0 and the bottom wall; returns the closing speed
// after over the one before.
double impact_restitution(World& w, bool pair) {
  const Grains& g = w.grains();
  auto closing = [&] {
    if (!pair) return -g.vy[0];
    const double dx = periodic_dx(g.x[1] - g.x[0], w.model().width), dy = g.y[1] - g.y[0];
    return ((g.vx[0] - g.vx[1]) * dx + (g.vy[0] - g.vy[1]) * dy) / std::hypot(dx, dy);
  };
  auto overlap = [&] {
    if (!pair) return 0.5 * g.d[0] - g.y[0];
    const double dx = periodic_dx(g.x[1] - g.x[0], w.model().width), dy = g.y[1] - g.y[0];
    return 0.5 * (g.d[0] + g.d[1]) - std::hypot(dx, dy);
  };
  const double v_in = closing();
  bool touched = false;
  long after = 0;
  for (long n = 0; n < 1000000 && after < 20; ++n) {
    w.step();
    const bool touching = overlap() > 0;
    touched = touched || touching;
    if (touched && !touching) ++after;
  }
  return -closing() / v_in;
}

void restitution_check(ContactCheck& c, bool pair) {
  const double d = 200e-6, v = 1.0;
  const Scene base = parse_scene(box_toml(d), "collision.toml", c.sets);
  const Model m = resolve_model(base);
  const double e = pair ? m.restitution : m.restitution_bottom;
  double mean = 0, spread = 0;
  for (int k = 0; k < kPhases; ++k) {
    const double steps = 3.0 + (k + 0.5) / kPhases, gap = v * m.dt * steps;
    std::string toml = box_toml(d);
    const double x = 0.5 * kBox * d, y = 0.5 * kBox * d;
    if (pair)
      toml += grain_toml(x - 0.5 * d - 0.5 * gap, y, 0.5 * v, 0) +
              grain_toml(x + 0.5 * d + 0.5 * gap, y, -0.5 * v, 0);
    else
      toml += grain_toml(x, 0.5 * d + gap, 0, -v);
    const Scene scene = parse_scene(toml, "collision.toml", c.sets);
    World w(m, make_bed(scene, m, ""));
    const double ratio = impact_restitution(w, pair) / e;
    mean += ratio / kPhases;
    spread = std::max(spread, std::abs(ratio - 1.0));
  }
  (pair ? c.e_grain : c.e_wall) = mean - 1.0;
  (pair ? c.e_grain_spread : c.e_wall_spread) = spread;
}

// An undamped, gravity-free gas of 100 equal grains (speeds 0.25-0.75 m/s) for a fixed number of
// contact times; the worst relative deviation of kinetic + contact energy.
void gas_check(ContactCheck& c, double contact_times) {
  const double d = 200e-6;
  const Scene scene =
      parse_scene(box_toml(d) + "[contact]\nrestitution = 1\nwall_restitution = 1\n", "gas.toml",
                  with({"grains.d_sigma=0"}, c.sets));
  const Model model = resolve_model(scene);
  Grains grains;
  std::mt19937_64 rng(2011);
  std::uniform_real_distribution<double> angle(0, 2 * M_PI), speed(0.25, 0.75);
  for (int i = 0; i < 10; ++i)
    for (int j = 0; j < 10; ++j) {
      const double a = angle(rng), s = speed(rng);
      grains.add((4 * i + 2) * d, (4 * j + 2) * d, s * std::cos(a), s * std::sin(a), d, model.rho_s,
                 false);
    }
  World w(model, std::move(grains));
  const double e0 = w.kinetic_energy() + contact_energy(model, w.neighbors(), w.grains());
  const long steps = std::lround(contact_times * model.t_contact / model.dt);
  double worst = 0;
  for (long n = 0; n < steps; ++n) {
    w.step();
    const double e = w.kinetic_energy() + contact_energy(model, w.neighbors(), w.grains());
    worst = std::max(worst, std::abs(e - e0) / e0);
  }
  c.energy = worst;
}

void contact_checks(ContactCheck& c, double contact_times) {
  const double cpu0 = thread_cpu_seconds();
  try {
    restitution_check(c, true);
    restitution_check(c, false);
    gas_check(c, contact_times);
  } catch (const std::exception& e) {
    c.error = e.what();
  }
  c.cpu = thread_cpu_seconds() - cpu0;
}

// ---------------------------------------------------------------------------------------------
// Results per point.

struct Result {
  const Point* point = nullptr;
  const ContactCheck* contact = nullptr;
  std::vector<const FluxRun*> runs;
  bool failed = false;
  std::string error;
  double q = NAN, q_err = NAN;
  std::vector<double> u;  // mean over seeds
  double h0 = 0, bin = 0, u_star = 0, d_mean = 0, dt_over_tc = 0;
  double cpu_per_s = NAN, wall_per_s = NAN, ps_per_cpu = NAN, ps_per_wall = NAN;  // whole runs
  double cost = NAN, speed = NAN;  // fastest block: s per simulated s, particle-steps per s
  double flux_diff = NAN, flux_diff_err = NAN, wind_rms = NAN;
  int identical = -1;  // skin points: 1 when every series equals the default's bit for bit
};

Result combine(const Point& p, const std::vector<const FluxRun*>& runs, const ContactCheck* c) {
  Result r;
  r.point = &p;
  r.contact = c;
  r.runs = runs;
  double cpu = 0, wall = 0, t = 0, ps = 0, qs = 0, es = 0;
  for (const FluxRun* f : runs) {
    if (f->failed) {
      r.failed = true;
      r.error = f->error;
    }
    cpu += f->cpu, wall += f->wall, t += f->t_end, ps += f->particle_steps;
    r.dt_over_tc = f->dt_over_tc;
    r.u_star = f->u_star, r.d_mean = f->d_mean;
  }
  if (t > 0) r.cpu_per_s = cpu / t, r.wall_per_s = wall / t;
  double step = NAN;
  for (const FluxRun* f : runs)
    if (!(f->step_seconds >= step))
      step = f->step_seconds, r.cost = f->step_seconds / f->dt,
      r.speed = f->mobile / f->step_seconds;
  if (cpu > 0) r.ps_per_cpu = ps / cpu;
  if (wall > 0) r.ps_per_wall = ps / wall;
  if (c && !c->error.empty()) {
    r.failed = true;
    r.error = c->error;
  }
  if (r.failed || runs.empty()) return r;
  const double n = static_cast<double>(runs.size());
  for (const FluxRun* f : runs) {
    qs += f->q;
    es += f->q_err * f->q_err;
    if (r.u.empty()) r.u.assign(f->u.size(), 0.0);
    for (std::size_t b = 0; b < r.u.size() && b < f->u.size(); ++b) r.u[b] += f->u[b] / n;
    r.h0 += f->h0 / n;
    r.bin = f->bin;
  }
  r.q = qs / n;
  r.q_err = std::sqrt(es) / n;
  return r;
}

void compare_to_reference(Result& r, const Result& ref) {
  if (r.failed || ref.failed) return;
  r.flux_diff = r.q / ref.q - 1.0;
  r.flux_diff_err = (r.q / ref.q) * std::hypot(r.q_err / r.q, ref.q_err / ref.q);
  if (&r == &ref) r.flux_diff_err = 0;
  double ss = 0;
  int count = 0;
  for (std::size_t b = 0; b < r.u.size() && b < ref.u.size(); ++b) {
    const double y = (static_cast<double>(b) + 0.5) * ref.bin;
    if (y <= ref.h0 || y > ref.h0 + kLayer * ref.d_mean) continue;
    ss += (r.u[b] - ref.u[b]) * (r.u[b] - ref.u[b]);
    ++count;
  }
  r.wind_rms = count > 0 ? std::sqrt(ss / count) / ref.u_star : NAN;
}

// ---------------------------------------------------------------------------------------------
// Outputs.

// The value of one knob of a point, as shown ("1/20", "1e5", "10", "0.001", "0.3", "0.25").
std::string knob_text(const Knobs& k, const std::string& knob) {
  if (knob == "dt_fraction") return "1/" + format("%.0f", 1.0 / k.dt_fraction);
  if (knob == "stiffness") {
    const int e = static_cast<int>(std::floor(std::log10(k.stiffness) + 1e-9));
    return format("%g", k.stiffness / std::pow(10.0, e)) + "e" + std::to_string(e);
  }
  if (knob == "update_interval") return std::to_string(k.update_interval);
  if (knob == "relaxation") return format("%g", k.relaxation);
  if (knob == "skin") return format("%g", k.skin);
  if (knob == "grid") return format("%g", k.grid);
  if (knob == "dilute_steps") return std::to_string(k.dilute_steps);
  return "";
}

std::string value_text(const Result& r) {
  const std::string& knob = r.point->knob;
  if (knob == "default" || knob == "reference" || knob == "preset") return r.point->label;
  return knob_text(r.point->knobs, knob);
}

void write_csv(const fs::path& path, const std::vector<Result>& results) {
  std::ofstream out(path);
  out << "knob,value,seeds,duration_s,dt_over_tc,k_hat,update_interval,relaxation_s,skin,grid,"
         "dilute_steps,"
         "q_tilde,q_tilde_err,flux_rel_diff,flux_rel_diff_err,wind_rms,restitution_err,"
         "restitution_single_max_err,wall_restitution_err,wall_restitution_single_max_err,"
         "energy_drift,s_per_sim_s,particle_steps_per_s,cpu_s_per_sim_s,wall_s_per_sim_s,"
         "particle_steps_per_cpu_s,particle_steps_per_wall_s,identical_to_default,status\n";
  for (const Result& r : results) {
    const Knobs& k = r.point->knobs;
    const ContactCheck& c = *r.contact;
    double duration = 0;
    for (const FluxRun* f : r.runs) duration = std::max(duration, f->t_end);
    std::string status = r.failed ? r.error : "ok";
    std::replace(status.begin(), status.end(), ',', ';');
    std::replace(status.begin(), status.end(), '\n', ' ');
    out << r.point->knob << "," << r.point->label << "," << r.runs.size() << "," << num(duration)
        << "," << num(r.dt_over_tc) << "," << num(k.stiffness) << "," << k.update_interval << ","
        << num(k.relaxation) << "," << num(k.skin) << "," << num(k.grid) << "," << k.dilute_steps
        << "," << num(r.q) << "," << num(r.q_err) << "," << num(r.flux_diff) << ","
        << num(r.flux_diff_err) << "," << num(r.wind_rms) << "," << num(c.e_grain) << ","
        << num(c.e_grain_spread) << "," << num(c.e_wall) << "," << num(c.e_wall_spread) << ","
        << num(c.energy) << "," << num(r.cost) << "," << num(r.speed) << "," << num(r.cpu_per_s)
        << "," << num(r.wall_per_s) << "," << num(r.ps_per_cpu) << "," << num(r.ps_per_wall) << ","
        << (r.identical < 0 ? ""
            : r.identical   ? "1"
                            : "0")
        << "," << status << "\n";
  }
}

std::string pct(double v, const char* f = "%+.1f%%") {
  return std::isfinite(v) ? format(f, 100 * v) : "–";
}
std::string sci(double v) {
  return std::isfinite(v) ? format("%.2g", v) : "–";
}

struct Style {
  plot::Color color;
  plot::Marker marker;
};
Style style_of(const std::string& knob) {
  static const std::map<std::string, Style> kStyles = {
      {"dt_fraction", {{31, 119, 180}, plot::Marker::kCircle}},
      {"stiffness", {{255, 127, 14}, plot::Marker::kSquare}},
      {"update_interval", {{44, 160, 44}, plot::Marker::kTriangle}},
      {"relaxation", {{214, 39, 40}, plot::Marker::kTriangleDown}},
      {"skin", {{148, 103, 189}, plot::Marker::kHexagon}},
      {"grid", {{140, 86, 75}, plot::Marker::kDiamond}},
      {"dilute_steps", {{23, 190, 207}, plot::Marker::kCircle}},
      {"preset", {{227, 119, 194}, plot::Marker::kStar}},
      {"default", {{20, 20, 20}, plot::Marker::kStar}},
      {"reference", {{20, 20, 20}, plot::Marker::kDiamond}},
  };
  return kStyles.at(knob);
}

/// The markers of a knob (12 px, as in the figure's legend), or the thin translucent line that
/// joins them.
plot::Series styled(const std::string& knob, bool open, bool line = false) {
  plot::Series s;
  s.color = style_of(knob).color;
  s.marker = line ? plot::Marker::kNone : style_of(knob).marker;
  s.hollow = open;
  s.marker_size = 12;
  s.line_width = line ? 1.5 : 0;
  if (line) s.color.a = 140;
  return s;
}

std::string axis_title(const std::string& knob) {
  if (knob == "default") return "default (standard)";
  if (knob == "reference") return "reference";
  for (const Axis& a : axes())
    if (a.knob == knob) return a.title;
  return knob;
}

// Sorts the points of an axis by their knob value, with the default point among them.
double knob_value(const Result& r, const std::string& knob) {
  const Knobs& k = r.point->knobs;
  if (knob == "dt_fraction") return k.dt_fraction;
  if (knob == "stiffness") return k.stiffness;
  if (knob == "update_interval") return k.update_interval;
  if (knob == "relaxation") return k.relaxation;
  if (knob == "skin") return k.skin;
  if (knob == "grid") return k.grid;
  if (knob == "dilute_steps") return k.dilute_steps;
  return 0;
}

/// A point of a panel: cost and error, an error bar's half length, a label beside it.
struct Mark {
  double x = NAN, y = NAN, err = 0;
  std::string label;
};
using Metric = std::function<Mark(const Result&)>;

void add(plot::Series& s, const Mark& m) {
  if (!std::isfinite(m.x) || !std::isfinite(m.y)) return;
  s.x.push_back(m.x);
  s.y.push_back(m.y);
  s.yerr.push_back(m.err);
  s.point_labels.push_back(m.label);
}

// Per knob a line through its points (with the default point among them) and their markers,
// then the default, reference and presets.
std::vector<plot::Series> series_of(const std::vector<Result>& results, const Metric& metric,
                                    const std::set<std::string>& knobs, bool open = false,
                                    bool labels = true) {
  std::vector<plot::Series> out;
  const Result* def = nullptr;
  for (const Result& r : results)
    if (r.point->knob == "default") def = &r;
  for (const Axis& a : axes()) {
    if (!knobs.count(a.knob) || a.knob == "preset") continue;
    std::vector<const Result*> pts;
    for (const Result& r : results)
      if (r.point->knob == a.knob) pts.push_back(&r);
    if (pts.empty()) continue;
    if (def) pts.push_back(def);
    std::sort(pts.begin(), pts.end(), [&](const Result* x, const Result* y) {
      return knob_value(*x, a.knob) < knob_value(*y, a.knob);
    });
    plot::Series line = styled(a.knob, open, true), markers = styled(a.knob, open);
    for (const Result* r : pts) {
      Mark m = metric(*r);
      add(line, m);
      if (r == def) continue;  // drawn with the default's own marker
      if (labels) m.label = value_text(*r);
      add(markers, m);
    }
    out.push_back(std::move(line));
    out.push_back(std::move(markers));
  }
  for (const std::string knob : {"preset", "reference", "default"}) {
    if (!knobs.count(knob)) continue;
    plot::Series s = styled(knob, open);
    for (const Result& r : results) {
      if (r.point->knob != knob) continue;
      Mark m = metric(r);
      if (labels && knob != "default") m.label = r.point->label;
      add(s, m);
    }
    out.push_back(std::move(s));
  }
  return out;
}

// Rings the points (x > 0, y > 0) of the panel's markers on the Pareto front, where none has
// both a lower cost and a lower error, and joins them by a dashed line; drawn under the markers.
void add_pareto_front(plot::Panel& panel) {
  std::vector<std::pair<double, double>> pts;
  for (const plot::Series& s : panel.series)
    if (s.marker != plot::Marker::kNone)
      for (std::size_t i = 0; i < s.x.size(); ++i)
        if (s.x[i] > 0 && s.y[i] > 0) pts.push_back({s.x[i], s.y[i]});
  std::sort(pts.begin(), pts.end());
  plot::Series front;
  front.color = {30, 30, 30};
  front.marker = plot::Marker::kRing;
  front.marker_size = 22;
  front.line_width = 2;
  front.dash = 8;
  double best = INFINITY;
  for (const auto& [x, y] : pts)
    if (y < best) {
      front.x.push_back(x);
      front.y.push_back(y);
      best = y;
    }
  panel.series.insert(panel.series.begin(), std::move(front));
}

plot::Panel log_panel(std::string title, std::string y_label, std::string note) {
  plot::Panel p;
  p.title = std::move(title);
  p.x = {"cost: seconds per simulated second (one core)", NAN, NAN, true};
  p.y = {std::move(y_label), NAN, NAN, true};
  p.notes = {std::move(note)};
  return p;
}

void write_figure(const fs::path& path, const std::vector<Result>& results, const Result& ref,
                  const Plan& plan, const std::string& scene, const std::string& subtitle) {
  plot::Figure fig;
  fig.title = "Accuracy against cost: saltation (" + scene + ")";
  fig.subtitle = subtitle;
  fig.width = 1700;
  fig.panel_height = 580;
  fig.columns = 2;
  for (const std::string knob :
       {"dt_fraction", "stiffness", "update_interval", "relaxation", "skin", "grid", "dilute_steps",
        "preset", "default", "reference"}) {
    plot::Series s = styled(knob, false);
    s.label = knob == "preset" ? "preset draft" : axis_title(knob);
    if (knob != "default" && knob != "reference" && knob != "preset") s.line_width = 1.5;
    fig.legend.push_back(s);
  }
  plot::Series open = styled("default", true);
  open.label = "open: bottom wall";
  open.color = {90, 90, 90};
  open.marker = plot::Marker::kCircle;
  fig.legend.push_back(open);
  const std::set<std::string> all = {"dt_fraction", "stiffness", "update_interval", "relaxation",
                                     "skin",        "grid",      "dilute_steps",    "preset",
                                     "default",     "reference"};
  const std::set<std::string> contact = {"dt_fraction", "stiffness", "skin",
                                         "preset",      "default",   "reference"};
  const double floor_flux = 1e-4;
  const plot::Guide reference_cost{ref.cost, "cost of the reference"};

  plot::Panel flux = log_panel(
      "Saturated flux: |q\u0303 \u2212 q\u0303_ref| / q\u0303_ref", "relative flux error",
      "bars: 1 sigma (block averaging, both runs); differences inside them are not resolved");
  flux.hlines = {{kFluxTolerance, "3 % (the standard preset's bound)"}};
  flux.vlines = {reference_cost};
  flux.series = series_of(
      results,
      [&](const Result& r) {
        Mark m{r.cost, std::max(std::abs(r.flux_diff), floor_flux), 0, ""};
        if (r.point->knob == "reference") m.y = NAN;
        if (std::isfinite(r.flux_diff_err) && r.flux_diff_err > 0) m.err = r.flux_diff_err;
        return m;
      },
      all);

  plot::Panel wind = log_panel("Wind profile: rms of u(y) \u2212 u_ref(y) over 0-30 D above h0",
                               "rms / u*", "time-averaged modified profile");
  wind.vlines = {reference_cost};
  wind.series = series_of(
      results,
      [&](const Result& r) {
        return Mark{r.cost, r.point->knob == "reference" ? NAN : r.wind_rms, 0, ""};
      },
      all);

  plot::Panel rest =
      log_panel("Restitution: |e / e_analytic \u2212 1|, averaged over contact phases",
                "relative restitution error",
                "filled: grain-grain, open: bottom wall (the wind knobs leave both unchanged)");
  rest.series = series_of(
      results,
      [&](const Result& r) {
        return Mark{r.cost, std::abs(r.contact->e_grain), 0, ""};
      },
      contact);
  for (plot::Series& s : series_of(
           results,
           [&](const Result& r) {
             return Mark{r.cost, std::abs(r.contact->e_wall), 0, ""};
           },
           contact, true, false))
    rest.series.push_back(std::move(s));

  plot::Panel energy =
      log_panel("Energy drift of an undamped gas (100 grains, " +
                    format("%g", plan.gas_contact_times) + " t_c)",
                "worst |dE / E|",
                "e = 1 at grains and walls, no gravity; depends on dt/t_c (and the overlap)");
  energy.series = series_of(
      results,
      [&](const Result& r) {
        return Mark{r.cost, r.contact->energy, 0, ""};
      },
      contact);
  fig.panels = {flux, wind, rest, energy};
  for (plot::Panel& p : fig.panels) add_pareto_front(p);
  if (const std::string error = plot::write_png(fig, path.string()); !error.empty())
    throw std::runtime_error(error);
}

const Result* find(const std::vector<Result>& results, const std::string& knob,
                   const std::string& label = "") {
  for (const Result& r : results)
    if (r.point->knob == knob && (label.empty() || r.point->label == label)) return &r;
  return nullptr;
}

std::string preset_knobs(const Knobs& k) {
  return "dt = t_c/" + format("%.0f", 1.0 / k.dt_fraction) +
         ", wind.update_interval = " + std::to_string(k.update_interval) +
         ", wind.grid = " + format("%g", k.grid) + " D";
}

// "dt_fraction 1/10": the grid point a preset shares its numerics with.
std::string points_label(const Point& p, const std::vector<Result>& results) {
  for (const Result& r : results)
    if (r.point->same_as < 0 && r.point->knobs.same_numerics(p.knobs) && r.point->knob != "preset")
      return r.point->knob + " " + value_text(r);
  return "same";
}

// Notes written by hand below this line of an existing accuracy.md are kept when it is rewritten.
bool within_tolerance(const Result& r) {
  return within_tolerance_of(r.flux_diff, r.flux_diff_err);
}

constexpr const char* kNotesMarker = "<!-- notes: kept when the study rewrites this file -->";

void write_markdown(const fs::path& path, const std::vector<Result>& results, const Plan& plan,
                    const StudyOptions& o, double wall_minutes, int jobs) {
  std::string notes;
  if (std::ifstream old(path); old) {
    std::stringstream text;
    text << old.rdbuf();
    const std::string all = text.str();
    const auto at = all.find(kNotesMarker);
    if (at != std::string::npos) notes = all.substr(at);
  }
  std::ofstream md(path);
  const Result& ref = *find(results, "reference");
  const Result& def = *find(results, "default");
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  md << "# Accuracy against cost\n\n"
     << "Made by `" << o.command << "` in " << format("%.1f", wall_minutes) << " min of wall time ("
     << jobs << " jobs on a " << std::thread::hardware_concurrency()
     << "-core machine shared with other work; saltation " << SALTATION_VERSION << ", " << date
     << ").\nFigure: [accuracy.png](accuracy.png); every number: [accuracy.csv](accuracy.csv).\n\n";
  md << "## What was run\n\n"
     << "- Flux and wind: `" << o.scene << "` (" << scene_description(plan, o.scene) << "), "
     << num(plan.duration) << " s per run, stationary window from " << num(plan.window_start)
     << " s; " << plan.seeds.size() << " seed(s) per point (" << plan.reference_seeds.size()
     << " for the reference); q~ is the mean over the seeds, its error bar the block-averaged "
        "errors of the seeds combined. Flux error: q~/q~_ref - 1, the error bars of both points "
        "combined. Wind error: the rms of the time-averaged u(y) minus the reference's over the "
        "profile bins 0-"
     << num(kLayer) << " D above the reference's h0, over u*.\n"
     << "- Restitution: two grains head-on at 1 m/s, and one grain on the bottom wall, each at "
     << kPhases
     << " contact-start phases within a step (as tests/core/test_contacts.cpp); "
        "e/e_analytic - 1 averaged over the phases, and the worst single collision.\n"
     << "- Energy: an undamped, gravity-free gas of 100 equal grains (e = 1) for "
     << num(plan.gas_contact_times) << " contact times; the worst |dE/E|.\n"
     << "- Cost: after each flux run, " << plan.timing_blocks
     << " short blocks of steps (at least 400) in the stationary state are timed by the CPU "
        "clock of the run's thread and the fastest is kept (the machine is shared: like "
        "bench_step's minimum, it is the speed with the least interference of other work; the "
        "CPU clock leaves out the time a thread waits for a core). **s / sim s** = that time per "
        "step / dt, "
        "**particle-steps/s** = mobile grains / that time per step, one core. The averages over "
        "the whole runs (CPU and wall time, with the other jobs and users of the machine) are in "
        "the CSV.\n"
     << "- One knob at a time around the default. The reference has the most accurate numerics "
        "within budget (`run.preset = \"reference\"`: "
     << preset_knobs(ref.point->knobs)
     << ") at the default stiffness: the stiffness is physics (the overlaps it allows change the "
        "impacts), so its axis is a sensitivity, not an error. So is T_w, the relaxation of the "
        "feedback (a model choice that keeps the coupling stable).\n\n";

  md << "## Results\n\n"
     << "| knob | value | q~ | flux vs ref | wind rms/u* | e error | e worst single | wall e error "
        "| energy drift | s / sim s | particle-steps/s |\n"
     << "|---|---|---|---|---|---|---|---|---|---|---|\n";
  auto row = [&](const Result& r, const std::string& knob, const std::string& value) {
    const ContactCheck& c = *r.contact;
    md << "| " << knob << " | " << value << " | ";
    if (r.failed) {
      md << "failed: " << r.error << " | | | | | | | | |\n";
      return;
    }
    md << format("%.4f", r.q) << " ± " << format("%.4f", r.q_err) << " | ";
    if (&r == &ref)
      md << "(reference) | – | ";
    else
      md << pct(r.flux_diff) << " ± " << pct(r.flux_diff_err, "%.1f%%") << " | " << sci(r.wind_rms)
         << " | ";
    md << pct(c.e_grain, "%+.2f%%") << " | " << pct(c.e_grain_spread, "%.1f%%") << " | "
       << pct(c.e_wall, "%+.2f%%") << " | " << sci(c.energy) << " | " << format("%.2f", r.cost)
       << " | " << format("%.3g", r.speed) << " |\n";
  };
  row(ref, "**reference**", "preset");
  row(def, "**default**", "standard");
  for (const Axis& a : axes()) {
    std::vector<const Result*> pts;
    for (const Result& r : results)
      if (r.point->knob == a.knob) pts.push_back(&r);
    if (a.knob != "preset") pts.push_back(&def);
    std::sort(pts.begin(), pts.end(), [&](const Result* x, const Result* y) {
      return knob_value(*x, a.knob) < knob_value(*y, a.knob);
    });
    for (const Result* r : pts) {
      if (r == &def)
        row(*r, a.knob, "*" + knob_text(r->point->knobs, a.knob) + " (default)*");
      else
        row(*r, a.knob, value_text(*r));
    }
  }

  // Skin: bit-identical?
  md << "\n## Skin\n\n";
  bool all_identical = true;
  std::vector<const Result*> skins;
  for (const Result& r : results)
    if (r.point->knob == "skin") {
      skins.push_back(&r);
      all_identical = all_identical && r.identical == 1;
    }
  if (!skins.empty()) {
    md << (all_identical
               ? "Every skin run reproduced the default run of the same seed bit for bit (every q~ "
                 "of the time series, hence the saturated flux, and the profiles; the collision "
                 "and "
                 "gas checks likewise): the skin is a speed knob only. "
               : "**The skin runs are not bit-identical to the default runs of the same seed** "
                 "(CSV column identical_to_default). The pair list's order follows the cell grid, "
                 "whose cell size is d_max + skin, so the contact accelerations of a grain with "
                 "several contacts are summed in another order; the round-off differs, and the "
                 "chaotic dynamics turn that into another realisation of the same flux. Their "
                 "differences from the default are therefore pure statistical scatter: a direct "
                 "measure of how well the error bars resolve a flux difference. Sorting the pair "
                 "lists by (i, j) after each build makes the result independent of the skin. ");
    md << "Speed per skin (particle-steps/s):";
    skins.push_back(&def);
    std::sort(skins.begin(), skins.end(), [](const Result* x, const Result* y) {
      return x->point->knobs.skin < y->point->knobs.skin;
    });
    for (std::size_t i = 0; i < skins.size(); ++i)
      md << (i ? ", " : " ") << format("%g", skins[i]->point->knobs.skin)
         << " D: " << format("%.3g", skins[i]->speed);
    md << ".\n";
  }

  // Presets.
  md << "\n## Presets\n\n"
     << "`run.preset = \"draft\" | \"standard\" | \"reference\"` sets the numerical knobs a scene "
        "does not give itself (an explicit key in the scene or a --set still wins). No preset is "
        "`standard`, the defaults. The stiffness and T_w stay out of the presets: they change the "
        "model. What each costs (one core, this machine) and buys:\n\n"
     << "| preset | knobs | s / sim s | particle-steps/s | speed-up vs reference | flux vs ref | "
        "wind rms/u* | e error grains / wall | energy drift |\n"
     << "|---|---|---|---|---|---|---|---|---|\n";
  const Result* draft = find(results, "preset", "draft");
  for (const auto& [name, r] : std::vector<std::pair<std::string, const Result*>>{
           {"draft", draft}, {"standard (default)", &def}, {"reference", &ref}}) {
    if (!r) continue;
    md << "| " << name << " | " << preset_knobs(r->point->knobs) << " | " << format("%.2f", r->cost)
       << " | " << format("%.3g", r->speed) << " | " << format("%.1fx", ref.cost / r->cost) << " | "
       << (r == &ref ? "(reference)" : pct(r->flux_diff) + " ± " + pct(r->flux_diff_err, "%.1f%%"))
       << " | " << (r == &ref ? "–" : sci(r->wind_rms)) << " | "
       << pct(r->contact->e_grain, "%+.2f%%") << " / " << pct(r->contact->e_wall, "%+.2f%%")
       << " | " << sci(r->contact->energy) << " |\n";
  }
  for (const Result& r : results)
    if (r.point->knob == "preset" && r.point->same_as >= 0)
      md << "\nThe " << r.point->label << " preset has the numerics of the "
         << points_label(*r.point, results) << " point, so its numbers are those runs'.\n";

  // The decision: the cheapest tested setting shown to be within the tolerance. "Shown" means
  // with its error bar: |flux difference| + its standard error <= the tolerance. A central value
  // alone would pass points whose difference the statistics cannot tell from 3%.
  md << "\n### Which setting is the default\n\n"
     << "Rule: the default is the cheapest setting whose saturated flux is within "
     << pct(kFluxTolerance, "%.0f%%") << " of the reference, counted with its error bar "
     << "(|flux vs ref| + its standard error <= " << pct(kFluxTolerance, "%.0f%%")
     << "). Numerical settings of the grid that pass, cheapest first:";
  std::vector<const Result*> ok;
  for (const Result& r : results)
    if (&r != &ref && !r.failed && r.point->knob != "stiffness" && r.point->knob != "relaxation" &&
        r.point->knob != "preset" && within_tolerance(r))
      ok.push_back(&r);
  std::sort(ok.begin(), ok.end(),
            [](const Result* x, const Result* y) { return x->cost < y->cost; });
  for (std::size_t i = 0; i < ok.size(); ++i)
    md << (i ? "; " : " ") << ok[i]->point->knob << " " << value_text(*ok[i]) << " ("
       << format("%.2f", ok[i]->cost) << " s/sim s, " << pct(ok[i]->flux_diff) << " ± "
       << pct(ok[i]->flux_diff_err, "%.1f%%") << ")";
  if (ok.empty()) md << " none";
  md << ". The stiffness and T_w axes are left out (they change the model, not its numerics).\n\n"
     << "The default: " << pct(def.flux_diff) << " ± " << pct(def.flux_diff_err, "%.1f%%") << " at "
     << format("%.2f", def.cost) << " s per simulated second ("
     << (within_tolerance(def) ? "within" : "**outside**") << " the bound).\n";
  if (!notes.empty()) md << "\n" << notes;
}

}  // namespace

// ---------------------------------------------------------------------------------------------

int run_accuracy_study(const StudyOptions& o) {
  using clock = std::chrono::steady_clock;
  const auto start = clock::now();
  const Plan plan = make_plan(o.reduced);
  std::vector<Point> points;
  try {
    points = make_points(plan, o.scene);
  } catch (const SceneError& e) {
    std::fprintf(stderr, "saltation: %s\n", e.what());
    return kExitBadInput;
  }
  std::error_code ec;
  fs::create_directories(o.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "saltation: cannot create output folder %s: %s\n", o.out_dir.c_str(),
                 ec.message().c_str());
    return kExitBadInput;
  }
  const fs::path tmp = fs::temp_directory_path() /
                       ("saltation-study-" + std::to_string(static_cast<long>(::getpid())));
  fs::create_directories(tmp);

  // Collision and gas checks, one per distinct (dt_fraction, stiffness, skin).
  std::map<std::string, ContactCheck> checks;
  for (const Point& p : points) {
    const std::string key = p.knobs.contact_key();
    if (checks.count(key)) continue;
    ContactCheck& c = checks[key];
    c.key = key;
    c.sets = {"run.dt_fraction=" + num(p.knobs.dt_fraction),
              "contact.stiffness=" + num(p.knobs.stiffness), "run.skin=" + num(p.knobs.skin)};
  }

  // Tasks, the longest first.
  struct Task {
    double estimate;
    std::function<void()> work;
    std::string name;
  };
  std::vector<Task> tasks;
  std::vector<FluxRun> runs;
  std::vector<std::pair<std::size_t, std::uint64_t>> run_ids;
  for (std::size_t i = 0; i < points.size(); ++i)
    if (points[i].same_as < 0)
      for (std::uint64_t s : points[i].seeds) run_ids.push_back({i, s});
  runs.resize(run_ids.size());
  for (std::size_t k = 0; k < run_ids.size(); ++k) {
    const auto [i, seed] = run_ids[k];
    const Point& p = points[i];
    tasks.push_back({p.estimate / static_cast<double>(p.seeds.size()),
                     [&, k, i = i, seed = seed] {
                       runs[k] = flux_run(o.scene, plan, points[i], i, seed, o.bed_cache, tmp);
                     },
                     p.knob + " " + p.label + " seed " + std::to_string(seed)});
  }
  for (auto& [key, c] : checks) {
    ContactCheck* cp = &c;
    tasks.push_back({0.1, [cp, &plan] { contact_checks(*cp, plan.gas_contact_times); },
                     "collisions and gas " + key});
  }
  std::stable_sort(tasks.begin(), tasks.end(),
                   [](const Task& a, const Task& b) { return a.estimate > b.estimate; });

  const int jobs =
      o.jobs > 0 ? o.jobs : std::max(1, static_cast<int>(std::thread::hardware_concurrency()));
  if (!o.quiet)
    std::fprintf(stderr,
                 "saltation: study accuracy%s: %zu points, %zu flux runs of %g s, %zu "
                 "collision/gas checks, %d jobs\n",
                 o.reduced ? " (reduced)" : "", points.size(), runs.size(), plan.duration,
                 checks.size(), jobs);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex print;
  auto worker = [&] {
    for (;;) {
      const std::size_t k = next++;
      if (k >= tasks.size()) return;
      const auto t0 = clock::now();
      tasks[k].work();
      const double s = std::chrono::duration<double>(clock::now() - t0).count();
      const std::size_t n = ++done;
      if (!o.quiet) {
        std::lock_guard<std::mutex> g(print);
        const double total = std::chrono::duration<double>(clock::now() - start).count();
        std::fprintf(stderr, "  [%zu/%zu] %s: %.0f s (%.1f min in all)\n", n, tasks.size(),
                     tasks[k].name.c_str(), s, total / 60);
      }
    }
  };
  std::vector<std::thread> pool;
  for (int j = 0; j < jobs; ++j) pool.emplace_back(worker);
  for (auto& t : pool) t.join();
  fs::remove_all(tmp, ec);

  // Results per point.
  std::vector<Result> results;
  for (std::size_t i = 0; i < points.size(); ++i) {
    std::vector<const FluxRun*> rs;
    const std::size_t source =
        points[i].same_as < 0 ? i : static_cast<std::size_t>(points[i].same_as);
    for (const FluxRun& r : runs)
      if (r.point == source && r.seed != 0) rs.push_back(&r);
    results.push_back(combine(points[i], rs, &checks.at(points[i].knobs.contact_key())));
  }
  Result& ref = *std::find_if(results.begin(), results.end(),
                              [](const Result& r) { return r.point->knob == "reference"; });
  const Result& def = *find(results, "default");
  for (Result& r : results) compare_to_reference(r, ref);
  compare_to_reference(ref, ref);
  for (Result& r : results) {
    if (r.point->knob != "skin") continue;
    bool same = !r.failed && !def.failed;
    for (const FluxRun* f : r.runs) {
      const FluxRun* d = nullptr;
      for (const FluxRun* g : def.runs)
        if (g->seed == f->seed) d = g;
      same = same && d && d->series == f->series && d->u == f->u;
    }
    const ContactCheck &a = *r.contact, &b = *def.contact;
    same = same && a.e_grain == b.e_grain && a.e_wall == b.e_wall && a.energy == b.energy;
    r.identical = same ? 1 : 0;
  }

  const double minutes = std::chrono::duration<double>(clock::now() - start).count() / 60;
  const fs::path out(o.out_dir);
  write_csv(out / "accuracy.csv", results);
  write_markdown(out / "accuracy.md", results, plan, o, minutes, jobs);
  try {
    write_figure(
        out / "accuracy.png", results, ref, plan, scene_description(plan, o.scene),
        "one knob at a time around the default; Pareto front: dashed, ringed; `" + o.command + "`");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation: accuracy.png: %s\n", e.what());
    return kExitFailure;
  }
  if (!o.quiet) {
    std::fprintf(stderr,
                 "saltation: study done in %.1f min; reference q~ = %.4f +- %.4f, default %+.1f%% "
                 "+- %.1f%%\n",
                 minutes, ref.q, ref.q_err, 100 * def.flux_diff, 100 * def.flux_diff_err);
    std::fprintf(stderr, "saltation: outputs in %s/ (accuracy.csv, accuracy.md, accuracy.png)\n",
                 o.out_dir.c_str());
  }
  return 0;
}

}  // namespace saltation
