#include "app/replay/trajectory.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "core/provenance.h"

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
  put<std::uint64_t>(buf, fingerprint(buf));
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
  std::string f("FRAM");
  f.reserve(4 + 8 + p.size() + 8);
  put<std::uint32_t>(f, static_cast<std::uint32_t>(p.size()));
  put<std::uint32_t>(f, ~static_cast<std::uint32_t>(p.size()));
  f += p;
  put<std::uint64_t>(f, fingerprint(f));
  out_.write(f.data(), static_cast<std::streamsize>(f.size()));
  out_.flush();
  if (!out_) throw std::runtime_error("trajectory: cannot write " + path_);
  ++frames_;
}

void TrajectorySink::finish() {
  if (!out_.is_open()) return;
  out_.close();
  if (out_.fail()) throw std::runtime_error("trajectory: cannot write " + path_);
}

namespace {

// Whether one byte can be written into `folder`: a file of this process made there and removed.
// Empty when it can; else why not (a read-only or full disk, no permission).
std::string cannot_write_in(const fs::path& folder) {
  const fs::path probe = folder / (".saltation-probe-" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0600);
  if (fd < 0) return std::strerror(errno);
  const bool written = ::write(fd, "S", 1) == 1;
  const int error = written ? 0 : errno;
  ::close(fd);
  ::unlink(probe.c_str());
  return written ? "" : std::strerror(error != 0 ? error : EIO);
}

// An absolute, normal path without a trailing separator, for comparing folders.
fs::path normal(const fs::path& p) {
  fs::path n = fs::absolute(p).lexically_normal();
  return n.has_filename() ? n : n.parent_path();
}

// Whether `p` is `base` or lies inside it (lexically).
bool within(const fs::path& p, const fs::path& base) {
  const fs::path a = normal(p), b = normal(base);
  return std::mismatch(b.begin(), b.end(), a.begin(), a.end()).first == b.end();
}

}  // namespace

std::string trajectory_path(const std::string& file, const std::string& out) {
  const fs::path given(file);
  const fs::path path = fs::path(out) / given;  // an absolute FILE stays what it is
  auto refuse = [&](const std::string& why) {
    return InputError("--trajectory " + file + ": " + why);
  };
  if (given.is_relative()) {
    const fs::path inside = given.lexically_normal();
    if (!inside.empty() && *inside.begin() == "..")
      throw refuse("a relative FILE lands in the output folder " + out +
                   ", and this one leaves it (..); give a file name in it, or an absolute path");
  }
  const std::string name = path.lexically_normal().filename().string();
  std::error_code ec;
  if (name.empty() || name == "." || name == ".." || fs::is_directory(path, ec))
    throw refuse("is a folder; give a file name (e.g. run.traj)");
  // Its folder must be there, or be made with the output folder (the folder itself, one inside
  // it, or one above it): a typo in a path makes no folders elsewhere.
  fs::path folder = path.parent_path();
  if (!fs::exists(folder, ec) && !within(folder, out) && !within(out, folder))
    throw refuse("its folder " + folder.string() +
                 " does not exist (the run makes no folder but the output folder " + out + ")");
  while (!folder.empty() && !fs::exists(folder, ec)) folder = folder.parent_path();
  if (folder.empty()) folder = ".";
  if (!fs::is_directory(folder, ec)) throw refuse(folder.string() + " is not a folder");
  const fs::file_status status = fs::status(path, ec);
  if (!fs::exists(status)) {
    if (const std::string why = cannot_write_in(folder); !why.empty())
      throw refuse("cannot write in " + folder.string() + " (" + why + ")");
    return path.string();
  }
  // An existing file is opened, not changed; a device takes a byte (/dev/null swallows it,
  // /dev/full refuses it).
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    throw refuse(std::string("cannot open it for writing (") + std::strerror(errno) + ")");
  std::string why;
  if (::isatty(fd))
    why = "is a terminal (a trajectory is a binary file)";
  else if (fs::is_character_file(status) && ::write(fd, "S", 1) != 1)
    why = std::string("cannot write it (") + std::strerror(errno) + ")";
  ::close(fd);
  if (!why.empty()) throw refuse(why);
  return path.string();
}

