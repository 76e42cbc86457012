#include "core/output.h"

#include <cstdio>
#include <stdexcept>

namespace saltation {

namespace {
std::ofstream open_or_throw(const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("cannot write " + path);
  return out;
}
// Shortest text that reads back to the same double.
std::string num(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}
}  // namespace

void write_timeseries(const std::string& path, const std::vector<Sample>& samples) {
  std::ofstream out = open_or_throw(path);
  out << "t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta\n";
  for (const Sample& s : samples) {
    out << num(s.t) << ',' << num(s.q) << ',' << num(s.q_tilde) << ',' << num(s.q_tilde_air) << ','
        << s.airborne << ',' << num(s.h0) << ',' << num(s.kinetic_energy) << ',' << num(s.theta)
        << '\n';
  }
}

void write_profiles(const std::string& path, const Profiles& p) {
  std::ofstream out = open_or_throw(path);
  out << "y,y_above_h0,u,u_log,u_tau,concentration,momentum_transfer\n";
  for (std::size_t b = 0; b < p.y.size(); ++b) {
    out << num(p.y[b]) << ',' << num(p.y[b] - p.h0_mean) << ',' << num(p.u[b]) << ','
        << num(p.u_log[b]) << ',' << num(p.u_tau[b]) << ',' << num(p.concentration[b]) << ','
        << num(p.momentum[b]) << '\n';
  }
}

void write_json(const std::string& path, const nlohmann::json& doc) {
  std::ofstream out = open_or_throw(path);
  out << doc.dump(2) << '\n';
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
