// Figs. 4 and 5 and the Bagnold focus from synthetic sweeps: profiles.csv built from analytic
// profiles whose crossing height and momentum-transfer peak are known by construction, run folders
// and results.csv as a sweep writes them, then make_figures.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "app/plot/plot.h"
#include "app/sweep/figures.h"
#include "app/sweep/profile_figures.h"

namespace fs = std::filesystem;
using saltation::sweep::ResultRow;

namespace {

constexpr double kD = 200e-6;      // m, D_mean
constexpr double kBin = 0.5 * kD;  // m, the default profile bin
constexpr int kBins = 150;
constexpr double kFocus = 25 * kD;  // m above the bed, where every modified profile crosses

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("saltation-profiles-" + name + "-" + std::to_string(::getpid()));
}

// The bed height of a run: differs between seeds (by a fraction of a bin), so the runs' bins sit
// at different heights above the bed and have to be resampled onto one grid.
double bed_height(int seed) {
  return 0.8e-3 + 0.37 * kBin * seed;
}

// Height of the synthetic momentum-transfer peak at theta.
double peak_of(double theta) {
  return (4 + 40 * theta) * kD;
}

struct Shape {
  double slope;  // a in u = a ln(y / y_f) + c
  double focus;  // y_f
  double peak;   // m above the bed, of the momentum transfer's second maximum
};

// Writes DIR/<rel>/profiles.csv and summary.json as a run does (absolute bin centres, heights
// above the run's mean bed height, u = 0 below the bed).
void write_run(const fs::path& dir, const std::string& rel, int seed, const Shape& s) {
  const fs::path run = dir / rel;
  fs::create_directories(run);
  std::ofstream csv(run / "profiles.csv");
  csv.precision(17);
  csv << "y,y_above_h0,u,u_log,u_tau,concentration,momentum_transfer\n";
  const double h0 = bed_height(seed), c = 6;
  for (int b = 0; b < kBins; ++b) {
    const double y = (b + 0.5) * kBin, h = y - h0;
    const double u = h > 0 ? std::max(0.0, s.slope * std::log(h / s.focus) + c) : 0.0;
    const double u_log = h > 0 ? 0.3 / 0.41 * std::log1p(h / (kD / 30)) : 0.0;
    const double conc = h < 0 ? 0.5 : 0.3 * std::exp(-h / (3 * kD));
    const double dy = (h - s.peak) / (2.5 * kD);
    // Largest at the bed, then a second maximum at s.peak (Fig. 4 at high theta).
    const double mom = h < 0 ? -0.01 : 60 * std::exp(-h / kD) + 40 * std::exp(-0.5 * dy * dy);
    csv << y << ',' << h << ',' << u << ',' << u_log << ",0.1," << conc << ',' << mom << '\n';
  }
  std::ofstream(run / "summary.json")
      << R"({"status": "ok", "parameters": {"d_mean": )" << kD << "}}\n";
}

ResultRow row(const std::string& branch, double theta, int seed, bool sustained,
              const std::string& rel) {
  ResultRow r;
  r.branch = branch;
  r.theta = theta;
  r.seed = static_cast<std::uint64_t>(seed);
  r.status = "ok";
  r.sustained = sustained;
  r.settled = !sustained;
  r.settling_time = sustained ? saltation::sweep::kNaN : 1.0;
  r.q_tilde = sustained ? 0.01 + theta : 0;
  r.error = 1e-3;
  r.run = rel;
  return r;
}

std::string rel_of(const std::string& branch, double theta, int seed) {
  std::ostringstream s;
  s << "runs/" << branch << "/theta_" << theta << "/seed_" << seed;
  return s.str();
}

nlohmann::json read_fits(const fs::path& dir) {
  nlohmann::json j;
  std::ifstream(dir / "figures" / "fits.json") >> j;
  return j;
}

std::vector<std::vector<std::string>> read_csv(const fs::path& path, std::string& header) {
  std::ifstream in(path);
  std::vector<std::vector<std::string>> rows;
  std::getline(in, header);
  std::string line;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::string cell;
    std::istringstream s(line);
    while (std::getline(s, cell, ',')) cells.push_back(cell);
    rows.push_back(cells);
  }
  return rows;
}

saltation::sweep::FigureOptions quiet() {
  saltation::sweep::FigureOptions o;
  o.quiet = true;
  return o;
}

}  // namespace

