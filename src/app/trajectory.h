// Recorded grain states: a compact binary file of snapshots that `saltation render` re-renders
// and `saltation export` converts, without simulating again.
//
// Layout (little-endian):
//   header:  "SALTTRJ1" (8 bytes), u32 format version (1), u32 n, n bytes of JSON:
//            {"scene", "source", "version", "width", "height", "d_mean" (m), "parameters" {...},
//             "effects" [...], "render" {the scene's render table}}
//   frames:  "FRAM" (4 bytes), u32 payload bytes, then the payload:
//            i64 frame index; f64 t, theta, u_star, q_tilde, h0;
//            u32 grains; f32 x[], y[], vx[], vy[], d[]; u8 fixed[];
//            u32 profile nodes; f32 profile_y[], wind_u[], wind_u_log[], concentration[],
//            momentum[]
// A file cut short (a run killed mid-write) reads up to its last whole frame.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "core/model.h"
#include "core/scene.h"
#include "core/sink.h"
#include "core/snapshot.h"

namespace saltation {

inline constexpr char kTrajectoryMagic[8] = {'S', 'A', 'L', 'T', 'T', 'R', 'J', '1'};
inline constexpr std::uint32_t kTrajectoryVersion = 1;

/// The render table as JSON (for the header) and back.
nlohmann::json render_to_json(const RenderSection& render);
RenderSection render_from_json(const nlohmann::json& j);

/// The header JSON of a run of `scene` resolved into `model`.
nlohmann::json trajectory_header(const Scene& scene, const Model& model,
                                 const std::vector<std::string>& effects = {});

/// Writes snapshots as they come (on the simulation's thread; a frame is a few kB per hundred
/// grains). Each frame is flushed, so the file is readable up to the last frame if the process
/// is killed.
class TrajectorySink final : public SnapshotSink {
 public:
  /// Creates the file (and its folder); throws std::runtime_error when it cannot.
  TrajectorySink(const std::string& path, const nlohmann::json& header);
  void consume(Snapshot snapshot) override;
  void finish() override;
  long frames() const { return frames_; }

 private:
  std::string path_;
  std::ofstream out_;
  long frames_ = 0;
};

/// The sink `saltation run --trajectory FILE` attaches.
std::unique_ptr<SnapshotSink> make_trajectory_sink(const std::string& path, const Scene& scene,
                                                   const Model& model);

/// Reads a trajectory frame by frame.
class TrajectoryReader {
 public:
  /// Opens the file and reads its header; throws std::runtime_error when it is not a trajectory.
  explicit TrajectoryReader(const std::string& path);
  const nlohmann::json& header() const { return header_; }
  /// The next frame into `s` (width, height and d_mean from the header); false at the end.
  bool next(Snapshot& s);
  /// True when the file ended inside a frame (the part was ignored).
  bool truncated() const { return truncated_; }

 private:
  /// Bytes from the read position to the end of the file.
  std::uint64_t bytes_left();

  std::string path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  nlohmann::json header_;
  double width_ = 0, height_ = 0, d_mean_ = 0;
  double u_star_max_ = 0;  // m/s, from the header; 0 in files from before it was recorded
  bool truncated_ = false;
};

}  // namespace saltation
