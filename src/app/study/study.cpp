// The accuracy study (see study.h): its grid (grid.h), the measurements at every point
// (measurements.h) run as jobs of the work pool (util/work_pool.h), the longest first, then the
// results (results.h) into the tables (report.h) and the figure (figure.h). Everything runs in
// this process through the core API.
#include "app/study/study.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <mutex>
#include <thread>

#include "app/study/figure.h"
#include "app/study/grid.h"
#include "app/study/measurements.h"
#include "app/study/report.h"
#include "app/study/results.h"
#include "app/util/work_pool.h"
#include "core/errors.h"
#include "core/scene.h"

namespace saltation {

namespace fs = std::filesystem;

int run_accuracy_study(const StudyOptions& o) {
  using namespace study;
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

  // Collision and gas checks with the scene's grains and contact law, one per distinct
  // (dt_fraction, stiffness, skin, calibrate_damping).
  const SceneContacts scene_contacts = SceneContacts::of(load_scene(o.scene, plan.common));
  std::map<std::string, ContactCheck> checks;
  for (const Point& p : points) {
    const std::string key = p.knobs.contact_key();
    if (checks.count(key)) continue;
    ContactCheck& c = checks[key];
    c.key = key;
    c.scene = scene_contacts;
    c.sets = {
        "run.dt_fraction=" + num(p.knobs.dt_fraction),
        "contact.stiffness=" + num(p.knobs.stiffness), "run.skin=" + num(p.knobs.skin),
        std::string("run.calibrate_damping=") + (p.knobs.calibrate_damping ? "true" : "false")};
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
  std::atomic<std::size_t> done{0};
  std::mutex print;
  run_jobs(tasks.size(), jobs, [&](std::size_t k, int) {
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
  });
  fs::remove_all(tmp, ec);

  const std::vector<Result> results = results_of(points, runs, checks);
  const Result& ref = *find_result(results, "reference");
  const Result& def = *find_result(results, "default");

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