TEST(ProfileFigures, FocusAndMomentumPeakOfSyntheticProfiles) {
  const fs::path dir = temp("focus");
  fs::remove_all(dir);
  const std::vector<double> thetas = {0.05, 0.07, 0.09, 0.11};
  std::vector<ResultRow> rows;
  for (double t : thetas)
    for (int seed = 1; seed <= 3; ++seed) {
      // Slopes differ between theta and (a little) between seeds, yet every profile is c at y_f.
      const std::string rel = rel_of("trigger", t, seed);
      write_run(dir, rel, seed, {0.3 + 4 * t + 0.01 * seed, kFocus, peak_of(t)});
      rows.push_back(row("trigger", t, seed, true, rel));
    }
  // Left out: a trigger run that stopped, and another branch, both crossing elsewhere.
  write_run(dir, rel_of("trigger", 0.03, 1), 1, {2.0, 8 * kD, 20 * kD});
  rows.push_back(row("trigger", 0.03, 1, false, rel_of("trigger", 0.03, 1)));
  write_run(dir, rel_of("lift", 0.05, 1), 1, {2.0, 8 * kD, 20 * kD});
  rows.push_back(row("lift", 0.05, 1, true, rel_of("lift", 0.05, 1)));
  saltation::sweep::write_results((dir / "results.csv").string(), rows);

  ASSERT_EQ(saltation::sweep::make_figures(dir.string(), quiet()), 0);
  const nlohmann::json fits = read_fits(dir);

  const auto& focus = fits["focus"];
  ASSERT_TRUE(focus["ok"].get<bool>()) << focus.dump(2);
  EXPECT_EQ(focus["branch"], "trigger");
  EXPECT_NEAR(focus["height_above_bed_m"].get<double>(), kFocus, kBin);
  EXPECT_NEAR(focus["height_above_bed_D"].get<double>(), kFocus / kD, kBin / kD);
  EXPECT_TRUE(focus["error_m"].is_number());
  EXPECT_LT(focus["error_m"].get<double>(), kBin);
  ASSERT_EQ(focus["pairs"].size(), thetas.size() - 1);
  for (std::size_t i = 0; i + 1 < thetas.size(); ++i) {
    const auto& p = focus["pairs"][i];
    EXPECT_DOUBLE_EQ(p["theta_a"].get<double>(), thetas[i]);
    EXPECT_DOUBLE_EQ(p["theta_b"].get<double>(), thetas[i + 1]);
    EXPECT_NEAR(p["height_m"].get<double>(), kFocus, kBin) << p.dump();
  }
  EXPECT_TRUE(focus["method"].is_string());

  const auto& peaks = fits["momentum_peak"];
  ASSERT_TRUE(peaks["ok"].get<bool>()) << peaks.dump(2);
  ASSERT_EQ(peaks["thetas"].size(), thetas.size());
  for (std::size_t i = 0; i < thetas.size(); ++i) {
    const auto& p = peaks["thetas"][i];
    EXPECT_DOUBLE_EQ(p["theta"].get<double>(), thetas[i]);
    EXPECT_EQ(p["runs"].get<int>(), 3);
    EXPECT_LT(p["height_above_bed_m"].get<double>(), 1.5 * kD) << p.dump();  // at the bed
    const auto& local = p["local_maximum"];
    ASSERT_TRUE(local.is_object()) << p.dump();
    EXPECT_NEAR(local["height_above_bed_m"].get<double>(), peak_of(thetas[i]), 0.5 * kBin)
        << p.dump();
    EXPECT_NEAR(local["height_above_bed_D"].get<double>(), peak_of(thetas[i]) / kD,
                0.5 * kBin / kD);
    EXPECT_GT(local["prominence_N_per_m3"].get<double>(), 20);
  }

  // fits.csv: the focus in m and in D.
  std::string header;
  const auto fit_rows = read_csv(dir / "figures" / "fits.csv", header);
  std::map<std::string, double> focus_rows;
  for (const auto& r : fit_rows)
    if (r.size() >= 9 && r[0] == "fig5" && r[1] == "trigger" && r[2].rfind("focus_", 0) == 0) {
      EXPECT_EQ(r[8], "true");
      focus_rows[r[2]] = std::stod(r[3]);
    }
  ASSERT_EQ(focus_rows.size(), 2u);
  EXPECT_NEAR(focus_rows["focus_height_m"], kFocus, kBin);
  EXPECT_NEAR(focus_rows["focus_height_D"], kFocus / kD, kBin / kD);
  EXPECT_NEAR(focus["median_m"].get<double>(), kFocus, kBin);

  // The CSVs: every theta on the whole grid (the bin centres up to the highest bin of any run).
  const double top = (kBins - 0.5) * kBin - bed_height(1);
  const std::size_t grid = static_cast<std::size_t>(std::floor(top / kBin - 0.5)) + 1;
  for (const char* name : {"fig4.csv", "fig5.csv"}) {
    const auto csv = read_csv(dir / "figures" / name, header);
    if (std::string(name) == "fig4.csv")
      EXPECT_EQ(header,
                "branch,theta,runs,shown,height_m,height_D,n,momentum_transfer_mean,"
                "momentum_transfer_error,concentration_mean,concentration_error");
    else
      EXPECT_EQ(header,
                "branch,theta,runs,shown,height_m,height_D,n,u_mean,u_error,u_log_mean,"
                "u_log_error");
    ASSERT_EQ(csv.size(), thetas.size() * grid) << name;
    std::map<double, std::size_t> per_theta;
    for (const auto& r : csv) {
      ASSERT_EQ(r.size(), 11u) << name;
      EXPECT_EQ(r[0], "trigger");
      EXPECT_EQ(r[3], "true");  // 4 theta: all shown
      ++per_theta[std::stod(r[1])];
    }
    ASSERT_EQ(per_theta.size(), thetas.size()) << name;
    for (double t : thetas) EXPECT_EQ(per_theta[t], grid) << name << " theta " << t;
  }
  // A row of fig5.csv at the focus: u there is c for every theta.
  for (const auto& r : read_csv(dir / "figures" / "fig5.csv", header))
    if (std::abs(std::stod(r[5]) - 25.25) < 1e-9) {
      EXPECT_EQ(r[6], "3");
      EXPECT_NEAR(std::stod(r[7]), 6.0, 0.05);
    }

  if (saltation::plot::plotting_available())
    for (const char* f : {"fig4.png", "fig5.png"})
      EXPECT_TRUE(fs::exists(dir / "figures" / f)) << f;
  fs::remove_all(dir);
}

