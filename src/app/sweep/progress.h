// What a sweep says while it runs: a line per run as it ends, and the progress line
// "sweep NAME: n/m done, k running, l left; T elapsed, about E left" (rewritten in place on a
// terminal, else printed anew every time).
#pragma once

#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "app/sweep/run_list.h"

namespace saltation::sweep {

/// "45 s", "12 min", "3.5 h"; "?" for a negative or unknown time.
std::string duration_text(double seconds);

/// A finished run in a line: "down theta=0.05 seed=1: q~ = ... +- ..., kept going (12.3 s)".
std::string run_line(const RunSpec& r, const nlohmann::json& summary);

/// The shared state of a sweep's workers (one slot each), and its progress line. Safe to call
/// from every worker; prints nothing when quiet.
class Board {
 public:
  Board(std::string name, int total, int skipped, int jobs, bool tty, bool quiet,
        std::FILE* out = stderr);

  /// Simulated seconds of the runs still to start.
  void set_planned(double seconds) { planned_left_ = seconds; }
  void started(int slot, double duration);
  void progress(int slot, double t);
  void finished(int slot, const std::string& line, double sim, double wall, bool failed);
  /// The run was another process's (a second sweep into the same folder): not run here.
  void left_to_another(int slot, const std::string& line);
  /// The run was stopped by a signal before its end: not kept as a run; a restart goes on from
  /// its checkpoint, or makes it again without one.
  void abandoned(int slot, const std::string& line, bool checkpointed);
  /// The progress line, now.
  void print();
  int done() const { return done_; }
  const std::vector<std::string>& abandoned() const { return abandoned_; }
  int others() const { return others_; }
  int failed() const { return failed_; }
  bool tty() const { return tty_; }

 private:
  struct Slot {
    bool busy = false;
    double t = 0, duration = 0;
    std::chrono::steady_clock::time_point start;
  };
  void print_locked();

  std::mutex mutex_;
  std::string name_;
  int total_, skipped_, jobs_;
  bool tty_, quiet_;
  std::FILE* out_;
  std::chrono::steady_clock::time_point start_;
  std::vector<Slot> slots_;
  int done_ = 0, failed_ = 0, others_ = 0;
  std::vector<std::string> abandoned_;  // runs a signal stopped ("<run> (checkpointed)")
  double sim_done_ = 0, wall_done_ = 0, planned_left_ = 0;
};

}  // namespace saltation::sweep
