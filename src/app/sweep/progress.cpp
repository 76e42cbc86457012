#include "app/sweep/progress.h"

#include <algorithm>
#include <cmath>

#include "app/sweep/run_folder.h"
#include "core/text.h"

namespace saltation::sweep {

std::string duration_text(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "?";
  if (s < 120)
    std::snprintf(buf, sizeof buf, "%.0f s", s);
  else if (s < 7200)
    std::snprintf(buf, sizeof buf, "%.0f min", s / 60);
  else
    std::snprintf(buf, sizeof buf, "%.1f h", s / 3600);
  return buf;
}

std::string run_line(const RunSpec& r, const nlohmann::json& s) {
  char buf[512];
  const auto& sat = s["saturated_flux"];
  std::string what;
  if (s.value("status", "ok") != "ok")
    what = "FAILED: " + s.value("error", std::string("?"));
  else if (s.value("settled", false))
    what = "the flux stopped at t = " +
           shortest(std::round((s["settling_time"].get<double>() - r.t_target) * 1000) / 1000) +
           " s";
  else
    what = "kept going";
  std::snprintf(buf, sizeof buf, "%s theta=%s seed=%llu: q~ = %.4g +- %.2g, %s (%.1f s)",
                r.branch.c_str(), shortest(r.theta).c_str(),
                static_cast<unsigned long long>(r.seed), json_number(sat, "q_tilde"),
                json_number(sat, "error"), what.c_str(), json_number(s, "wall_seconds"));
  return buf;
}

Board::Board(std::string name, int total, int skipped, int jobs, bool tty, bool quiet,
             std::FILE* out)
    : name_(std::move(name)),
      total_(total),
      skipped_(skipped),
      jobs_(jobs),
      tty_(tty),
      quiet_(quiet),
      out_(out),
      start_(std::chrono::steady_clock::now()) {}

void Board::started(int slot, double duration) {
  std::lock_guard lock(mutex_);
  slots_.resize(std::max<std::size_t>(slots_.size(), static_cast<std::size_t>(slot) + 1));
  slots_[slot] = {true, 0, duration, std::chrono::steady_clock::now()};
  planned_left_ -= duration;
}

void Board::progress(int slot, double t) {
  std::lock_guard lock(mutex_);
  slots_[slot].t = t;
}

void Board::finished(int slot, const std::string& line, double sim, double wall, bool failed) {
  std::lock_guard lock(mutex_);
  slots_[slot].busy = false;
  ++done_;
  failed_ += failed;
  sim_done_ += sim;
  wall_done_ += wall;
  if (!quiet_) {
    if (tty_) std::fputs("\r\033[K", out_);
    std::fprintf(out_, "  %s\n", line.c_str());
    print_locked();
  }
}

void Board::left_to_another(int slot, const std::string& line) {
  std::lock_guard lock(mutex_);
  slots_[slot].busy = false;
  ++others_;
  if (!quiet_) {
    if (tty_) std::fputs("\r\033[K", out_);
    std::fprintf(out_, "  %s\n", line.c_str());
  }
}

void Board::abandoned(int slot, const std::string& line, bool checkpointed) {
  std::lock_guard lock(mutex_);
  slots_[slot].busy = false;
  abandoned_.push_back(checkpointed ? line + " (checkpointed)" : line);
  if (!quiet_) {
    if (tty_) std::fputs("\r\033[K", out_);
    std::fprintf(out_, "  %s: stopped before its end, %s\n", line.c_str(),
                 checkpointed ? "its state checkpointed" : "not kept");
  }
}

void Board::print() {
  std::lock_guard lock(mutex_);
  if (!quiet_) print_locked();
}

void Board::print_locked() {
  const auto now = std::chrono::steady_clock::now();
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  int running = 0;
  double sim = sim_done_, wall = wall_done_, left = planned_left_;
  for (const Slot& s : slots_) {
    if (!s.busy) continue;
    ++running;
    sim += s.t;
    wall += std::chrono::duration<double>(now - s.start).count();
    left += std::max(0.0, s.duration - s.t);
  }
  const int to_go = total_ - skipped_ - done_ - others_ - running;
  const double rate = sim > 0 ? wall / sim : kNaN;  // wall s per simulated s, per run
  const int lanes = std::max(1, std::min(jobs_, to_go + running));
  const double eta = running + to_go == 0 ? 0 : rate * left / lanes;
  std::fprintf(out_, "%ssweep %s: %d/%d done%s, %d running, %d left; %s elapsed, about %s left%s",
               tty_ ? "\r\033[K" : "", name_.c_str(), done_ + skipped_, total_,
               skipped_ ? (" (" + std::to_string(skipped_) + " before)").c_str() : "", running,
               to_go, duration_text(elapsed).c_str(), duration_text(eta).c_str(), tty_ ? "" : "\n");
  std::fflush(out_);
}

}  // namespace saltation::sweep