TEST(ProfileFigures, OneSustainedThetaGivesNoFocus) {
  const fs::path dir = temp("one");
  fs::remove_all(dir);
  std::vector<ResultRow> rows;
  for (int seed = 1; seed <= 2; ++seed) {
    const std::string rel = rel_of("trigger", 0.06, seed);
    write_run(dir, rel, seed, {0.5, kFocus, peak_of(0.06)});
    rows.push_back(row("trigger", 0.06, seed, true, rel));
    // Runs that stopped and a sustained one without its folder: none of them counts.
    const std::string stopped = rel_of("trigger", 0.04, seed);
    write_run(dir, stopped, seed, {0.8, kFocus, peak_of(0.04)});
    rows.push_back(row("trigger", 0.04, seed, false, stopped));
  }
  rows.push_back(row("trigger", 0.08, 1, true, rel_of("trigger", 0.08, 1)));
  saltation::sweep::write_results((dir / "results.csv").string(), rows);

  ASSERT_EQ(saltation::sweep::make_figures(dir.string(), quiet()), 0);
  const nlohmann::json fits = read_fits(dir);
  ASSERT_TRUE(fits.contains("focus")) << fits.dump(2);
  EXPECT_FALSE(fits["focus"]["ok"].get<bool>());
  EXPECT_FALSE(fits["focus"]["message"].get<std::string>().empty());
  EXPECT_EQ(fits["momentum_peak"]["thetas"].size(), 1u);
  for (const char* f : {"fig4.png", "fig5.png", "fig4.csv", "fig5.csv"})
    EXPECT_FALSE(fs::exists(dir / "figures" / f)) << f;
  // The rest of the figures are still made.
  EXPECT_TRUE(fs::exists(dir / "figures" / "fig3.csv"));
  fs::remove_all(dir);
}

TEST(ProfileFigures, NoProfilesAtAllDoNotFail) {
  // A results.csv without run folders (as in the Fig. 3 fit test): the focus says why it is
  // missing, the other figures are made.
  const fs::path dir = temp("none");
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::vector<ResultRow> rows;
  for (double t : {0.05, 0.06, 0.07}) rows.push_back(row("trigger", t, 1, true, ""));
  saltation::sweep::write_results((dir / "results.csv").string(), rows);
  ASSERT_EQ(saltation::sweep::make_figures(dir.string(), quiet()), 0);
  const nlohmann::json fits = read_fits(dir);
  EXPECT_FALSE(fits["focus"]["ok"].get<bool>());
  EXPECT_FALSE(fits["momentum_peak"]["ok"].get<bool>());
  fs::remove_all(dir);
}

