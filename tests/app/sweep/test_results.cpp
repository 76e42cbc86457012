#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "app/sweep/results.h"

namespace fs = std::filesystem;
using namespace saltation::sweep;

namespace {

fs::path temp_file(const std::string& name) {
  return fs::temp_directory_path() /
         ("saltation-results-" + name + "-" + std::to_string(::getpid()) + ".csv");
}

std::string message_of(const fs::path& p) {
  try {
    read_results(p.string());
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Results, ARowReadsBackAsWritten) {
  ResultRow r;
  r.branch = "down";
  r.theta = 0.0075;
  r.seed = 3;
  r.status = "ok";
  r.sustained = true;
  r.flowing_fraction = 0.875;
  r.q_tilde = 0.1 + 0.2;  // 0.30000000000000004: the shortest text must still read back exactly
  r.error = 1.25e-5;
  r.settled = false;
  r.lifetime = 12.5;
  r.lifetime_censored = true;
  r.run = "runs/down/theta_0.0075/seed_3";
  r.commit = "abc123";
  r.build_type = "Release";
  const fs::path p = temp_file("roundtrip");
  write_results(p.string(), {r});
  const std::vector<ResultRow> back = read_results(p.string());
  fs::remove(p);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].branch, "down");
  EXPECT_EQ(back[0].theta, 0.0075);
  EXPECT_EQ(back[0].seed, 3u);
  EXPECT_TRUE(back[0].sustained);
  EXPECT_EQ(back[0].q_tilde, 0.1 + 0.2);
  EXPECT_EQ(back[0].error, 1.25e-5);
  EXPECT_TRUE(std::isnan(back[0].settling_time));  // "nan" in the file
  EXPECT_TRUE(back[0].lifetime_censored);
  EXPECT_EQ(back[0].run, r.run);
  EXPECT_EQ(back[0].build_type, "Release");  // the last column, after the commit
}

TEST(Results, ALineEndingInACommaHasAnEmptyLastCell) {
  EXPECT_EQ(split_csv_line("a,,b"), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(split_csv_line("a,b,"), (std::vector<std::string>{"a", "b", ""}));
}

TEST(Results, ABadCellIsNamedByFileLineAndColumn) {
  const fs::path p = temp_file("bad");
  std::ofstream(p) << "branch,theta,seed,q_tilde\ndown,0.005,1,0.001\ndown,0.006,2,lots\n";
  EXPECT_EQ(message_of(p), p.string() + ":3: q_tilde: not a number: lots");
  std::ofstream(p) << "branch,seed,q_tilde\n";
  EXPECT_EQ(message_of(p), p.string() + ": no column theta");
  fs::remove(p);
  EXPECT_NE(message_of(p).find("cannot read"), std::string::npos);
}
