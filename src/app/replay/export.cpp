#include "app/replay/export.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace saltation {

namespace fs = std::filesystem;

namespace {

// The columns of an XYZ block (export.h describes them).
constexpr const char* kXyzProperties = "species:S:1:pos:R:3:velo:R:3:radius:R:1:id:I:1:role:S:1";

// float32 values round-trip through 9 significant digits; doubles through 17.
std::string f32(float v) {
  char s[32];
  std::snprintf(s, sizeof s, "%.9g", static_cast<double>(v));
  return s;
}
std::string f64(double v) {
  // The shortest form that reads back as the same double.
  char s[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(s, sizeof s, "%.*g", digits, v);
    if (std::strtod(s, nullptr) == v) break;
  }
  return s;
}

std::string frame_name(long index, const char* ext) {
  char s[40];
  std::snprintf(s, sizeof s, "frame_%06ld.%s", index, ext);
  return s;
}

}  // namespace

long export_xyz(TrajectoryReader& reader, const std::string& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error("export: cannot create " + path);
  const double depth = reader.header().at("d_mean").get<double>();
  long frames = 0;
  Snapshot s;
  std::string block;
  while (reader.next(s)) {
    const std::size_t n = s.x.size();
    block.clear();
    block += std::to_string(n) + "\n";
    block += "Lattice=\"" + f64(s.width) + " 0 0 0 " + f64(s.height) + " 0 0 0 " + f64(depth) +
             "\" Properties=" + std::string(kXyzProperties) + " Time=" + f64(s.t) +
             " frame=" + std::to_string(s.frame) + " theta=" + f64(s.theta) +
             " u_star=" + f64(s.u_star) + " q_tilde=" + f64(s.q_tilde) + " h0=" + f64(s.h0) +
             " pbc=\"T F F\"\n";
    // Every grain is quartz (Si: ASE takes only element symbols); the role tells the
    // floor's fixed grains from the mobile ones. A grain's index is its id in every frame.
    for (std::size_t i = 0; i < n; ++i)
      block += "Si " + f32(s.x[i]) + " " + f32(s.y[i]) + " 0 " + f32(s.vx[i]) + " " + f32(s.vy[i]) +
               " 0 " + f32(0.5f * s.d[i]) + " " + std::to_string(i) +
               (s.fixed[i] ? " fixed\n" : " mobile\n");
    out << block;
    ++frames;
  }
  out.close();
  if (out.fail()) throw std::runtime_error("export: cannot write " + path);
  return frames;
}

long export_vtk(TrajectoryReader& reader, const std::string& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error("export: cannot create " + dir + ": " + ec.message());
  nlohmann::ordered_json series = {{"file-series-version", "1.0"},
                                   {"files", nlohmann::ordered_json::array()}};
  long frames = 0;
  Snapshot s;
  std::string text;
  while (reader.next(s)) {
    const std::size_t n = s.x.size();
    const std::string name = frame_name(s.frame, "vtk");
    text.clear();
    text += "# vtk DataFile Version 3.0\n";
    text += "saltation " + reader.header().value("scene", std::string()) + " frame " +
            std::to_string(s.frame) + " t = " + f64(s.t) + " s\n";
    text += "ASCII\nDATASET POLYDATA\n";
    text += "FIELD FieldData 4\n";
    text += "TIME 1 1 double\n" + f64(s.t) + "\n";
    text += "THETA 1 1 double\n" + f64(s.theta) + "\n";
    text += "Q_TILDE 1 1 double\n" + f64(s.q_tilde) + "\n";
    text += "H0 1 1 double\n" + f64(s.h0) + "\n";
    text += "POINTS " + std::to_string(n) + " float\n";
    for (std::size_t i = 0; i < n; ++i) text += f32(s.x[i]) + " " + f32(s.y[i]) + " 0\n";
    text += "VERTICES " + std::to_string(n) + " " + std::to_string(2 * n) + "\n";
    for (std::size_t i = 0; i < n; ++i) text += "1 " + std::to_string(i) + "\n";
    text += "POINT_DATA " + std::to_string(n) + "\n";
    text += "SCALARS radius float 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) text += f32(0.5f * s.d[i]) + "\n";
    text += "VECTORS velocity float\n";
    for (std::size_t i = 0; i < n; ++i) text += f32(s.vx[i]) + " " + f32(s.vy[i]) + " 0\n";
    text += "SCALARS fixed int 1\nLOOKUP_TABLE default\n";
    for (std::size_t i = 0; i < n; ++i) text += s.fixed[i] ? "1\n" : "0\n";
    const fs::path path = fs::path(dir) / name;
    std::ofstream out(path);
    out << text;
    out.close();
    if (out.fail()) throw std::runtime_error("export: cannot write " + path.string());
    series["files"].push_back({{"name", name}, {"time", s.t}});
    ++frames;
  }
  const fs::path path = fs::path(dir) / "frames.vtk.series";
  std::ofstream out(path);
  out << series.dump(2) << "\n";
  out.close();
  if (out.fail()) throw std::runtime_error("export: cannot write " + path.string());
  return frames;
}

}  // namespace saltation
