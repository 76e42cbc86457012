// Lessons carried out on a live session without a view: a scripted lesson whose wind change the
// flux follows, and switches of the effects on the running world.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

#include "app/cli_harness.h"

namespace fs = std::filesystem;

namespace {

using namespace saltation::testing::cli;

fs::path temp(const std::string& name) {
  return saltation::testing::cli::temp("live-script", name);
}

struct Status {
  double t = 0, theta = 0, q = 0;
  int airborne = 0;
};

/// The `print` lines: t=... theta=... u*=... q~=... airborne=...
std::vector<Status> prints(const std::string& out) {
  std::vector<Status> v;
  const std::regex line(
      R"(t=([-0-9.e]+) theta=([-0-9.e]+) u\*=[-0-9.e]+ q~=([-0-9.e]+) airborne=(\d+))");
  for (std::sregex_iterator it(out.begin(), out.end(), line), end; it != end; ++it)
    v.push_back(
        {std::stod((*it)[1]), std::stod((*it)[2]), std::stod((*it)[3]), std::stoi((*it)[4])});
  return v;
}

}  // namespace

TEST(Live, ScriptedSessionTheFluxFollowsTheWind) {
  const fs::path out = temp("scripted");
  const std::string script =
      "# below the onset: the trigger grains settle\n"
      "run 0.3\n"
      "print\n"
      "\n"
      "set wind.shields 0.3\n"
      "perturb\n"
      "run 0.3\n"
      "print\n"
      "set wind.shields 0.003   # and down again\n"
      "run 1.0\n"
      "print\n";
  const Streams r = run_with_input(
      "live " + scene("test_small_bed.toml") + " --set wind.shields=0.003 --out " + out.string(),
      script);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto p = prints(r.out);
  ASSERT_EQ(p.size(), 3u) << r.out;
  EXPECT_NEAR(p[0].t, 0.3, 1e-3);
  EXPECT_NEAR(p[0].theta, 0.003, 1e-9);
  EXPECT_LT(std::abs(p[0].q), 1e-3) << "the bed should be at rest after settling";
  EXPECT_NEAR(p[1].t, 0.6, 1e-3);
  EXPECT_NEAR(p[1].theta, 0.3, 1e-9);
  EXPECT_GT(p[1].q, 0.02) << "saltation should have started";
  EXPECT_GT(p[1].airborne, 0);
  EXPECT_NEAR(p[2].t, 1.6, 1e-3);
  EXPECT_LT(std::abs(p[2].q), 0.05 * p[1].q) << "the flux should have stopped or fallen far";
  // The core's outputs, and the session's log of what happened when.
  const auto s = read_json(out / "summary.json");
  EXPECT_EQ(s["status"], "ok");
  EXPECT_EQ(s["session"]["mode"], "script");
  EXPECT_NEAR(s["t_end"].get<double>(), 1.6, 1e-3);
  EXPECT_NEAR(s["parameters"]["theta_final"].get<double>(), 0.003, 1e-9);
  EXPECT_EQ(s["perturbations"], 1);
  EXPECT_GE(s["session"]["actions"].size(), 5u);
  std::ifstream ts(out / "timeseries.csv");
  std::string header;
  std::getline(ts, header);
  EXPECT_EQ(header, "t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta");
  int rows = 0;
  for (std::string line; std::getline(ts, line);) ++rows;
  EXPECT_NEAR(rows, 1.6 / 0.005 + 1, 2);  // output_interval 0.005 s
  EXPECT_TRUE(fs::exists(out / "profiles.csv"));
  fs::remove_all(out);
}

TEST(Live, ScriptSwitchesEffectsOnTheRunningWorld) {
  const fs::path out = temp("switches");
  const Streams r = run_with_input(
      "live " + scene("test_small_bed.toml") + " --out " + out.string(),
      "run 0.02\nset wind.lift 0.425\nset wind.feedback off\nset perturbation.probability 0.2\n"
      "set perturbation.interval 0.01\nrun 0.03\nprint\nquit\nrun 5\n");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto s = read_json(out / "summary.json");
  const auto effects = s["effects"].dump();
  EXPECT_NE(effects.find("\"lift\""), std::string::npos) << effects;
  EXPECT_EQ(effects.find("wind_feedback"), std::string::npos) << effects;
  EXPECT_NE(effects.find("perturbation"), std::string::npos) << effects;
  EXPECT_EQ(s["session"]["final"]["lift"], 0.425);
  EXPECT_EQ(s["session"]["final"]["feedback"], false);
  EXPECT_EQ(s["session"]["final"]["perturbation_interval"], 0.01);
  EXPECT_NEAR(s["t_end"].get<double>(), 0.05, 1e-4) << "quit ends the script";
  EXPECT_GE(s["perturbations"].get<int>(), 2) << "periodic perturbations every 0.01 s";
  // One clock across the switches: the series has no step back in time.
  std::ifstream ts(out / "timeseries.csv");
  std::string line;
  std::getline(ts, line);
  double last = -1;
  while (std::getline(ts, line)) {
    const double t = std::stod(line.substr(0, line.find(',')));
    EXPECT_GT(t, last);
    last = t;
  }
  fs::remove_all(out);
}
