#include "app/sweep/make_run.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <system_error>

#include "app/analysis/lifetime.h"
#include "app/live/terminal.h"
#include "app/sweep/locks.h"
#include "app/sweep/run_folder.h"
#include "core/atomic_file.h"
#include "core/provenance.h"
#include "core/run.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

namespace {

// What the run was, and its state when the target theta was reached: its run.json.
nlohmann::json run_info(const Plan& plan, const RunSpec& r, const std::string& scene_print,
                        const Run& run) {
  nlohmann::json info = {{"identity", r.identity()},
                         {"branch", r.branch},
                         {"theta", r.theta},
                         {"seed", r.seed},
                         {"index", r.index},
                         {"t_target", r.t_target},
                         {"plan", plan.name},
                         {"scene", fs::absolute(plan.scene).lexically_normal().string()},
                         {"scene_fingerprint", scene_print},
                         {"pid", ::getpid()}};
  for (const Sample& s : run.recorder().samples())
    if (s.t + 0.5 * run.model().dt >= r.t_target) {
      info["q_tilde_at_target"] = s.q_tilde;
      info["airborne_at_target"] = s.airborne;
      break;
    }
  // How much of the stationary window the flux flowed: lift keeps a grain or two hopping
  // on a bed at rest (never "stopped"), perturbations make short bursts; neither is
  // saltation.
  int window = 0, flowing = 0;
  for (const Sample& s : run.recorder().samples())
    if (s.t + 0.5 * run.model().dt >= run.recorder().window_start()) {
      ++window;
      flowing += std::abs(s.q_tilde) >= run.model().measure.stop_flux;
    }
  info["flowing_fraction"] = window > 0 ? static_cast<double>(flowing) / window : kNaN;
  // The lifetime at the target and the live flux, so that run.json and summary.json alone
  // are a finished run (the time series need not be kept to merge it).
  info["lifetime"] = lifetime_json(
      run_lifetime(run.recorder().samples(), r.t_target, run.model().measure.stop_flux));
  return info;
}

}  // namespace

fs::path checkpoint_file(const fs::path& dir, const RunSpec& r) {
  return (dir / r.rel).string() + ".checkpoint";
}

std::string checkpoint_tag(const Plan& plan, const RunSpec& r) {
  return r.rel + " of " + plan.name + " (scene " + fingerprint_hex(plan.scene_text) + ")";
}

fs::path hold_file(const fs::path& dir, const RunSpec& r) {
  return dir / "holds" / ("hold-" + fingerprint_hex(r.hold_key()) + ".state");
}

std::string hold_tag(const Plan& plan, const RunSpec& r) {
  return "the hold of " + plan.name + " (scene " + fingerprint_hex(plan.scene_text) +
         ") ending at " + r.hold_key();  // the ramp's start and every override (the seed too)
}

std::shared_ptr<const RunState> RunMaker::hold_of(const RunSpec& r, const Run& run) {
  {
    const std::lock_guard<std::mutex> lock(holds_mutex_);
    if (const auto it = holds_.find(r.hold_key()); it != holds_.end()) return it->second;
  }
  std::error_code ec;
  const fs::path file = hold_file(dir_, r);
  if (checkpoint_every_ <= 0 || !fs::exists(file, ec)) return nullptr;
  RunState state{run.world(), run.recorder(), 0, 0, 0, ""};
  if (const std::string why_not = load_state(file.string(), hold_tag(plan_, r), state);
      !why_not.empty()) {
    if (!quiet_)
      std::fprintf(stderr, "saltation sweep: %s makes its hold itself: %s\n", r.rel.c_str(),
                   why_not.c_str());
    return nullptr;
  }
  const std::lock_guard<std::mutex> lock(holds_mutex_);
  return holds_.emplace(r.hold_key(), std::make_shared<const RunState>(std::move(state)))
      .first->second;
}

void RunMaker::keep_hold(const RunSpec& r, RunState state) {
  state.origin = r.rel;
  if (checkpoint_every_ > 0) {
    // Without its file the hold still serves this process: a full disk costs the run nothing.
    try {
      const fs::path file = hold_file(dir_, r);
      fs::create_directories(file.parent_path());
      save_state(state, file.string(), hold_tag(plan_, r));
    } catch (const std::exception& e) {
      if (!quiet_)
        std::fprintf(stderr, "saltation sweep: the hold of %s is not kept on disk: %s\n",
                     r.rel.c_str(), e.what());
    }
  }
  const std::lock_guard<std::mutex> lock(holds_mutex_);
  holds_.emplace(r.hold_key(), std::make_shared<const RunState>(std::move(state)));
}

