// `saltation compare` as a user meets it (the binary SALTATION_EXE) on synthetic sweep folders
// with known flux laws: a jump q~0 = 0.01 is found, a continuous onset (q~0 = 0) is called so;
// compare.csv has a row per folder and theta; the legend names what differs between the folders;
// too few theta values give a row that says so; bad input exits 2 and writes nothing.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "app/cli_harness.h"
#include "app/plot/plot.h"
#include "app/sweep/compare.h"
#include "app/sweep/figures.h"
#include "core/text.h"

namespace fs = std::filesystem;
using saltation::sweep::flux_law;
using saltation::sweep::ResultRow;

namespace {

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("saltation-compare-" + name + "-" + std::to_string(::getpid()));
}

using saltation::testing::cli::Result;

Result run_saltation(const std::string& args) {
  return saltation::testing::cli::run(args);
}

// The summary.json "parameters" of the default box (assets/scenes/onset.toml), as a run writes
// them; `change` replaces some.
nlohmann::json parameters(const nlohmann::json& change = nlohmann::json::object()) {
  nlohmann::json p = {{"N", 500},
                      {"N_floor", 250},
                      {"area", 1e-05},
                      {"contact_mass", "own"},
                      {"d_mean", 0.0002},
                      {"damping", "normal"},
                      {"dt", 1.66e-06},
                      {"dt_over_t_c", 0.05},
                      {"floor", "rough"},
                      {"gamma", 29713.6},
                      {"height", 0.015},
                      {"k", 4.905e9},
                      {"k_hat", 100000.0},
                      {"restitution", 0.3723},
                      {"restitution_wall", 0.1159},
                      {"seed", 1},
                      {"t_c", 3.325e-05},
                      {"theta", 0.005},
                      {"u_star", 0.1488},
                      {"width", 0.05}};
  for (const auto& [k, v] : change.items()) p[k] = v;
  return p;
}

const std::vector<double> kThetas = {0.005, 0.0075, 0.01, 0.015, 0.02, 0.03, 0.05, 0.1};

/// A merged sweep folder of the trigger branch with the flux law q0 + A (theta - tc) theta^1/2
/// above tc (4 seeds, noise 3e-4 per run) and stopped runs below; each run has a summary.json
/// with `params` (theta and seed of the run).
fs::path make_sweep(const std::string& name, double q0, const nlohmann::json& params,
                    std::vector<double> thetas = kThetas, unsigned rng_seed = 7) {
  const fs::path dir = temp(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const double a = 1.5, tc = 0.006, noise = 3e-4;
  std::mt19937_64 rng(rng_seed);
  std::normal_distribution<double> gauss(0, noise);
  std::vector<ResultRow> rows;
  for (double t : thetas) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      ResultRow r;
      r.branch = "trigger";
      r.theta = t;
      r.seed = seed;
      r.status = "ok";
      r.sustained = t > tc;
      r.settled = !r.sustained;
      r.q_tilde = r.sustained ? flux_law(t, q0, a, tc) + gauss(rng) : 0.0;
      r.error = r.sustained ? noise : 0.0;
      r.settling_time = r.settled ? 1.5 : saltation::sweep::kNaN;
      r.run = "runs/trigger/theta_" + saltation::shortest(t) + "/seed_" + std::to_string(seed);
      fs::create_directories(dir / r.run);
      nlohmann::json p = params;
      p["theta"] = t;
      p["seed"] = seed;
      std::ofstream(dir / r.run / "summary.json") << nlohmann::json{{"parameters", p}}.dump();
      rows.push_back(r);
    }
  }
  saltation::sweep::write_results((dir / "results.csv").string(), rows);
  return dir;
}

nlohmann::json read_json(const fs::path& p) {
  nlohmann::json j;
  std::ifstream(p) >> j;
  return j;
}

// A CSV line split into cells (a quoted cell may hold commas).
std::vector<std::string> cells(const std::string& line) {
  std::vector<std::string> out(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted && c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
      out.back() += '"', ++i;
    } else if (c == '"') {
      quoted = !quoted;
    } else if (c == ',' && !quoted) {
      out.emplace_back();
    } else {
      out.back() += c;
    }
  }
  return out;
}

