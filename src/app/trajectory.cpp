#include "app/trajectory.h"

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

namespace saltation {

namespace fs = std::filesystem;

nlohmann::json render_to_json(const RenderSection& r) {
  return {{"enabled", r.enabled},
          {"fps", r.fps},
          {"playback_fps", r.playback_fps},
          {"trails", r.trails},
          {"title", r.title},
          {"width", r.width},
          {"height", r.height},
          {"color_by", r.color_by},
          {"overlays", r.overlays},
          {"movie", r.movie},
          {"color_min", r.color_min},
          {"color_max", r.color_max},
          {"t_start", r.t_start},
          {"t_end", r.t_end},
          {"view_x", r.view_x},
          {"view_y", r.view_y},
          {"view_width", r.view_width},
          {"view_height", r.view_height}};
}

RenderSection render_from_json(const nlohmann::json& j) {
  RenderSection r;
  r.enabled = j.value("enabled", r.enabled);
  r.fps = j.value("fps", r.fps);
  // Files written before these keys existed replay in real time, without trails or title.
  r.playback_fps = j.value("playback_fps", r.fps);
  r.trails = j.value("trails", r.trails);
  r.title = j.value("title", r.title);
  r.width = j.value("width", r.width);
  r.height = j.value("height", r.height);
  r.color_by = j.value("color_by", r.color_by);
  r.overlays = j.value("overlays", r.overlays);
  r.movie = j.value("movie", r.movie);
  r.color_min = j.value("color_min", r.color_min);
  r.color_max = j.value("color_max", r.color_max);
  r.t_start = j.value("t_start", r.t_start);
  r.t_end = j.value("t_end", r.t_end);
  r.view_x = j.value("view_x", r.view_x);
  r.view_y = j.value("view_y", r.view_y);
  r.view_width = j.value("view_width", r.view_width);
  r.view_height = j.value("view_height", r.view_height);
  return r;
}

nlohmann::json trajectory_header(const Scene& scene, const Model& model,
                                 const std::vector<std::string>& effects) {
  nlohmann::json h;
  h["scene"] = scene.name;
  h["source"] = scene.source;
  h["version"] = SALTATION_VERSION;
  h["width"] = model.width;
  h["height"] = model.height;
  h["d_mean"] = model.d_mean;
  h["parameters"] = {{"theta", model.theta},
                     {"u_star", model.u_star},
                     // The largest u* the scene's events reach: a replay's run-wide scales.
                     {"u_star_max", model.wind_on ? model.shear_velocity(model.theta_max) : 0.0},
                     {"dt", model.dt},
                     {"t_c", model.t_contact},
                     {"rho_s", model.rho_s},
                     {"gravity", model.gravity},
                     {"q_unit", model.q_unit},
                     {"seed", scene.run.seed},
                     {"duration", scene.run.duration},
                     {"wind", scene.wind.enabled},
                     {"lift", scene.wind.lift},
                     {"feedback", scene.wind.feedback},
                     {"perturbation_probability", scene.perturbation.probability},
                     {"restitution", model.restitution}};
  h["effects"] = effects;
  h["render"] = render_to_json(scene.render);
  return h;
}

// ---- Writing -------------------------------------------------------------------------------

namespace {

template <class T>
void put(std::string& buf, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  buf.append(b, sizeof(T));
}

template <class T>
void put_array(std::string& buf, const std::vector<T>& v, std::size_t n) {
  if (v.size() != n) throw std::runtime_error("trajectory: snapshot arrays of unequal length");
  if (n) buf.append(reinterpret_cast<const char*>(v.data()), n * sizeof(T));
}

}  // namespace

TrajectorySink::TrajectorySink(const std::string& path, const nlohmann::json& header)
    : path_(path) {
  const fs::path p(path);
  std::error_code ec;
  if (p.has_parent_path()) fs::create_directories(p.parent_path(), ec);
  out_.open(path, std::ios::binary | std::ios::trunc);
  if (!out_) throw std::runtime_error("trajectory: cannot create " + path);
  const std::string text = header.dump();
  std::string buf(kTrajectoryMagic, sizeof kTrajectoryMagic);
  put<std::uint32_t>(buf, kTrajectoryVersion);
  put<std::uint32_t>(buf, static_cast<std::uint32_t>(text.size()));
  buf += text;
  out_.write(buf.data(), static_cast<std::streamsize>(buf.size()));
  out_.flush();
  if (!out_) throw std::runtime_error("trajectory: cannot write " + path);
}

// s.caption is not recorded: the frame layout predates captions and stays as it is, so a replay
// (saltation render) draws its frames without the scene's captions.
void TrajectorySink::consume(Snapshot s) {
  const std::size_t n = s.x.size();
  const std::size_t m = s.profile_y.size();
  std::string p;
  p.reserve(64 + n * 21 + m * 20);
  put<std::int64_t>(p, s.frame);
  for (double v : {s.t, s.theta, s.u_star, s.q_tilde, s.h0}) put<double>(p, v);
  put<std::uint32_t>(p, static_cast<std::uint32_t>(n));
  for (const auto* a : {&s.x, &s.y, &s.vx, &s.vy, &s.d}) put_array(p, *a, n);
  put_array(p, s.fixed, n);
  put<std::uint32_t>(p, static_cast<std::uint32_t>(m));
  for (const auto* a : {&s.profile_y, &s.wind_u, &s.wind_u_log, &s.concentration, &s.momentum})
    put_array(p, *a, m);
  std::string head("FRAM");
  put<std::uint32_t>(head, static_cast<std::uint32_t>(p.size()));
  out_.write(head.data(), static_cast<std::streamsize>(head.size()));
  out_.write(p.data(), static_cast<std::streamsize>(p.size()));
  out_.flush();
  if (!out_) throw std::runtime_error("trajectory: cannot write " + path_);
  ++frames_;
}

void TrajectorySink::finish() {
  if (!out_.is_open()) return;
  out_.close();
  if (out_.fail()) throw std::runtime_error("trajectory: cannot write " + path_);
}

std::unique_ptr<SnapshotSink> make_trajectory_sink(const std::string& path, const Scene& scene,
                                                   const Model& model) {
  return std::make_unique<TrajectorySink>(path, trajectory_header(scene, model));
}

// ---- Reading -------------------------------------------------------------------------------

namespace {

class Cursor {
 public:
  explicit Cursor(const std::string& data) : data_(data) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, data_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void get_array(std::vector<T>& v, std::size_t n) {
    need(n * sizeof(T));
    v.resize(n);
    if (n) std::memcpy(v.data(), data_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }

 private:
  void need(std::size_t bytes) const {
    if (pos_ + bytes > data_.size()) throw std::runtime_error("frame payload too short");
  }
  const std::string& data_;
  std::size_t pos_ = 0;
};

}  // namespace

TrajectoryReader::TrajectoryReader(const std::string& path)
    : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw std::runtime_error(path + ": cannot open");
  std::error_code ec;
  file_size_ = std::filesystem::file_size(path, ec);
  if (ec) throw std::runtime_error(path + ": cannot open (" + ec.message() + ")");
  char magic[8];
  std::uint32_t version = 0, length = 0;
  in_.read(magic, sizeof magic);
  if (!in_ || std::memcmp(magic, kTrajectoryMagic, sizeof magic) != 0)
    throw std::runtime_error(path + ": not a saltation trajectory (no SALTTRJ1 header)");
  in_.read(reinterpret_cast<char*>(&version), sizeof version);
  in_.read(reinterpret_cast<char*>(&length), sizeof length);
  if (!in_ || version != kTrajectoryVersion)
    throw std::runtime_error(path + ": trajectory format version " + std::to_string(version) +
                             " (this build reads " + std::to_string(kTrajectoryVersion) + ")");
  if (length > bytes_left())
    throw std::runtime_error(path + ": header cut short (" + std::to_string(length) +
                             " bytes announced, " + std::to_string(bytes_left()) + " in the file)");
  std::string text(length, '\0');
  in_.read(text.data(), length);
  if (!in_) throw std::runtime_error(path + ": header cut short");
  try {
    header_ = nlohmann::json::parse(text);
    width_ = header_.at("width").get<double>();
    height_ = header_.at("height").get<double>();
    d_mean_ = header_.at("d_mean").get<double>();
    // The keys the replay reads later, checked here, so a bad one is a bad file, not a crash.
    for (const char* key : {"parameters", "render"})
      if (header_.contains(key) && !header_[key].is_object())
        throw std::runtime_error(std::string("\"") + key + "\" must be an object");
    if (header_.contains("scene")) {
      // The scene's name names the replay's outputs: it must not lead out of their folder.
      const auto& scene = header_["scene"];
      if (!scene.is_string() || scene.get<std::string>().empty() ||
          scene.get<std::string>().find_first_of("/\\") != std::string::npos ||
          scene.get<std::string>() == "." || scene.get<std::string>() == "..")
        throw std::runtime_error("\"scene\" must be a name without / or \\ (got " + scene.dump() +
                                 ")");
    }
    u_star_max_ = header_.value("parameters", nlohmann::json::object()).value("u_star_max", 0.0);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(path + ": bad trajectory header: " + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(path + ": bad trajectory header: " + e.what());
  }
}

std::uint64_t TrajectoryReader::bytes_left() {
  const auto at = in_.tellg();
  return at < 0 ? 0
                : file_size_ - std::min<std::uint64_t>(file_size_, static_cast<std::uint64_t>(at));
}

bool TrajectoryReader::next(Snapshot& s) {
  if (truncated_) return false;
  char tag[4];
  std::uint32_t length = 0;
  in_.read(tag, sizeof tag);
  if (in_.gcount() == 0) return false;  // the clean end
  in_.read(reinterpret_cast<char*>(&length), sizeof length);
  // A length beyond the end of the file is a cut or damaged frame: not read, never allocated.
  if (!in_ || std::memcmp(tag, "FRAM", 4) != 0 || length > bytes_left()) {
    truncated_ = true;
    return false;
  }
  std::string payload(length, '\0');
  in_.read(payload.data(), length);
  if (!in_) {
    truncated_ = true;
    return false;
  }
  try {
    Cursor c(payload);
    s = Snapshot{};
    s.frame = static_cast<long>(c.get<std::int64_t>());
    s.t = c.get<double>();
    s.theta = c.get<double>();
    s.u_star = c.get<double>();
    s.u_star_max = std::max(s.u_star, u_star_max_);  // as the run's snapshots had it
    s.q_tilde = c.get<double>();
    s.h0 = c.get<double>();
    s.width = width_;
    s.height = height_;
    s.d_mean = d_mean_;
    const std::size_t n = c.get<std::uint32_t>();
    for (auto* a : {&s.x, &s.y, &s.vx, &s.vy, &s.d}) c.get_array(*a, n);
    c.get_array(s.fixed, n);
    const std::size_t m = c.get<std::uint32_t>();
    for (auto* a : {&s.profile_y, &s.wind_u, &s.wind_u_log, &s.concentration, &s.momentum})
      c.get_array(*a, m);
  } catch (const std::runtime_error&) {
    truncated_ = true;
    return false;
  }
  return true;
}

}  // namespace saltation
