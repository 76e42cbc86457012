// Files a run writes: summary.json, timeseries.csv, profiles.csv and grains.csv.
#pragma once

#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/measure.h"
#include "core/world.h"

namespace saltation {

/// Writes timeseries.csv (t,q,q_tilde,q_tilde_air,airborne,h0,kinetic_energy,theta).
void write_timeseries(const std::string& path, const std::vector<Sample>& samples);
/// Reads a timeseries.csv back (columns found by name; a missing column reads as 0). Throws
/// std::runtime_error naming the file and line when it cannot be read or a cell is not a number.
std::vector<Sample> read_timeseries(const std::string& path);
/// Writes profiles.csv (y,y_above_h0,u,u_log,u_tau,concentration,momentum_transfer).
void write_profiles(const std::string& path, const Profiles& profiles);
/// Writes a JSON document (pretty, with a trailing newline).
void write_json(const std::string& path, const nlohmann::json& doc);

/// Streams grains.csv (t,id,x,y,vx,vy,d): one block of mobile grains per output time.
class GrainsWriter {
 public:
  explicit GrainsWriter(const std::string& path);
  void write(const World& world);

 private:
  std::ofstream out_;
};

}  // namespace saltation