std::unique_ptr<SnapshotSink> make_trajectory_sink(const std::string& path, const Scene& scene,
                                                   const Model& model) {
  return std::make_unique<TrajectorySink>(path, trajectory_header(scene, model));
}

// ---- Reading -------------------------------------------------------------------------------

namespace {

class Cursor {
 public:
  Cursor(const std::string& data, std::size_t pos) : data_(data), pos_(pos) {}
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
  bool at_end() const { return pos_ == data_.size(); }

 private:
  void need(std::size_t bytes) const {
    if (bytes > data_.size() - pos_) throw std::runtime_error("frame payload too short");
  }
  const std::string& data_;
  std::size_t pos_;
};

constexpr std::size_t kFrameHead = 12;  // "FRAM", u32 payload bytes, u32 the same inverted

template <class T>
T load(const char* at) {
  T v;
  std::memcpy(&v, at, sizeof v);
  return v;
}

}  // namespace

TrajectoryReader::TrajectoryReader(const std::string& path)
    : path_(path), in_(path, std::ios::binary) {
  if (!in_) throw InputError(path + ": cannot open");
  std::error_code ec;
  file_size_ = std::filesystem::file_size(path, ec);
  if (ec) throw InputError(path + ": cannot open (" + ec.message() + ")");
  // The header's bytes as read, for its checksum: magic, version, length, JSON.
  std::string head(16, '\0');
  in_.read(head.data(), 8);
  if (!in_ || std::memcmp(head.data(), kTrajectoryMagic, sizeof kTrajectoryMagic) != 0)
    throw InputError(path + ": not a saltation trajectory (no SALTTRJ1 header)");
  in_.read(head.data() + 8, 8);
  if (!in_) throw InputError(path + ": header cut short");
  const auto version = load<std::uint32_t>(head.data() + 8);
  const auto length = load<std::uint32_t>(head.data() + 12);
  // Version 1 files are refused rather than read without checks: a damaged one would be used
  // silently, and a run records its trajectory again bit for bit.
  if (version == 1)
    throw InputError(path +
                     ": trajectory format version 1, written by an older saltation "
                     "without checksums; record it again with this saltation (saltation run "
                     "SCENE --trajectory FILE)");
  if (version != kTrajectoryVersion)
    throw InputError(path + ": trajectory format version " + std::to_string(version) +
                     " (this build reads " + std::to_string(kTrajectoryVersion) + ")");
  // Bounded by the file's size, so a damaged length allocates nothing huge.
  if (std::uint64_t{length} + 8 > bytes_left())
    throw InputError(path + ": header cut short or damaged (" + std::to_string(length) +
                     " bytes announced, " + std::to_string(bytes_left()) + " in the file)");
  head.resize(16 + std::size_t{length});
  in_.read(head.data() + 16, length);
  std::uint64_t sum = 0;
  in_.read(reinterpret_cast<char*>(&sum), sizeof sum);
  if (!in_) throw InputError(path + ": header cut short");
  if (fingerprint(head) != sum)
    throw InputError(path +
                     ": damaged trajectory: the header does not match its checksum "
                     "(the file was changed after it was written)");
  try {
    header_ = nlohmann::json::parse(head.substr(16));
    if (!header_.is_object())
      throw InputError("it must be a JSON object (got " + header_.dump().substr(0, 80) + ")");
    // Every frame is drawn and exported in this box: one of no size is no recorded run.
    auto size = [&](const char* key) {
      const nlohmann::json* v = header_.contains(key) ? &header_[key] : nullptr;
      if (!v || !v->is_number() || !(v->get<double>() > 0) || !std::isfinite(v->get<double>()))
        throw InputError(std::string("\"") + key + "\" must be a length > 0 in m (got " +
                         (v ? v->dump().substr(0, 80) : "none") + ")");
      return v->get<double>();
    };
    width_ = size("width");
    height_ = size("height");
    d_mean_ = size("d_mean");
    // The keys the replay reads later, checked here, so a bad one is a bad file, not a crash.
    for (const char* key : {"parameters", "render"})
      if (header_.contains(key) && !header_[key].is_object())
        throw InputError(std::string("\"") + key + "\" must be an object");
    if (header_.contains("scene")) {
      // The scene's name names the replay's outputs: it must not lead out of their folder.
      const auto& scene = header_["scene"];
      if (!scene.is_string() || scene.get<std::string>().empty() ||
          scene.get<std::string>().find_first_of("/\\") != std::string::npos ||
          scene.get<std::string>() == "." || scene.get<std::string>() == "..")
        throw InputError("\"scene\" must be a name without / or \\ (got " + scene.dump() + ")");
    }
    const nlohmann::json parameters = header_.value("parameters", nlohmann::json::object());
    if (parameters.contains("u_star_max") && !parameters["u_star_max"].is_number())
      throw InputError("\"parameters.u_star_max\" must be a number (got " +
                       parameters["u_star_max"].dump().substr(0, 80) + ")");
    u_star_max_ = parameters.value("u_star_max", 0.0);
  } catch (const std::runtime_error& e) {
    throw InputError(path + ": bad trajectory header: " + e.what());
  } catch (const nlohmann::json::exception& e) {
    throw InputError(path + ": bad trajectory header: " + e.what());
  }

  // Every frame is checked now, so that a damaged one refuses the file before a replay or an
  // export has written anything from it.
  const auto first = in_.tellg();
  Snapshot scratch;
  Read r;
  while ((r = read_frame()) == Read::kFrame) parse_frame(scratch);
  truncated_ = r == Read::kCut;
  frames_ = frames_read_;
  frames_read_ = 0;
  in_.clear();
  in_.seekg(first);
}

