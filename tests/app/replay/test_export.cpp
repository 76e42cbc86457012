// `saltation export`: extended XYZ and legacy VTK files carry the recorded frames — counts,
// the properties line, fields — and the values read back equal the trajectory's float32 values.
// Each format is read by a small reader written here, as OVITO and ParaView would read it, and
// the XYZ file by ASE itself when python3-ase is installed.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>

namespace fs = std::filesystem;

namespace {

fs::path temp(const std::string& name) {
  return fs::temp_directory_path() /
         ("saltation-export-" + name + "-" + std::to_string(::getpid()));
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

int saltation(const std::string& args, std::string* output = nullptr) {
  const fs::path log = temp("log");
  const int raw = std::system(
      (std::string(SALTATION_EXE) + " " + args + " > " + log.string() + " 2>&1").c_str());
  if (output) *output = slurp(log);
  fs::remove(log);
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

/// One frame of the trajectory (trajectory.h's layout), read here independently.
struct Frame {
  long index = 0;
  double t = 0, theta = 0, q_tilde = 0, h0 = 0;
  std::vector<float> x, y, vx, vy, d;
  std::vector<std::uint8_t> fixed;
};

struct Trajectory {
  nlohmann::json header;
  std::vector<Frame> frames;
};

Trajectory read_trajectory(const fs::path& path) {
  const std::string b = slurp(path);
  std::size_t pos = 8 + 4;
  std::uint32_t len = 0;
  std::memcpy(&len, b.data() + pos, 4);
  pos += 4;
  Trajectory tr;
  tr.header = nlohmann::json::parse(b.substr(pos, len));
  pos += len + 8;  // the header's checksum
  auto get = [&](void* dst, std::size_t n) {
    std::memcpy(dst, b.data() + pos, n);
    pos += n;
  };
  while (pos + 12 <= b.size()) {
    pos += 12;  // "FRAM", size, size inverted
    Frame f;
    std::int64_t index = 0;
    double u_star = 0;
    std::uint32_t n = 0, m = 0;
    get(&index, 8);
    f.index = static_cast<long>(index);
    get(&f.t, 8), get(&f.theta, 8), get(&u_star, 8), get(&f.q_tilde, 8), get(&f.h0, 8);
    get(&n, 4);
    for (auto* a : {&f.x, &f.y, &f.vx, &f.vy, &f.d}) {
      a->resize(n);
      get(a->data(), 4 * n);
    }
    f.fixed.resize(n);
    get(f.fixed.data(), n);
    get(&m, 4);
    pos += 5 * 4 * static_cast<std::size_t>(m) + 8;  // the profiles, the frame's checksum
    tr.frames.push_back(std::move(f));
  }
  return tr;
}

/// Equal as float32 (the files carry 9 significant digits).
void expect_float(double read, float recorded, const std::string& what) {
  EXPECT_EQ(static_cast<float>(read), recorded) << what << ": " << read << " vs " << recorded;
}

class Export : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = temp("run");
    traj_ = dir_ / "small.traj";
    std::string out;
    const int status = saltation(
        "run " + std::string(SALTATION_SOURCE_DIR) +
            "/assets/scenes/test_small_bed.toml --set run.duration=0.03 --set render.fps=100"
            " --no-render -q --out " +
            (dir_ / "run").string() + " --trajectory " + traj_.string(),
        &out);
    ASSERT_EQ(status, 0) << out;
    trajectory_ = read_trajectory(traj_);
    ASSERT_EQ(trajectory_.frames.size(), 3u);
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }
  static inline fs::path dir_, traj_;
  static inline Trajectory trajectory_;
};

}  // namespace

