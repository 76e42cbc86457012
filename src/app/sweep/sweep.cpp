#include "app/sweep/sweep.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string>
#include <thread>

#include "app/live/terminal.h"
#include "app/sweep/make_run.h"
#include "app/sweep/progress.h"
#include "app/sweep/resume.h"
#include "app/sweep/run_folder.h"
#include "app/util/work_pool.h"
#include "core/atomic_file.h"
#include "core/bed.h"
#include "core/errors.h"
#include "core/model.h"
#include "core/provenance.h"
#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

namespace {

// What a run costs: its mobile grains times its steps from time `from` (its checkpoint's, or 0).
// The cost of a step grows about in proportion to the grains, so a 2000 D box costs 4x a 500 D
// one. A run that goes on from a hold made already (`made` holds their keys: by a run before it,
// or kept on disk) does not make its steps again.
double planned_particle_steps(const Plan& plan, const RunSpec& run, double from,
                              std::set<std::string>& made) {
  const Scene scene = scene_for(plan, run);
  const bool shared =
      shares_hold(run, scene) && from < run.hold_end() && !made.insert(run.hold_key()).second;
  const double t = run.duration - std::max(from, shared ? run.hold_end() : 0.0);
  return mobile_grain_count(scene) * t / resolve_model(scene).dt;
}

// `--list`: the shard's runs, which are finished (or checkpointed, and how far), and the time
// still to run at `rate` particle-steps per second and job.
int list_runs(const Plan& plan, const Survey& survey, const fs::path& dir, int jobs_option,
              double rate) {
  double total = 0, steps = 0;
  std::set<std::string> holds;  // made by a run to run before, or on disk
  // Checkpoints and holds on disk, by whichever build wrote them (the build of the sweep that will
  // go on from them, which need not be this one).
  for (const RunSpec* r : survey.todo) {
    const auto hold =
        r->hold_key().empty() ? std::nullopt : read_state_header(hold_file(dir, *r).string());
    if (hold && hold->tag == hold_tag(plan, *r)) holds.insert(r->hold_key());
  }
  for (const RunSpec* r : survey.mine) {
    const bool done = std::find(survey.todo.begin(), survey.todo.end(), r) == survey.todo.end();
    auto checkpoint = done ? std::nullopt : read_state_header(checkpoint_file(dir, *r).string());
    if (checkpoint && checkpoint->tag != checkpoint_tag(plan, *r)) checkpoint.reset();
    std::string note;
    if (checkpoint)
      note = " (checkpointed at t = " + format("%.2f", checkpoint->t) + " s" +
             (checkpoint->commit != provenance().commit ? " by build " + checkpoint->commit : "") +
             ")";
    std::printf("%4d  %-8s %s  %s s%s\n", r->index, done ? "finished" : "to run", r->rel.c_str(),
                shortest(r->duration).c_str(), note.c_str());
    total += r->duration;
    if (!done) steps += planned_particle_steps(plan, *r, checkpoint ? checkpoint->t : 0.0, holds);
  }
  const int jobs =
      jobs_option > 0 ? jobs_option : std::max(1u, std::thread::hardware_concurrency());
  std::printf(
      "%zu runs (%d finished), %.6g simulated seconds (%.6g still to run, %.3g particle-steps); "
      "at %.3g particle-steps/s: %s on one core, %s on %d\n",
      survey.mine.size(), survey.skipped, total, survey.planned, steps, rate,
      duration_text(steps / rate).c_str(), duration_text(steps / rate / jobs).c_str(), jobs);
  return 0;
}

// DIR/sweep.json (what the sweep is, and the plan's figure choices for merge) and a copy of the
// plan as it was read.
void write_sweep_record(const fs::path& dir, const Plan& plan, std::size_t runs,
                        const std::vector<std::string>& sets) {
  nlohmann::json sj;
  sj["plan"] = fs::absolute(plan.path).lexically_normal().string();
  sj["name"] = plan.name;
  sj["scene"] = fs::absolute(plan.scene).lexically_normal().string();
  sj["runs"] = runs;
  sj["branches"] = plan.branches;
  sj["shields"] = plan.shields;
  sj["seeds"] = plan.seeds;
  sj["duration"] = plan.duration;
  sj["sets"] = sets;
  sj["fig2"] = nlohmann::json::array();
  for (const Fig2Pick& p : plan.fig2)
    sj["fig2"].push_back({{"branch", p.branch}, {"theta", p.theta}, {"seed", p.seed}});
  if (std::isfinite(plan.zoom_min)) sj["zoom"] = {plan.zoom_min, plan.zoom_max};
  write_file_atomically((dir / "sweep.json").string(), sj.dump(2) + "\n");
  std::ifstream in(plan.path);
  std::stringstream text;
  text << in.rdbuf();
  write_file_atomically((dir / "plan.toml").string(), text.str());
}

// A signal ended the sweep: said even with --quiet, what the folder holds now and how to go on.
// Returns the exit status of a process the signal ended (128 + its number).
int report_interruption(int signal, const Plan& plan, const Survey& survey, const fs::path& dir,
                        const Board& board) {
  int finished = 0;
  for (const RunSpec* r : survey.mine)
    finished += read_record(dir / r->rel).state == RunRecord::kFinished;
  std::fprintf(stderr,
               "saltation sweep %s: %s: kept %d finished run%s of %zu in %s; %zu stopped under "
               "way%s; the same command resumes\n",
               plan.name.c_str(), term::signal_name(signal).c_str(), finished,
               finished == 1 ? "" : "s", survey.mine.size(), dir.c_str(), board.abandoned().size(),
               board.abandoned().empty() ? "" : (": " + join(board.abandoned())).c_str());
  return 128 + signal;
}

// The whole plan finished (not just this shard's part): merge and draw. Else say how to merge.
void merge_when_complete(const std::vector<RunSpec>& runs, const fs::path& dir, bool merge,
                         bool quiet) {
  int finished = 0;
  for (const RunSpec& r : runs) finished += fs::exists(dir / r.rel / "summary.json");
  std::error_code ec;
  if (finished == static_cast<int>(runs.size())) fs::remove_all(dir / "holds", ec);  // served
  if (finished == static_cast<int>(runs.size()) && merge) {
    try {
      merge_runs({dir.string()}, dir.string(), quiet);
      FigureOptions o = figure_options(dir.string());
      o.quiet = quiet;
      make_figures(dir.string(), o);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "saltation sweep: merge: %s\n", e.what());
    }
  } else if (!quiet && finished < static_cast<int>(runs.size())) {
    std::fprintf(
        stderr,
        "saltation sweep: %d of %zu runs of the plan are finished in %s; merge the shards with "
        "`saltation merge DIR...`\n",
        finished, runs.size(), dir.c_str());
  }
}

}  // namespace

