#include "app/sweep/results.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/text.h"

namespace fs = std::filesystem;

namespace saltation::sweep {

const std::string& results_header() {
  static const std::string kHeader =
      "branch,theta,seed,status,sustained,flowing_fraction,q_tilde,error,window_start,window_end,"
      "settled,settling_time,"
      "t_target,q_tilde_at_target,airborne_at_target,t_end,steps,wall_seconds,particle_steps_per_"
      "second,"
      "N,width,perturbations,run,lifetime,lifetime_censored,live_q_tilde,live_error,live_seconds,"
      "airborne_mean,commit,build_type";
  return kHeader;
}

void write_results(const std::string& path, const std::vector<ResultRow>& rows) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw std::runtime_error("cannot write " + tmp);
    out << results_header() << '\n';
    for (const ResultRow& r : rows) {
      out << r.branch << ',' << shortest(r.theta) << ',' << r.seed << ',' << r.status << ','
          << (r.sustained ? "true" : "false") << ',' << shortest(r.flowing_fraction) << ','
          << shortest(r.q_tilde) << ',' << shortest(r.error) << ',' << shortest(r.window_start)
          << ',' << shortest(r.window_end) << ',' << (r.settled ? "true" : "false") << ','
          << shortest(r.settling_time) << ',' << shortest(r.t_target) << ','
          << shortest(r.q_tilde_at_target) << ',' << r.airborne_at_target << ','
          << shortest(r.t_end) << ',' << r.steps << ',' << shortest(r.wall_seconds) << ','
          << shortest(r.particle_steps_per_second) << ',' << r.n_grains << ',' << shortest(r.width)
          << ',' << r.perturbations << ',' << r.run << ',' << shortest(r.lifetime) << ','
          << (r.lifetime_censored ? "true" : "false") << ',' << shortest(r.live_q_tilde) << ','
          << shortest(r.live_error) << ',' << shortest(r.live_seconds) << ','
          << shortest(r.airborne_mean) << ',' << r.commit << ',' << r.build_type << '\n';
    }
    if (!out) throw std::runtime_error("cannot write " + tmp);
  }
  fs::rename(tmp, path);
}

std::vector<std::string> split_csv_line(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

namespace {

double to_double(const std::string& s, const std::string& at) {
  if (s.empty() || s == "nan") return kNaN;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end == s.c_str() || *end != '\0') throw std::runtime_error(at + ": not a number: " + s);
  return v;
}

bool to_bool(const std::string& s, const std::string& at) {
  if (s == "true" || s == "1") return true;
  if (s == "false" || s == "0") return false;
  throw std::runtime_error(at + ": expected true or false: " + s);
}

}  // namespace

std::vector<ResultRow> read_results(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read (run `saltation merge` first)");
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  const std::vector<std::string> header = split_csv_line(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* need : {"branch", "theta", "seed", "q_tilde"})
    if (!col.count(need)) throw std::runtime_error(path + ": no column " + need);
  std::vector<ResultRow> rows;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    const std::string at = path + ":" + std::to_string(lineno);
    auto get = [&](const char* name) -> std::string {
      const auto it = col.find(name);
      return it == col.end() || it->second >= cells.size() ? std::string() : cells[it->second];
    };
    auto num = [&](const char* name, double fallback) {
      const std::string s = get(name);
      return s.empty() ? fallback : to_double(s, at + ": " + name);
    };
    ResultRow r;
    r.branch = get("branch");
    r.theta = num("theta", kNaN);
    r.seed = static_cast<std::uint64_t>(num("seed", 0));
    r.status = get("status").empty() ? "ok" : get("status");
    r.q_tilde = num("q_tilde", kNaN);
    r.error = num("error", 0);
    r.window_start = num("window_start", 0);
    r.window_end = num("window_end", 0);
    r.settled = get("settled").empty() ? false : to_bool(get("settled"), at + ": settled");
    r.flowing_fraction = num("flowing_fraction", kNaN);
    r.sustained = get("sustained").empty() ? (r.status == "ok" && !r.settled)
                                           : to_bool(get("sustained"), at + ": sustained");
    r.settling_time = num("settling_time", kNaN);
    r.t_target = num("t_target", 0);
    r.q_tilde_at_target = num("q_tilde_at_target", kNaN);
    r.airborne_at_target = static_cast<int>(num("airborne_at_target", -1));
    r.t_end = num("t_end", 0);
    r.steps = static_cast<long>(num("steps", 0));
    r.wall_seconds = num("wall_seconds", 0);
    r.particle_steps_per_second = num("particle_steps_per_second", 0);
    r.n_grains = static_cast<int>(num("N", 0));
    r.width = num("width", 0);
    r.perturbations = static_cast<int>(num("perturbations", 0));
    r.run = get("run");
    r.lifetime = num("lifetime", kNaN);
    r.lifetime_censored = !get("lifetime_censored").empty() &&
                          to_bool(get("lifetime_censored"), at + ": lifetime_censored");
    r.live_q_tilde = num("live_q_tilde", kNaN);
    r.live_error = num("live_error", kNaN);
    r.live_seconds = num("live_seconds", 0);
    r.airborne_mean = num("airborne_mean", kNaN);
    r.commit = get("commit");
    r.build_type = get("build_type");
    if (r.branch.empty() || !std::isfinite(r.theta))
      throw std::runtime_error(at + ": needs a branch and a theta");
    rows.push_back(std::move(r));
  }
  return rows;
}

}  // namespace saltation::sweep
