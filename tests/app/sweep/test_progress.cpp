// What a sweep prints while it runs: the durations of its estimates, a finished run's line, and
// the progress line with its counts, on a terminal (rewritten in place) or a log (a line each).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>

#include "app/sweep/progress.h"

using namespace saltation::sweep;

namespace {

// Everything the board wrote into `f` so far.
std::string text_of(std::FILE* f) {
  std::fflush(f);
  std::rewind(f);
  std::string s;
  for (int c; (c = std::fgetc(f)) != EOF;) s += static_cast<char>(c);
  return s;
}

RunSpec run(const std::string& branch, double theta, std::uint64_t seed, double t_target) {
  RunSpec r;
  r.branch = branch;
  r.theta = theta;
  r.seed = seed;
  r.t_target = t_target;
  return r;
}

}  // namespace

TEST(SweepProgress, DurationsReadAsSecondsMinutesOrHours) {
  EXPECT_EQ(duration_text(0), "0 s");
  EXPECT_EQ(duration_text(119), "119 s");
  EXPECT_EQ(duration_text(120), "2 min");
  EXPECT_EQ(duration_text(7199), "120 min");
  EXPECT_EQ(duration_text(7200), "2.0 h");
  EXPECT_EQ(duration_text(-1), "?");
  EXPECT_EQ(duration_text(std::nan("")), "?");
  EXPECT_EQ(duration_text(INFINITY), "?");
}

TEST(SweepProgress, ARunsLineSaysWhatItsFluxDid) {
  nlohmann::json s = {{"status", "ok"},
                      {"settled", true},
                      {"settling_time", 2.5004},
                      {"saturated_flux", {{"q_tilde", 0.01234}, {"error", 0.0005}}},
                      {"wall_seconds", 12.34}};
  EXPECT_EQ(run_line(run("down", 0.05, 2, 1.0), s),
            "down theta=0.05 seed=2: q~ = 0.01234 +- 0.0005, the flux stopped at t = 1.5 s "
            "(12.3 s)");
  s["settled"] = false;
  EXPECT_EQ(run_line(run("trigger", 0.1, 1, 0), s),
            "trigger theta=0.1 seed=1: q~ = 0.01234 +- 0.0005, kept going (12.3 s)");
  s["status"] = "failed";
  s["error"] = "a grain left the box";
  EXPECT_EQ(run_line(run("lift", 0.02, 3, 0), s),
            "lift theta=0.02 seed=3: q~ = 0.01234 +- 0.0005, FAILED: a grain left the box "
            "(12.3 s)");
}

TEST(SweepProgress, TheLineCountsTheRunsAndEstimatesTheTimeLeft) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Board board("quick", 4, 1, 2, /*tty=*/false, /*quiet=*/false, f);
  board.set_planned(30);
  board.print();  // nothing simulated yet: no rate, no estimate
  board.started(0, 10);
  board.finished(0, "trigger theta=0.1 seed=1: kept going", 10, 20, false);
  // 2 wall s per simulated s, 20 s still to simulate on two lanes.
  board.started(1, 10);
  board.abandoned(1, "runs/trigger/theta_0.1/seed_2", /*checkpointed=*/false);
  board.started(0, 10);
  board.abandoned(0, "runs/trigger/theta_0.1/seed_3", /*checkpointed=*/true);
  const std::regex expected(
      "sweep quick: 1/4 done \\(1 before\\), 0 running, 3 left; [0-9]+ s elapsed, about \\? "
      "left\n"
      "  trigger theta=0.1 seed=1: kept going\n"
      "sweep quick: 2/4 done \\(1 before\\), 0 running, 2 left; [0-9]+ s elapsed, about 20 s "
      "left\n"
      "  runs/trigger/theta_0.1/seed_2: stopped before its end, not kept\n"
      "  runs/trigger/theta_0.1/seed_3: stopped before its end, its state checkpointed\n");
  const std::string text = text_of(f);
  EXPECT_TRUE(std::regex_match(text, expected)) << text;
  EXPECT_EQ(board.done(), 1);
  EXPECT_EQ(board.failed(), 0);
  EXPECT_EQ(board.abandoned(),
            (std::vector<std::string>{"runs/trigger/theta_0.1/seed_2",
                                      "runs/trigger/theta_0.1/seed_3 (checkpointed)"}));
  std::fclose(f);
}

TEST(SweepProgress, OnATerminalTheLineIsRewrittenInPlace) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Board board("quick", 2, 0, 1, /*tty=*/true, /*quiet=*/false, f);
  board.started(0, 1);
  board.left_to_another(0, "runs/down/theta_0.1/seed_1: made by another sweep into this folder");
  board.print();
  const std::string text = text_of(f);
  EXPECT_EQ(text.rfind("\r\033[K  runs/down/theta_0.1/seed_1: made by another sweep", 0), 0u)
      << text;
  EXPECT_NE(text.find("\r\033[Ksweep quick: 0/2 done, 0 running, 1 left; "), std::string::npos)
      << text;
  EXPECT_NE(text.back(), '\n');
  EXPECT_EQ(board.others(), 1);
  std::fclose(f);
}

TEST(SweepProgress, AQuietBoardCountsButSaysNothing) {
  std::FILE* f = std::tmpfile();
  ASSERT_NE(f, nullptr);
  Board board("quick", 1, 0, 1, false, /*quiet=*/true, f);
  board.started(0, 1);
  board.finished(0, "a line", 1, 1, true);
  board.print();
  EXPECT_EQ(text_of(f), "");
  EXPECT_EQ(board.done(), 1);
  EXPECT_EQ(board.failed(), 1);
  std::fclose(f);
}