std::uint64_t TrajectoryReader::bytes_left() {
  const auto at = in_.tellg();
  return at < 0 ? 0
                : file_size_ - std::min<std::uint64_t>(file_size_, static_cast<std::uint64_t>(at));
}

InputError TrajectoryReader::damaged(const std::string& why) const {
  return InputError(path_ + ": damaged trajectory: frame " + std::to_string(frames_read_) +
                    " (at byte " + std::to_string(frame_at_) + ") " + why +
                    " (the file was changed after it was written)");
}

TrajectoryReader::Read TrajectoryReader::read_frame() {
  frame_at_ = static_cast<std::uint64_t>(in_.tellg());
  const std::uint64_t left = bytes_left();
  if (left == 0) return Read::kEnd;
  if (left < kFrameHead) return Read::kCut;
  frame_.resize(kFrameHead);
  in_.read(frame_.data(), kFrameHead);
  if (!in_) return Read::kCut;
  const auto length = load<std::uint32_t>(frame_.data() + 4);
  if (std::memcmp(frame_.data(), "FRAM", 4) != 0) throw damaged("does not start with its FRAM tag");
  if (load<std::uint32_t>(frame_.data() + 8) != ~length)
    throw damaged("has two lengths that disagree");
  // The two lengths agree, so a frame that runs past the end of the file was cut short (a run
  // killed while writing it), not damaged; it is never allocated.
  if (std::uint64_t{length} + 8 > bytes_left()) return Read::kCut;
  frame_.resize(kFrameHead + std::size_t{length});
  in_.read(frame_.data() + kFrameHead, length);
  std::uint64_t sum = 0;
  in_.read(reinterpret_cast<char*>(&sum), sizeof sum);
  if (!in_) return Read::kCut;
  if (fingerprint(frame_) != sum) throw damaged("does not match its checksum");
  ++frames_read_;
  return Read::kFrame;
}

void TrajectoryReader::parse_frame(Snapshot& s) const {
  try {
    Cursor c(frame_, kFrameHead);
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
    if (!c.at_end()) throw InputError("frame payload too long");
  } catch (const std::runtime_error& e) {
    // Only a writer that disagrees with this reader gets here: the checksum matched.
    throw InputError(path_ + ": bad trajectory frame " + std::to_string(frames_read_ - 1) + ": " +
                     e.what());
  }
}

bool TrajectoryReader::next(Snapshot& s) {
  if (frames_read_ == frames_) return false;
  if (read_frame() != Read::kFrame)
    throw InputError(path_ + ": frame " + std::to_string(frames_read_) +
                     " is gone (the file changed while it was read)");
  parse_frame(s);
  return true;
}

}  // namespace saltation