SweepCommands::SweepCommands(CLI::App& app) {
  bed_cache_ = default_bed_cache();
  sweep_ = app.add_subcommand(
      "sweep", "Run a plan's sweep over Shields numbers, branches and seeds (Fig. 2-3)");
  sweep_->add_option("plan", plan_, "Plan file (TOML), e.g. assets/plans/reduced.toml")->required();
  sweep_->add_option("--out", out_, "Sweep folder (default: out/sweep/<plan name>/)");
  sweep_->add_option("-j,--jobs", jobs_,
                     "Runs at a time, one per thread (default: hardware threads)");
  sweep_->add_option("--shard", shard_,
                     "i/N: take runs i, i+N, i+2N, ... of the plan (0 <= i < N)");
  sweep_->add_option("--set", sets_,
                     "Override a scene key in every run, after the plan's own (repeatable)");
  sweep_->add_option(
      "--bed-cache", bed_cache_,
      "Folder of settled beds (default: $SALTATION_BED_CACHE or ~/.cache/saltation/beds)");
  sweep_->add_flag("--no-bed-cache", no_bed_cache_, "Settle every bed anew");
  sweep_
      ->add_option("--checkpoint-every", checkpoint_every_,
                   "Seconds of wall time between a run's checkpoints, from which a killed sweep "
                   "goes on (default 600; 0: none)")
      ->check(CLI::NonNegativeNumber);
  sweep_->add_flag("--list", list_,
                   "List the runs (and which are finished) and the planned time; run nothing");
  sweep_
      ->add_option("--rate", rate_,
                   "For --list: particle-steps per second of one job (default 3e7, a quiet "
                   "core of the machine the README measures; runs that stop below the onset "
                   "end sooner than planned)")
      ->check(CLI::PositiveNumber);
  sweep_->add_flag("--no-merge", no_merge_,
                   "Do not merge and draw the figures when the whole plan is finished");
  sweep_->add_flag("-q,--quiet", quiet_, "Print only errors");

  merge_ = app.add_subcommand(
      "merge", "Gather the finished runs of sweep folders into results.csv and draw the figures");
  merge_->add_option("dirs", dirs_, "Sweep folders (the same run found twice counts once)")
      ->required();
  merge_->add_option("--out", merge_out_,
                     "Folder of results.csv and figures/ (default: the first sweep folder)");
  merge_->add_flag("--no-figures", no_figures_, "Only write results.csv");
  merge_->add_flag("--no-png", no_png_, "Figures: the CSVs and fits only, no PNGs");
  merge_->add_flag("-q,--quiet", quiet_, "Print only errors");

  figures_ = app.add_subcommand(
      "figures", "Draw Fig. 2, 3a, 3b, 3c (PNG + CSV) and the fits from DIR/results.csv");
  figures_->add_option("dir", figures_dir_, "Folder with results.csv (a merged sweep)")->required();
  figures_->add_option("--out", figures_out_, "Folder of the figures (default: DIR/figures)");
  figures_->add_flag("--force", force_,
                     "Write into a folder that holds committed files (default: refuse)");
  figures_->add_flag("--no-png", no_png_, "The CSVs and fits only, no PNGs");
  figures_->add_flag("-q,--quiet", quiet_, "Print only errors");
}