RunMaker::RunMaker(const Plan& plan, fs::path dir, std::string bed_cache, bool quiet, Board& board,
                   double checkpoint_every)
    : plan_(plan),
      dir_(std::move(dir)),
      cache_(std::move(bed_cache)),
      scene_print_(fingerprint_hex(plan.scene_text)),
      quiet_(quiet),
      board_(board),
      checkpoint_every_(checkpoint_every) {}

void RunMaker::make(const RunSpec& r, int slot) {
  if (term::pending_signal() != 0) return;  // no new run once a signal asked the sweep to end
  const fs::path final_dir = dir_ / r.rel;
  const fs::path tmp = final_dir.string() + temporary_suffix();
  const fs::path checkpoint = checkpoint_file(dir_, r);
  board_.started(slot, r.duration);
  try {
    const RunClaim claim(final_dir);
    if (!claim.held() || read_record(final_dir).state == RunRecord::kFinished) {
      board_.left_to_another(slot, r.rel + ": made by another sweep into this folder");
      return;
    }
    remove_stale(final_dir);
    fs::remove_all(tmp);
    fs::create_directories(tmp);
    const Scene scene = scene_for(plan_, r);
    std::unique_ptr<Run> run;
    {
      BedLock lock(cache_, scene);
      RunOptions opt;
      opt.bed_cache = cache_;
      run = std::make_unique<Run>(scene, opt);
    }
    if (!quiet_ && !run->warnings().empty() && !warned_.exchange(true))
      for (const auto& w : run->warnings())
        std::fprintf(stderr, "saltation sweep: warning: %s\n", w.c_str());
    // Where a killed sweep left this run, if it was this build making this run of this plan.
    bool restored = false;
    if (checkpoint_every_ > 0 && !scene.output.grains) {
      const std::string tag = checkpoint_tag(plan_, r);
      run->checkpoint_to(checkpoint.string(), tag, checkpoint_every_);
      if (std::error_code ec; fs::exists(checkpoint, ec)) {
        const std::string why_not = run->restore_checkpoint(checkpoint.string(), tag);
        restored = why_not.empty();
        if (!restored && !quiet_)
          std::fprintf(stderr, "saltation sweep: %s made from its start: %s\n", r.rel.c_str(),
                       why_not.c_str());
      }
    }
    const bool hold = shares_hold(r, scene);
    const std::shared_ptr<const RunState> held = hold && !restored ? hold_of(r, *run) : nullptr;
    if (held)
      run->resume(*held);
    else if (hold && run->world().time() < r.hold_end())  // kept (and on disk) as soon as made
      run->keep_state_at(r.hold_end(), [&](const RunState& s) { keep_hold(r, s); });
    run->stop_when([] { return term::pending_signal() != 0; });
    const nlohmann::json summary =
        run->execute(tmp.string(), {}, [&](const Progress& p) { board_.progress(slot, p.t); });
    if (run->interrupted()) {  // half a run is no finished run (but its checkpoint is kept)
      fs::remove_all(tmp);
      board_.abandoned(slot, r.rel, checkpoint_every_ > 0 && fs::exists(checkpoint));
      return;
    }
    write_file_atomically((tmp / "run.json").string(),
                          run_info(plan_, r, scene_print_, *run).dump(2) + "\n");
    // What is in the way is no finished run (this process holds the claim, and found none):
    // a damaged one, set aside rather than deleted.
    if (std::error_code in_the_way; fs::exists(final_dir, in_the_way)) {
      const fs::path aside = set_aside(final_dir);
      if (!quiet_)
        std::fprintf(stderr, "saltation sweep: %s set aside as %s\n", final_dir.c_str(),
                     aside.filename().c_str());
    }
    std::error_code rename_error;
    fs::rename(tmp, final_dir, rename_error);
    if (rename_error)
      throw std::runtime_error("cannot move the finished run into " + final_dir.string() + ": " +
                               rename_error.message());
    fs::remove(checkpoint, rename_error);  // the run is whole: its checkpoint has served
    board_.finished(slot, run_line(r, summary), summary.value("t_end", 0.0),
                    summary.value("wall_seconds", 0.0), run->failed());
  } catch (const std::exception& e) {
    ++errors_;
    std::error_code ignore;
    fs::remove_all(tmp, ignore);
    board_.finished(slot, r.rel + ": " + e.what(), 0, 0, true);
  }
}

}  // namespace saltation::sweep
