// Recorded grain states: a compact binary file of snapshots that `saltation render` re-renders
// and `saltation export` converts, without simulating again.
//
// Layout (little-endian):
//   header:  "SALTTRJ1" (8 bytes), u32 format version (2), u32 n, n bytes of JSON:
//            {"scene", "source", "version", "width", "height", "d_mean" (m), "parameters" {...},
//             "effects" [...], "render" {the scene's render table}},
//            u64 FNV-1a (core/provenance.h fingerprint) of the header's bytes before it
//   frames:  "FRAM" (4 bytes), u32 payload bytes, u32 the same bit-inverted, the payload:
//            i64 frame index; f64 t, theta, u_star, q_tilde, h0;
//            u32 grains; f32 x[], y[], vx[], vy[], d[]; u8 fixed[];
//            u32 profile nodes; f32 profile_y[], wind_u[], wind_u_log[], concentration[],
//            momentum[];
//            then u64 FNV-1a of the frame's bytes before it (tag, both lengths, payload)
// A file cut short (a run killed mid-write) reads up to its last whole frame. A file changed
// after it was written (a checksum or the inverted length disagrees) is refused as a whole.
// Grains are only ever appended during a run, so a grain's index is the same in every frame.
#pragma once

#include <cstdint>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "core/model.h"
#include "core/scene.h"
#include "core/sink.h"
#include "core/snapshot.h"

namespace saltation {

inline constexpr char kTrajectoryMagic[8] = {'S', 'A', 'L', 'T', 'T', 'R', 'J', '1'};
// Version 1 (before the checksums) is refused: its damage cannot be told from data.
inline constexpr std::uint32_t kTrajectoryVersion = 2;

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

/// Where `--trajectory FILE` goes: a relative FILE lands in the output folder `out` (which need not
/// exist yet), an absolute one where it says. Checked before a bed is prepared or a folder made:
/// not a folder, not out of the output folder (..), its folder there (an absolute FILE's) and
/// writable, one byte written to a device (/dev/full refuses it). Leaves nothing behind. Throws
/// InputError naming --trajectory and why.
std::string trajectory_path(const std::string& file, const std::string& out);

/// The sink `saltation run --trajectory FILE` attaches.
std::unique_ptr<SnapshotSink> make_trajectory_sink(const std::string& path, const Scene& scene,
                                                   const Model& model);

/// Reads a trajectory frame by frame.
class TrajectoryReader {
 public:
  /// Opens the file, reads its header and checks every frame's checksum, so that a damaged file
  /// is refused before any of it is used. Throws InputError (naming the file, and the
  /// frame when one is damaged) when it is not an intact trajectory of this format version.
  explicit TrajectoryReader(const std::string& path);
  const nlohmann::json& header() const { return header_; }
  /// The next frame into `s` (width, height and d_mean from the header); false at the end.
  /// Throws InputError when the frame no longer matches its checksum (the file changed
  /// after it was opened).
  bool next(Snapshot& s);
  /// True when the file ended inside a frame (the part was ignored).
  bool truncated() const { return truncated_; }
  /// The whole frames in the file.
  long frames() const { return frames_; }

 private:
  enum class Read { kFrame, kEnd, kCut };
  /// The next frame's bytes (tag to payload) into frame_; throws when they are damaged.
  Read read_frame();
  /// The frame in frame_ into `s`; throws when its payload does not add up.
  void parse_frame(Snapshot& s) const;
  /// The error for the frame being read: the file, the frame's position and `why`.
  InputError damaged(const std::string& why) const;
  /// Bytes from the read position to the end of the file.
  std::uint64_t bytes_left();

  std::string path_;
  std::ifstream in_;
  std::uint64_t file_size_ = 0;
  nlohmann::json header_;
  double width_ = 0, height_ = 0, d_mean_ = 0;
  double u_star_max_ = 0;       // m/s, from the header; 0 in files from before it was recorded
  std::string frame_;           // the frame being read: tag, lengths, payload
  std::uint64_t frame_at_ = 0;  // its offset in the file
  long frames_read_ = 0;        // frames read (and checked) so far
  long frames_ = 0;             // whole frames in the file
  bool truncated_ = false;
};

}  // namespace saltation