int SweepCommands::execute() const {
  if (sweep_->parsed()) return sweep();
  if (merge_->parsed()) return merge();
  if (figures_->parsed()) return figures();
  return -1;
}

int SweepCommands::figures() const {
  FigureOptions o = figure_options(figures_dir_);
  o.png = !no_png_;
  o.quiet = quiet_;
  o.out = figures_out_.empty() ? (fs::path(figures_dir_) / "figures").string() : figures_out_;
  // A redraw from the committed results (whose run folders are not committed) would replace the
  // committed figures with fewer rows: only when asked.
  if (!force_ && holds_committed_files(o.out)) {
    std::fprintf(stderr,
                 "saltation figures: %s holds committed files; draw elsewhere with --out OUT, or "
                 "replace them with --force\n",
                 o.out.c_str());
    return kExitBadInput;
  }
  return make_figures(figures_dir_, o);
}

int SweepCommands::merge() const {
  const std::string out = merge_out_.empty() ? dirs_.front() : merge_out_;
  // Nothing to merge is a mistake (a typo in a folder), not an empty result: no folder is made.
  std::error_code ec;
  if (std::none_of(dirs_.begin(), dirs_.end(), [&](const std::string& d) {
        return fs::is_directory(fs::path(d) / "runs", ec);
      })) {
    std::fprintf(stderr, "saltation merge: no sweep folder among %s (none has a runs/ folder)\n",
                 dirs_.size() == 1 ? dirs_.front().c_str() : "the folders given");
    return kExitBadInput;
  }
  try {
    merge_runs(dirs_, out, quiet_);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "saltation merge: %s\n", e.what());
    return exit_status(e);
  }
  if (no_figures_) return 0;
  FigureOptions o = figure_options(out);
  o.png = !no_png_;
  o.quiet = quiet_;
  return make_figures(out, o);
}

