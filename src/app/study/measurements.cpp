#include "app/study/measurements.h"

#include <time.h>

#include <algorithm>
#include <map>
#include <memory>
#include <mutex>
#include <random>

#include "core/bed.h"
#include "core/contacts.h"
#include "core/model.h"
#include "core/neighbors.h"
#include "core/run.h"
#include "core/scene.h"
#include "core/world.h"

namespace saltation::study {

namespace fs = std::filesystem;

namespace {

double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

// Settling a bed is costly: runs that ask for the same bed wait for the first to settle it.
std::mutex& bed_lock(const std::string& key) {
  static std::mutex guard;
  static std::map<std::string, std::unique_ptr<std::mutex>> locks;
  std::lock_guard<std::mutex> g(guard);
  auto& m = locks[key];
  if (!m) m = std::make_unique<std::mutex>();
  return *m;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Flux runs.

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

SceneContacts SceneContacts::of(const Scene& scene) {
  SceneContacts c;
  c.d_mean = scene.grains.d_mean;
  c.sets = {"grains.density=" + num(scene.grains.density),
            std::string("contact.damping=") +
                (scene.contact.damping == Damping::kFull ? "full" : "normal"),
            std::string("contact.mass=") +
                (scene.contact.mass == ContactMass::kReduced ? "reduced" : "own")};
  // Without them the scene takes the paper's damping ratios, which an e would replace.
  if (scene.contact.restitution)
    c.restitutions.push_back("contact.restitution=" + num(*scene.contact.restitution));
  if (scene.contact.wall_restitution)
    c.restitutions.push_back("contact.wall_restitution=" + num(*scene.contact.wall_restitution));
  return c;
}

namespace {

constexpr double kBox = 40;  // D_mean, the collision and gas box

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
  const double d = c.scene.d_mean, v = 1.0;
  const std::vector<std::string> sets = with(with(c.scene.sets, c.scene.restitutions), c.sets);
  const Scene base = parse_scene(box_toml(d), "collision.toml", sets);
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
    const Scene scene = parse_scene(toml, "collision.toml", sets);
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
  const double d = c.scene.d_mean;
  const Scene scene =
      parse_scene(box_toml(d) + "[contact]\nrestitution = 1\nwall_restitution = 1\n", "gas.toml",
                  with(with({"grains.d_sigma=0"}, c.scene.sets), c.sets));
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

}  // namespace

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

}  // namespace saltation::study
