#include "core/output.h"

#include <cstdio>
#include <cstdlib>
#include <map>
#include <sstream>
#include <stdexcept>

#include "core/atomic_file.h"
#include "core/text.h"

namespace saltation {

namespace {
std::ofstream open_or_throw(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  return out;
}
// Shortest text that reads back to the same double.
std::string num(double v) {
  return format("%.17g", v);
}
}  // namespace

void write_timeseries(const std::string& path, const std::vector<Sample>& samples) {
  std::ostringstream out;
  out << "t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta\n";
  for (const Sample& s : samples) {
    out << num(s.t) << ',' << num(s.q) << ',' << num(s.q_tilde) << ',' << num(s.q_tilde_air) << ','
        << s.airborne << ',' << num(s.h0) << ',' << num(s.kinetic_energy) << ',' << num(s.theta)
        << '\n';
  }
  write_file_atomically(path, out.str());
}

std::vector<Sample> read_timeseries(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot read");
  auto split = [](const std::string& line) {
    std::vector<std::string> cells;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) cells.push_back(c);
    return cells;
  };
  std::string line;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty");
  std::map<std::string, std::size_t> col;
  const auto header = split(line);
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  if (!col.count("t") || !col.count("q_tilde"))
    throw std::runtime_error(path + ": not a time series (no t or q_tilde column)");
  std::vector<Sample> out;
  int lineno = 1;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty()) continue;
    const auto cells = split(line);
    auto get = [&](const char* name) {
      const auto it = col.find(name);
      if (it == col.end()) return 0.0;
      if (it->second >= cells.size())
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": too few columns");
      const char* s = cells[it->second].c_str();
      char* end = nullptr;
      const double v = std::strtod(s, &end);
      if (end == s || *end != '\0')
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": " + name +
                                 ": not a number: " + cells[it->second]);
      return v;
    };
    Sample s;
    s.t = get("t");
    s.q = get("q");
    s.q_tilde = get("q_tilde");
    s.q_tilde_air = get("q_tilde_air");
    s.airborne = static_cast<int>(get("airborne"));
    s.h0 = get("h0");
    s.kinetic_energy = get("kinetic_energy");
    s.theta = get("theta");
    out.push_back(s);
  }
  return out;
}

void write_profiles(const std::string& path, const Profiles& p) {
  std::ostringstream out;
  out << "y,y_above_h0,u,u_log,u_tau,concentration,momentum_transfer\n";
  for (std::size_t b = 0; b < p.y.size(); ++b) {
    out << num(p.y[b]) << ',' << num(p.y[b] - p.h0_mean) << ',' << num(p.u[b]) << ','
        << num(p.u_log[b]) << ',' << num(p.u_tau[b]) << ',' << num(p.concentration[b]) << ','
        << num(p.momentum[b]) << '\n';
  }
  write_file_atomically(path, out.str());
}

void write_json(const std::string& path, const nlohmann::json& doc) {
  write_file_atomically(path, doc.dump(2) + '\n');
}

GrainsWriter::GrainsWriter(const std::string& path) : out_(open_or_throw(path)) {
  out_ << "t,id,x,y,vx,vy,d\n";
}

void GrainsWriter::write(const World& world) {
  const Grains& g = world.grains();
  const std::string t = num(world.time());
  for (std::size_t i = g.n_fixed; i < g.size(); ++i) {
    out_ << t << ',' << i << ',' << num(g.x[i]) << ',' << num(g.y[i]) << ',' << num(g.vx[i]) << ','
         << num(g.vy[i]) << ',' << num(g.d[i]) << '\n';
  }
}

}  // namespace saltation