int SweepCommands::sweep() const {
  Shard shard;
  if (!parse_shard(shard_, shard)) {
    std::fprintf(stderr,
                 "saltation sweep: --shard: expected i/N with 0 <= i < N <= 1000000 (got %s)\n",
                 shard_.c_str());
    return kExitBadInput;
  }
  Plan plan;
  std::vector<RunSpec> runs;
  try {
    plan = load_plan(plan_);
    runs = expand(plan, sets_);
    // Every run's scene must be good before anything starts.
    for (const RunSpec& r : runs) resolve_model(scene_for(plan, r));
  } catch (const InputError& e) {  // the plan, or a run's scene
    std::fprintf(stderr, "saltation sweep: %s\n", e.what());
    return kExitBadInput;
  }
  const fs::path dir = out_.empty() ? fs::path("out") / "sweep" / plan.name : fs::path(out_);

  Survey survey;
  if (const int status = survey_runs(plan, runs, shard, dir, quiet_, survey); status != kExitOk)
    return status;
  if (list_) return list_runs(plan, survey, dir, jobs_, rate_);

  std::error_code ec;
  fs::create_directories(dir / "runs", ec);
  if (ec) {
    std::fprintf(stderr, "saltation sweep: cannot create %s: %s\n", dir.c_str(),
                 ec.message().c_str());
    return kExitFailure;
  }
  write_sweep_record(dir, plan, runs.size(), sets_);

  const int jobs = std::max(
      1,
      std::min<int>(
          jobs_ > 0 ? jobs_ : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())),
          static_cast<int>(survey.todo.size())));
  const bool tty = isatty(STDERR_FILENO) && !quiet_;
  if (!quiet_) {
    std::fprintf(
        stderr,
        "saltation sweep %s: %zu runs in %s%s; %d finished before, %zu to run on %d thread%s\n",
        plan.name.c_str(), survey.mine.size(), dir.c_str(),
        shard.count > 1 ? (" (shard " + shard_ + " of " + std::to_string(runs.size()) + ")").c_str()
                        : "",
        survey.skipped, survey.todo.size(), jobs, jobs == 1 ? "" : "s");
  }
  // Ctrl-C or SIGTERM ends the sweep between steps: finished runs stay, runs under way are
  // stopped and checkpointed (a restart goes on from there); a second one leaves at once.
  term::install_signal_handlers();
  Board board(plan.name, static_cast<int>(survey.mine.size()), survey.skipped, jobs, tty, quiet_);
  board.set_planned(survey.planned);
  RunMaker maker(plan, dir, no_bed_cache_ ? "" : bed_cache_, quiet_, board, checkpoint_every_);
  // The board is printed every second on a terminal, else every minute, while the runs go on.
  const auto every = tty ? std::chrono::seconds(1) : std::chrono::seconds(60);
  run_jobs(
      survey.todo.size(), jobs, [&](std::size_t k, int slot) { maker.make(*survey.todo[k], slot); },
      Ticker{every, [&] { board.print(); }});
  if (tty) std::fputc('\n', stderr);
  if (const int signal = term::pending_signal())
    return report_interruption(signal, plan, survey, dir, board);
  // The runs are over: from here (merge, figures, all written atomically) a signal ends the
  // process as it would have without the handlers.
  for (const int s : {SIGINT, SIGTERM}) std::signal(s, SIG_DFL);
  if (!quiet_)
    std::fprintf(stderr, "saltation sweep %s: ran %d run%s (%d failed), %d finished before%s\n",
                 plan.name.c_str(), board.done(), board.done() == 1 ? "" : "s", board.failed(),
                 survey.skipped,
                 board.others() > 0
                     ? (", " + std::to_string(board.others()) + " made by another sweep").c_str()
                     : "");
  merge_when_complete(runs, dir, !no_merge_, quiet_);
  if (maker.errors() > 0) return kExitFailure;
  return board.failed() > 0 ? kExitNumerical : kExitOk;
}

}  // namespace saltation::sweep