TEST(ProfileFigures, FocusSkipsTheBedBinGapsAndCrossingsBelowOneD) {
  // Two profiles on a grid of 0.5 D: their difference changes sign from the first bin (at the
  // bed, ignored) to the second, again at 0.875 D (below 1 D, ignored), across a gap (not
  // interpolated) and last at 12.25 D, where it is exactly zero between a positive and a negative.
  saltation::sweep::ProfileSet set;
  set.branch = "trigger";
  set.bin = kBin;
  set.d_mean = kD;
  const int n = 40;
  for (int k = 0; k < n; ++k) set.height.push_back((k + 0.5) * kBin);
  saltation::sweep::ThetaProfile a, b;
  a.theta = 0.05, b.theta = 0.06;
  a.mean_u.assign(n, 1.0);
  b.mean_u.assign(n, 1.0);
  auto diff = [&](int k, double d) { b.mean_u[static_cast<std::size_t>(k)] = 1.0 - d; };
  diff(0, -1);                           // 0.25 D
  diff(1, 1);                            // 0.75 D
  diff(2, -3);                           // 1.25 D: the crossing is at 0.875 D
  diff(3, -1);                           // 1.75 D
  a.mean_u[4] = saltation::sweep::kNaN;  // 2.25 D: a gap
  for (int k = 5; k < 24; ++k) diff(k, 1);
  diff(24, 0);  // 12.25 D
  for (int k = 25; k < n; ++k) diff(k, -2);
  set.thetas = {a, b};
  const saltation::sweep::Focus f = saltation::sweep::bagnold_focus(set, kD);
  ASSERT_TRUE(f.ok) << f.message;
  ASSERT_EQ(f.pairs.size(), 1u);
  EXPECT_NEAR(f.pairs[0].height, 24.5 * kBin, 1e-12);
  EXPECT_NEAR(f.height, 24.5 * kBin, 1e-12);
  EXPECT_TRUE(std::isnan(f.error));  // one pair: no scatter to estimate it from

  // Identical profiles never cross.
  set.thetas = {a, a};
  const saltation::sweep::Focus same = saltation::sweep::bagnold_focus(set, kD);
  EXPECT_FALSE(same.ok);
  EXPECT_FALSE(same.message.empty());
}

TEST(ProfileFigures, PeakHeightRefinesBetweenBins) {
  // A parabola sampled on bins of 1: its vertex is found between them.
  std::vector<double> h, v;
  for (int k = 0; k < 10; ++k)
    h.push_back(k + 0.5), v.push_back(5 - (k + 0.5 - 4.3) * (k + 0.5 - 4.3));
  double value = 0;
  EXPECT_NEAR(saltation::sweep::peak_height(h, v, &value), 4.3, 1e-12);
  EXPECT_NEAR(value, 5, 1e-12);
  // At the edge there is nothing to refine with.
  v = {3, 2, 1};
  EXPECT_DOUBLE_EQ(saltation::sweep::peak_height({0.5, 1.5, 2.5}, v), 0.5);
  EXPECT_TRUE(std::isnan(saltation::sweep::peak_height({0.5}, {saltation::sweep::kNaN})));
}

TEST(ProfileFigures, RaisedPeakNeedsToRiseBeyondNoise) {
  // Falls from the bed, dips at 4, rises to a second maximum at 7, falls again.
  std::vector<double> h, v, e;
  for (int k = 0; k < 15; ++k) {
    const double y = k + 0.5;
    h.push_back(y);
    v.push_back(10 * std::exp(-y) + 3 * std::exp(-0.5 * (y - 7) * (y - 7)));
    e.push_back(0.1);
  }
  const saltation::sweep::RaisedPeak p = saltation::sweep::raised_peak(h, v, e, 1.0);
  EXPECT_NEAR(p.height, 7, 0.25);
  EXPECT_GT(p.prominence, 2);
  // The same bump within its error bars is no maximum.
  for (double& x : e) x = 2;
  EXPECT_TRUE(std::isnan(saltation::sweep::raised_peak(h, v, e, 1.0).height));
  // A monotonic profile has none.
  for (int k = 0; k < 15; ++k)
    v[static_cast<std::size_t>(k)] = 10 * std::exp(-h[static_cast<std::size_t>(k)]);
  EXPECT_TRUE(std::isnan(saltation::sweep::raised_peak(h, v, {}, 1.0).height));
}