/// A CSV file as rows of named cells.
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p,
                                                         std::vector<std::string>* header) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  *header = cells(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    if (line.empty()) continue;
    const auto c = cells(line);
    EXPECT_EQ(c.size(), header->size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < c.size() && i < header->size(); ++i) row[(*header)[i]] = c[i];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(Compare, JumpAndContinuousOnsetGetTheirVerdicts) {
  // The finite-size question in miniature: a box of 250 D with a jump, one of 500 D without.
  const fs::path narrow = make_sweep("w250", 0.01, parameters());
  const fs::path wide =
      make_sweep("w500", 0.0, parameters({{"width", 0.1}, {"N", 1000}}), kThetas, 8);
  const fs::path out = temp("out");
  fs::remove_all(out);
  const Result r =
      run_saltation("compare " + narrow.string() + " " + wide.string() + " --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;

  const nlohmann::json j = read_json(out / "compare.json");
  ASSERT_EQ(j["folders"].size(), 2u) << j.dump(2);
  EXPECT_EQ(j["branch"], "trigger");
  EXPECT_NE(j["verdict_rule"].get<std::string>().find("n >= 2"), std::string::npos);
  const auto& a = j["folders"][0];
  const auto& b = j["folders"][1];
  // Labels: what differs between the folders' runs (the width, and with it the grains).
  EXPECT_EQ(a["label"], "width 250 D, 500 grains");
  EXPECT_EQ(b["label"], "width 500 D, 1000 grains");
  EXPECT_EQ(a["label_from"], "parameters");
  ASSERT_TRUE(a["fit"]["ok"].get<bool>()) << a.dump(2);
  ASSERT_TRUE(b["fit"]["ok"].get<bool>()) << b.dump(2);
  const double q0 = a["fit"]["q0"]["value"].get<double>(),
               s0 = a["fit"]["q0"]["uncertainty"].get<double>();
  EXPECT_NEAR(q0, 0.01, 3 * s0);
  EXPECT_GT(a["q0_sigmas"].get<double>(), 2.0);
  EXPECT_EQ(a["verdict"].get<std::string>().rfind("q~0 > 0 at ", 0), 0u) << a["verdict"];
  EXPECT_TRUE(a["jump"].get<bool>());
  EXPECT_EQ(b["verdict"], "q~0 consistent with 0 (no jump resolved by this fit)")
      << b["q0_sigmas"] << " sigma";
  EXPECT_FALSE(b["jump"].get<bool>());
  EXPECT_NEAR(b["fit"]["theta_c"]["value"].get<double>(), 0.006,
              3 * b["fit"]["theta_c"]["uncertainty"].get<double>());
  EXPECT_EQ(a["thresholds"]["highest_theta_with_a_stopped_run"].get<double>(), 0.005);
  EXPECT_EQ(a["thresholds"]["lowest_theta_with_a_sustained_run"].get<double>(), 0.0075);
  EXPECT_EQ(a["thresholds"]["lowest_theta_from_which_all_runs_were_sustained"].get<double>(),
            0.0075);
  // The flux where the runs start to keep going, read off the runs: the jump of the narrow box
  // (0.01 + 1.5 * 0.0015 * 0.0075^1/2 = 0.0102) against the law alone in the wide one (0.0002),
  // each the mean of 4 seeds with noise 3e-4: within 4 standard errors of the mean (1.5e-4).
  EXPECT_EQ(a["onset"]["theta"].get<double>(), 0.0075);
  EXPECT_NEAR(a["onset"]["q_tilde"].get<double>(), flux_law(0.0075, 0.01, 1.5, 0.006), 6e-4);
  EXPECT_NEAR(b["onset"]["q_tilde"].get<double>(), flux_law(0.0075, 0.0, 1.5, 0.006), 6e-4);
  EXPECT_GT(a["onset"]["error"].get<double>(), 0.0);
  // The jump with theta_c from the runs, in [0.005, 0.0075]: at the lower end the law near the
  // onset (theta <= 3 x 0.0075) reads q~0 = 0.01 - 1.5 (0.006 - 0.005) theta^1/2 ~ 0.0098 in the
  // narrow box, ~ -0.0002 in the wide one.
  const auto& ja = a["jump_at_onset"];
  const auto& jb = b["jump_at_onset"];
  ASSERT_TRUE(ja["ok"].get<bool>()) << ja.dump(2);
  EXPECT_EQ(ja["theta_c_bracket"], nlohmann::json({0.005, 0.0075}));
  EXPECT_EQ(ja["points"].get<int>(), 4);
  EXPECT_NEAR(ja["at_lower_end"]["q0"]["value"].get<double>(), 0.0098, 4e-4) << ja.dump(2);
  EXPECT_NE(ja["verdict"].get<std::string>().find("a jump: q~0 >= "), std::string::npos)
      << ja["verdict"];
  EXPECT_EQ(ja["verdict"].get<std::string>().rfind("retired extrapolation", 0), 0u)
      << ja["verdict"];
  ASSERT_TRUE(jb["ok"].get<bool>()) << jb.dump(2);
  EXPECT_NEAR(jb["at_lower_end"]["q0"]["value"].get<double>(), -0.0002, 4e-4) << jb.dump(2);
  EXPECT_EQ(jb["verdict"].get<std::string>().find("a jump"), std::string::npos) << jb["verdict"];

  // compare.csv: a row per folder and theta.
  std::vector<std::string> header;
  const auto rows = read_csv(out / "compare.csv", &header);
  EXPECT_EQ(header, (std::vector<std::string>{"label",
                                              "folder",
                                              "branch",
                                              "theta",
                                              "runs",
                                              "sustained",
                                              "q_tilde_mean",
                                              "q_tilde_error",
                                              "ratio_to_first",
                                              "difference_to_first",
                                              "difference_error",
                                              "difference_sigmas",
                                              "width",
                                              "live_q_tilde",
                                              "live_error",
                                              "live_runs",
                                              "live_seconds",
                                              "airborne",
                                              "lifetime_runs",
                                              "deaths",
                                              "exposure",
                                              "tau",
                                              "tau_lo",
                                              "tau_hi",
                                              "km_median"}));
  ASSERT_EQ(rows.size(), 2 * kThetas.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& row = rows[i];
    EXPECT_EQ(row.at("label"),
              i < kThetas.size() ? "width 250 D, 500 grains" : "width 500 D, 1000 grains");
    EXPECT_EQ(row.at("branch"), "trigger");
    EXPECT_DOUBLE_EQ(std::stod(row.at("theta")), kThetas[i % kThetas.size()]);
    EXPECT_EQ(row.at("runs"), "4");
    EXPECT_EQ(row.at("sustained"), i % kThetas.size() == 0 ? "0" : "4");
  }
  EXPECT_EQ(rows[0].at("q_tilde_mean"), "nan");  // no sustained run at 0.005
  EXPECT_NEAR(std::stod(rows[7].at("q_tilde_mean")), flux_law(0.1, 0.01, 1.5, 0.006), 1e-3);
  // Against the first folder: the wide box lacks the jump, 0.01 less flux at every sustained
  // theta; each mean has a standard error of 1.5e-4, so the difference is some 47 of its errors.
  EXPECT_EQ(rows[0].at("ratio_to_first"), "nan");
  for (std::size_t i = kThetas.size() + 1; i < rows.size(); ++i) {
    EXPECT_NEAR(std::stod(rows[i].at("difference_to_first")), -0.01, 6e-4) << i;
    EXPECT_LT(std::stod(rows[i].at("difference_sigmas")), -20) << i;
  }
  EXPECT_EQ(b["against_first"]["n"].get<int>(), 7);
  EXPECT_GT(b["against_first"]["chi2_per_theta"].get<double>(), 400);
  EXPECT_FALSE(a.contains("against_first"));

  // compare_fits.csv: a row per folder with the verdict.
  const auto fits = read_csv(out / "compare_fits.csv", &header);
  for (const char* col :
       {"label", "theta_c", "theta_c_error", "q0", "q0_error", "A", "A_error", "chi2_per_dof",
        "highest_theta_stopped", "lowest_theta_sustained", "verdict", "lowest_theta_all_sustained",
        "q_tilde_at_onset", "q_tilde_at_onset_error"})
    EXPECT_NE(std::find(header.begin(), header.end(), col), header.end()) << col;
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[0].at("verdict"), a["verdict"].get<std::string>());
  EXPECT_EQ(fits[1].at("verdict"), "q~0 consistent with 0 (no jump resolved by this fit)");
  if (r.output.find("without the renderer") == std::string::npos)
    EXPECT_TRUE(fs::exists(out / "compare.png"));
  for (const auto& d : {narrow, wide, out}) fs::remove_all(d);
}

TEST(Compare, TwoSweepsOfOneLawAgreeThetaByTheta) {
  // The invariance check (another grain size at the same theta and Re) in miniature: the same
  // flux law with other noise. Each difference is then a normal variate of unit variance in its
  // own units: none beyond 4, and chi2 per theta near 1 (7 thetas: below 3 but for 0.4%).
  const fs::path one = make_sweep("same1", 0.01, parameters(), kThetas, 7);
  const fs::path two =
      make_sweep("same2", 0.01, parameters({{"d_mean", 0.0004}, {"width", 0.1}, {"height", 0.03}}),
                 kThetas, 8);
  const fs::path out = temp("out-same");
  const Result r = run_saltation("compare " + one.string() + " " + two.string() +
                                 " --no-png --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const nlohmann::json j = read_json(out / "compare.json");
  const auto& v = j["folders"][1]["against_first"];
  ASSERT_EQ(v["n"].get<int>(), 7) << v.dump(2);
  for (const auto& t : v["thetas"]) {
    EXPECT_LT(std::abs(t["sigmas"].get<double>()), 4.0) << t.dump();
    EXPECT_NEAR(t["ratio"].get<double>(), 1.0, 0.1) << t.dump();
  }
  EXPECT_LT(v["chi2_per_theta"].get<double>(), 3.0) << v.dump(2);
  EXPECT_EQ(j["folders"][1]["label"], "D 400 µm");
  for (const auto& d : {one, two, out}) fs::remove_all(d);
}

TEST(Compare, LabelsComeFromDifferingParametersOrTheOption) {
  using saltation::sweep::default_labels;
  // The sensitivity sweeps: restitution, stiffness (with its derived k, gamma, t_c), damping.
  const std::vector<nlohmann::json> p = {
      parameters(), parameters({{"restitution", 0.5}, {"gamma", 20000.0}}),
      parameters({{"k_hat", 1e4}, {"k", 4.905e8}, {"t_c", 1e-4}}),
      parameters({{"damping", "full"}})};
  const auto labels = default_labels(p, {"quick", "quick_e05", "quick_k1e4", "quick_full"});
  // Each varies one thing from the first: it is named by that; the baseline by all of them.
  EXPECT_EQ(labels, (std::vector<std::string>{"restitution 0.372, k_hat 1e5, damping normal",
                                              "restitution 0.5", "k_hat 1e4", "damping full"}));
  // Three widths: no value is the majority's, so every folder is named by every key that differs.
  EXPECT_EQ(default_labels({p[0], parameters({{"width", 0.1}, {"N", 1000}}),
                            parameters({{"width", 0.2}, {"N", 2000}})},
                           {"a", "b", "c"}),
            (std::vector<std::string>{"width 250 D, 500 grains", "width 500 D, 1000 grains",
                                      "width 1000 D, 2000 grains"}));
  // Two folders: only the one key that differs.
  EXPECT_EQ(default_labels({p[0], p[1]}, {"a", "b"}),
            (std::vector<std::string>{"restitution 0.372", "restitution 0.5"}));
  // Nothing differs (but the per-run theta and seed): the folders' names.
  EXPECT_EQ(default_labels({parameters({{"theta", 0.01}}), parameters({{"seed", 5}})}, {"a", "b"}),
            (std::vector<std::string>{"a", "b"}));
  // No input differs, a derived quantity does: that one names them.
  EXPECT_EQ(default_labels({p[0], parameters({{"restitution_wall", 0.2}})}, {"a", "b"}),
            (std::vector<std::string>{"restitution_wall 0.1159", "restitution_wall 0.2"}));
  // A folder without a summary.json keeps its name; equal labels get the folder's name added.
  EXPECT_EQ(default_labels({p[0], nullptr, p[1], p[1]}, {"a", "b", "c", "d"}),
            (std::vector<std::string>{"restitution 0.372", "b", "restitution 0.5 (c)",
                                      "restitution 0.5 (d)"}));

  // Through the binary: --label in the order of the folders (the rest keep the default), and a
  // --label before the folders takes one value only.
  const fs::path a = make_sweep("la", 0.01, parameters());
  const fs::path b = make_sweep("lb", 0.01, parameters({{"damping", "full"}}));
  const fs::path out = temp("labels");
  fs::remove_all(out);
  Result r = run_saltation("compare --label 'paper damping' " + a.string() + " " + b.string() +
                           " --out " + out.string() + " --no-png -q");
  ASSERT_EQ(r.status, 0) << r.output;
  nlohmann::json j = read_json(out / "compare.json");
  EXPECT_EQ(j["folders"][0]["label"], "paper damping");
  EXPECT_EQ(j["folders"][0]["label_from"], "--label");
  EXPECT_EQ(j["folders"][1]["label"], "damping full");
  r = run_saltation("compare " + a.string() + " " + b.string() + " --label x --label y --label z" +
                    " --out " + temp("labels3").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("3 labels for 2 folders"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(temp("labels3")));
  for (const auto& d : {a, b, out}) fs::remove_all(d);
}

TEST(Compare, TooFewThetaForAFitSaysSo) {
  const fs::path full = make_sweep("full", 0.01, parameters());
  const fs::path few =
      make_sweep("few", 0.01, parameters({{"width", 0.2}, {"N", 2000}}), {0.005, 0.0075, 0.01});
  const fs::path out = temp("few-out");
  fs::remove_all(out);
  const Result r = run_saltation("compare " + full.string() + " " + few.string() + " --out " +
                                 out.string() + " --no-png");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("no fit of the trigger branch: needs sustained runs at 4 or more theta"),
            std::string::npos)
      << r.output;
  const nlohmann::json j = read_json(out / "compare.json");
  const auto& f = j["folders"][1];
  EXPECT_FALSE(f["fit"]["ok"].get<bool>());
  EXPECT_EQ(f["points"], 2);
  EXPECT_EQ(f["verdict"].get<std::string>().rfind("no fit: needs sustained runs", 0), 0u)
      << f["verdict"];
  EXPECT_TRUE(f["fit"]["q0"]["value"].is_null());
  EXPECT_EQ(f["thresholds"]["lowest_theta_with_a_sustained_run"].get<double>(), 0.0075);
  std::vector<std::string> header;
  const auto fits = read_csv(out / "compare_fits.csv", &header);
  ASSERT_EQ(fits.size(), 2u);
  EXPECT_EQ(fits[1].at("ok"), "false");
  EXPECT_EQ(fits[1].at("q0"), "");
  EXPECT_NE(fits[1].at("message").find("4 or more theta values (has 2)"), std::string::npos);
  EXPECT_EQ(fits[0].at("ok"), "true");
  for (const auto& d : {full, few, out}) fs::remove_all(d);
}

TEST(Compare, BadInputExitsTwoAndWritesNothing) {
  const fs::path good = make_sweep("good", 0.01, parameters());
  const fs::path empty = temp("empty");
  fs::remove_all(empty);
  fs::create_directories(empty);
  const fs::path out = temp("bad-out");
  fs::remove_all(out);
  // A folder without results.csv.
  Result r =
      run_saltation("compare " + good.string() + " " + empty.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(empty.string() + ": no results.csv"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out));
  // A folder that does not exist.
  r = run_saltation("compare " + good.string() + " " + temp("nowhere").string() + " --out " +
                    out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find(temp("nowhere").string() + ": no such folder"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  // A results.csv that does not read: the file and line are named.
  std::ofstream(empty / "results.csv") << "branch,theta,seed,q_tilde\ntrigger,abc,1,0\n";
  r = run_saltation("compare " + empty.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find((empty / "results.csv").string() + ":2: theta: not a number"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  // An unknown branch.
  r = run_saltation("compare " + good.string() + " --branch lfit --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("unknown branch lfit (the folders have trigger)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  // A branch one folder has and another has not.
  std::ofstream(empty / "results.csv") << "branch,theta,seed,q_tilde\ndown,0.1,1,0.05\n";
  r = run_saltation("compare " + good.string() + " " + empty.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("no runs of branch trigger (it has down)"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out));
  for (const auto& d : {good, empty}) fs::remove_all(d);
}

TEST(Compare, VerdictRule) {
  using saltation::sweep::jump_verdict;
  EXPECT_EQ(jump_verdict(0.01, 0.002), "q~0 > 0 at 5.0 σ");
  EXPECT_EQ(jump_verdict(0.004, 0.002), "q~0 > 0 at 2.0 σ");
  EXPECT_EQ(jump_verdict(0.0039, 0.002), "q~0 consistent with 0 (no jump resolved by this fit)");
  EXPECT_EQ(jump_verdict(-0.001, 0.002), "q~0 consistent with 0 (no jump resolved by this fit)");
  EXPECT_EQ(jump_verdict(-0.01, 0.002).rfind("q~0 < 0 at 5.0 σ", 0), 0u);
  EXPECT_NE(jump_verdict(0.01, 0).find("without an uncertainty"), std::string::npos);
}

namespace {

// A merged sweep folder of the down branch in a box `width` D wide: live flux 0.39 (theta - zero)
// + q0 where saltation lives (every run alive at the 20 s cap), runs dead within 0.3 s at and
// below `dead`; one airborne grain carries 2e-4 250 / width.
fs::path make_lifetime_sweep(const std::string& name, double width, double q0, double zero,
                             double dead) {
  const fs::path dir = temp(name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<ResultRow> rows;
  for (double t : {0.003, 0.0035, 0.004, 0.0045, 0.005, 0.0055, 0.006, 0.0065, 0.007, 0.008}) {
    for (std::uint64_t seed = 1; seed <= 4; ++seed) {
      ResultRow r;
      r.branch = "down";
      r.theta = t;
      r.seed = seed;
      r.status = "ok";
      r.width = width;
      r.t_target = 5;
      const bool alive = t > dead + 1e-12;
      r.sustained = alive;
      r.settled = !alive;
      r.q_tilde = alive ? q0 + 0.39 * (t - zero) : 0.0;
      r.error = 5e-5;
      r.lifetime = alive ? 20 : 0.3;
      r.lifetime_censored = alive;
      if (alive) {
        r.live_q_tilde = r.q_tilde + (seed % 2 ? 2e-5 : -2e-5);
        r.live_error = 5e-5;
        r.live_seconds = 19.5;
        r.airborne_mean = r.q_tilde / (2e-4 * 250 / width);
      }
      r.run = "runs/down/theta_" + saltation::shortest(t) + "/seed_" + std::to_string(seed);
      rows.push_back(r);
    }
  }
  saltation::sweep::write_results((dir / "results.csv").string(), rows);
  return dir;
}

}  // namespace

TEST(Compare, LifetimesAcrossBoxesGiveTheFiniteSizeVerdict) {
  // A jump of 0.0012 at theta = 0.006 in every box, and a continuous law (zero at 0.0034) whose
  // boxes stop closer to the zero the wider they are.
  const fs::path out = temp("finite");
  struct Case {
    double q0, zero;
    std::vector<double> dead;
    std::string verdict;
  };
  for (const Case& c : {Case{0.0012, 0.006, {0.0055, 0.0055, 0.0055}, "jump"},
                        Case{0.0, 0.0034, {0.0045, 0.004, 0.0035}, "continuous"}}) {
    std::string dirs;
    const double widths[] = {250, 500, 1000};
    for (int k = 0; k < 3; ++k)
      dirs +=
          " " + make_lifetime_sweep("box" + std::to_string(k), widths[k], c.q0, c.zero, c.dead[k])
                    .string();
    fs::remove_all(out);
    const Result r = run_saltation("compare" + dirs + " --branch down --out " + out.string());
    ASSERT_EQ(r.status, 0) << r.output;
    const nlohmann::json j = read_json(out / "compare.json");
    SCOPED_TRACE(c.verdict);
    EXPECT_EQ(j["finite_size"]["verdict"], c.verdict) << j["finite_size"].dump(2);
    EXPECT_EQ(j["finite_size"]["boxes"], 3);
    const auto& live = j["folders"][0]["live_onset"];
    EXPECT_EQ(live["verdict"], "measured");
    EXPECT_DOUBLE_EQ(live["theta_dead"].get<double>(), c.dead[0]);
    // Every run alive at the cap: the lifetime is bounded below only.
    const auto& life = j["folders"][0]["lifetimes"];
    EXPECT_EQ(life.back()["tau"], "inf");
    EXPECT_EQ(life.back()["deaths"], 0);
    EXPECT_NE(
        r.output.find("finite size: " + std::string(c.verdict == "jump" ? "a jump" : "continuous")),
        std::string::npos)
        << r.output;
    if (saltation::plot::plotting_available()) EXPECT_TRUE(fs::exists(out / "lifetimes.png"));
  }
  fs::remove_all(out);
}