TEST_F(Export, ExtendedXyzHasOneBlockPerFrameAndTheValuesRoundTrip) {
  const fs::path out = dir_ / "xyz";
  std::string log;
  ASSERT_EQ(saltation("export " + traj_.string() + " --format xyz --out " + out.string(), &log), 0)
      << log;
  std::ifstream in(out / "small.xyz");
  ASSERT_TRUE(in) << log;
  const double d_mean = trajectory_.header["d_mean"].get<double>();
  const std::regex lattice(R"re(Lattice="([^"]+)")re"), props(R"(Properties=(\S+))"),
      time(R"((?:^| )Time=(\S+))");
  for (const Frame& f : trajectory_.frames) {
    std::string line;
    ASSERT_TRUE(std::getline(in, line));
    ASSERT_EQ(std::stoul(line), f.x.size());
    ASSERT_TRUE(std::getline(in, line));
    std::smatch m;
    ASSERT_TRUE(std::regex_search(line, m, props)) << line;
    EXPECT_EQ(m[1], "species:S:1:pos:R:3:velo:R:3:radius:R:1:id:I:1:role:S:1");
    ASSERT_TRUE(std::regex_search(line, m, lattice)) << line;
    std::istringstream cell(m[1]);
    std::vector<double> v(9);
    for (double& c : v) cell >> c;
    EXPECT_DOUBLE_EQ(v[0], trajectory_.header["width"].get<double>());
    EXPECT_DOUBLE_EQ(v[4], trajectory_.header["height"].get<double>());
    EXPECT_DOUBLE_EQ(v[8], d_mean);
    for (int k : {1, 2, 3, 5, 6, 7}) EXPECT_EQ(v[k], 0.0);
    ASSERT_TRUE(std::regex_search(line, m, time)) << line;
    EXPECT_DOUBLE_EQ(std::stod(m[1]), f.t);
    EXPECT_NE(line.find("pbc=\"T F F\""), std::string::npos);
    for (std::size_t i = 0; i < f.x.size(); ++i) {
      ASSERT_TRUE(std::getline(in, line));
      std::istringstream row(line);
      std::string species, role;
      double x, y, z, vx, vy, vz, r;
      std::size_t id;
      ASSERT_TRUE(row >> species >> x >> y >> z >> vx >> vy >> vz >> r >> id >> role) << line;
      std::string extra;
      EXPECT_FALSE(row >> extra) << "11 columns: " << line;
      EXPECT_EQ(species, "Si");  // an element symbol: quartz
      EXPECT_EQ(id, i);
      EXPECT_EQ(role, f.fixed[i] ? "fixed" : "mobile");
      expect_float(x, f.x[i], "x");
      expect_float(y, f.y[i], "y");
      expect_float(vx, f.vx[i], "vx");
      expect_float(vy, f.vy[i], "vy");
      expect_float(r, 0.5f * f.d[i], "radius");
      EXPECT_EQ(z, 0.0);
      EXPECT_EQ(vz, 0.0);
    }
  }
  std::string rest;
  EXPECT_FALSE(std::getline(in, rest)) << "nothing after the last frame";
}

TEST_F(Export, VtkPolydataHasOneFilePerFrameWithRadiusAndVelocity) {
  const fs::path out = dir_ / "vtk";
  std::string log;
  ASSERT_EQ(saltation("export " + traj_.string() + " --format vtk --out " + out.string(), &log), 0)
      << log;
  nlohmann::json series;
  std::ifstream(out / "frames.vtk.series") >> series;
  ASSERT_EQ(series["files"].size(), trajectory_.frames.size());
  for (std::size_t k = 0; k < trajectory_.frames.size(); ++k) {
    const Frame& f = trajectory_.frames[k];
    const std::size_t n = f.x.size();
    EXPECT_DOUBLE_EQ(series["files"][k]["time"].get<double>(), f.t);
    std::ifstream in(out / series["files"][k]["name"].get<std::string>());
    ASSERT_TRUE(in);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line, "# vtk DataFile Version 3.0");
    std::getline(in, line);  // title
    std::getline(in, line);
    EXPECT_EQ(line, "ASCII");
    std::getline(in, line);
    EXPECT_EQ(line, "DATASET POLYDATA");
    // Sections in any order, as a VTK reader takes them.
    std::map<std::string, std::vector<double>> field;
    std::vector<double> points, radius, velocity, fixed;
    std::size_t vertices = 0;
    std::string word;
    while (in >> word) {
      if (word == "FIELD") {
        std::string name;
        int arrays = 0;
        in >> name >> arrays;
        for (int a = 0; a < arrays; ++a) {
          std::string array, type;
          int comps = 0, tuples = 0;
          in >> array >> comps >> tuples >> type;
          std::vector<double> v(static_cast<std::size_t>(comps * tuples));
          for (double& x : v) in >> x;
          field[array] = v;
        }
      } else if (word == "POINTS") {
        std::size_t count;
        std::string type;
        in >> count >> type;
        EXPECT_EQ(count, n);
        EXPECT_EQ(type, "float");
        points.resize(3 * count);
        for (double& x : points) in >> x;
      } else if (word == "VERTICES") {
        std::size_t cells, size;
        in >> cells >> size;
        EXPECT_EQ(cells, n);
        EXPECT_EQ(size, 2 * n);
        for (std::size_t c = 0; c < cells; ++c) {
          std::size_t one, id;
          in >> one >> id;
          EXPECT_EQ(one, 1u);
          EXPECT_EQ(id, c);
        }
        vertices = cells;
      } else if (word == "POINT_DATA") {
        std::size_t count;
        in >> count;
        EXPECT_EQ(count, n);
      } else if (word == "SCALARS") {
        std::string name, type, lookup, table;
        int comps;
        in >> name >> type >> comps >> lookup >> table;
        EXPECT_EQ(lookup, "LOOKUP_TABLE");
        std::vector<double>& dst = name == "radius" ? radius : fixed;
        EXPECT_TRUE(name == "radius" || name == "fixed") << name;
        dst.resize(n);
        for (double& x : dst) in >> x;
      } else if (word == "VECTORS") {
        std::string name, type;
        in >> name >> type;
        EXPECT_EQ(name, "velocity");
        velocity.resize(3 * n);
        for (double& x : velocity) in >> x;
      } else {
        ADD_FAILURE() << "unexpected word " << word;
        break;
      }
    }
    ASSERT_EQ(points.size(), 3 * n);
    ASSERT_EQ(radius.size(), n);
    ASSERT_EQ(velocity.size(), 3 * n);
    EXPECT_EQ(vertices, n);
    ASSERT_EQ(field["TIME"].size(), 1u);
    EXPECT_DOUBLE_EQ(field["TIME"][0], f.t);
    EXPECT_DOUBLE_EQ(field["THETA"][0], f.theta);
    for (std::size_t i = 0; i < n; ++i) {
      expect_float(points[3 * i], f.x[i], "x");
      expect_float(points[3 * i + 1], f.y[i], "y");
      EXPECT_EQ(points[3 * i + 2], 0.0);
      expect_float(radius[i], 0.5f * f.d[i], "radius");
      expect_float(velocity[3 * i], f.vx[i], "vx");
      expect_float(velocity[3 * i + 1], f.vy[i], "vy");
      EXPECT_EQ(fixed[i], f.fixed[i] ? 1.0 : 0.0);
    }
  }
}

TEST_F(Export, AnUnknownFormatIsRefused) {
  std::string log;
  EXPECT_EQ(saltation("export " + traj_.string() + " --format pdb", &log), 2);
  EXPECT_NE(log.find("pdb"), std::string::npos) << log;
}

// ASE (3.22, Debian 12's python3-ase) reads the file: frames, grains, cell, periodicity, ids,
// roles and values; before the species were element symbols it stopped with KeyError: 'Floor'.
TEST_F(Export, AseReadsTheExtendedXyz) {
  // Debian's python3-ase is in /usr/bin/python3's packages; a python3 earlier on PATH (pyenv, a
  // virtual environment) may not see it.
  std::string python;
  for (const char* p : {"python3", "/usr/bin/python3"})
    if (std::system((std::string(p) + " -c 'import ase.io' > /dev/null 2>&1").c_str()) == 0) {
      python = p;
      break;
    }
  if (python.empty()) GTEST_SKIP() << "python3-ase is not installed (scripts/install-deps.sh)";
  const fs::path out = dir_ / "ase", script = dir_ / "read.py", json = dir_ / "ase.json";
  std::string log;
  ASSERT_EQ(saltation("export " + traj_.string() + " --format xyz --out " + out.string(), &log), 0)
      << log;
  std::ofstream(script) << R"(import ase.io, json, sys
frames = ase.io.read(sys.argv[1], index=":", format="extxyz")
json.dump([{"n": len(a), "cell": a.cell.array.tolist(), "pbc": a.pbc.tolist(),
            "symbols": sorted(set(a.get_chemical_symbols())), "id": a.arrays["id"].tolist(),
            "role": a.arrays["role"].tolist(), "x": a.positions[:, 0].tolist(),
            "vy": a.arrays["velo"][:, 1].tolist(), "radius": a.arrays["radius"].tolist(),
            "time": float(a.info["Time"])} for a in frames], open(sys.argv[2], "w"))
)";
  const std::string cmd = python + " " + script.string() + " " + (out / "small.xyz").string() +
                          " " + json.string() + " > " + (dir_ / "ase.log").string() + " 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << slurp(dir_ / "ase.log");
  nlohmann::json frames;
  std::ifstream(json) >> frames;
  ASSERT_EQ(frames.size(), trajectory_.frames.size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const Frame& f = trajectory_.frames[k];
    const nlohmann::json& a = frames[k];
    ASSERT_EQ(a["n"].get<std::size_t>(), f.x.size());
    EXPECT_DOUBLE_EQ(a["time"].get<double>(), f.t);
    EXPECT_DOUBLE_EQ(a["cell"][0][0].get<double>(), trajectory_.header["width"].get<double>());
    EXPECT_DOUBLE_EQ(a["cell"][1][1].get<double>(), trajectory_.header["height"].get<double>());
    EXPECT_DOUBLE_EQ(a["cell"][2][2].get<double>(), trajectory_.header["d_mean"].get<double>());
    EXPECT_EQ(a["cell"][0][1], 0.0);
    EXPECT_EQ(a["pbc"], nlohmann::json({true, false, false}));
    EXPECT_EQ(a["symbols"], nlohmann::json({"Si"}));
    for (std::size_t i = 0; i < f.x.size(); ++i) {
      EXPECT_EQ(a["id"][i], i);
      EXPECT_EQ(a["role"][i], f.fixed[i] ? "fixed" : "mobile");
      expect_float(a["x"][i].get<double>(), f.x[i], "x");
      expect_float(a["vy"][i].get<double>(), f.vy[i], "vy");
      expect_float(a["radius"][i].get<double>(), 0.5f * f.d[i], "radius");
    }
  }
}
