// The renderer as a SnapshotSink: snapshots are queued (blocking when the queue is full, so no
// frame is lost), rendered on a thread that owns the GL context, and encoded to PNG by a pool of
// worker threads while the next frame renders. Optionally a movie through ffmpeg, and a contact
// sheet. Output: <out>/frames/frame_000000.png ..., <out>/frames/manifest.json,
// <out>/contact_sheet.png and <out>/<render.movie>.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "core/scene.h"
#include "core/sink.h"

namespace saltation::render {

struct FrameSinkOptions {
  std::size_t queue_capacity = 4;  // snapshots waiting for the render thread
  int encoder_threads = 0;         // PNG encoders; 0: one per hardware thread
  int raster_threads = 1;          // llvmpipe's (make_gl_context); 0: one per hardware thread
  bool contact_sheet = true;       // write <out>/contact_sheet.png

  /// Beside a simulation, which keeps one core busy: one encoder fewer than the cores, one
  /// rasteriser thread.
  static FrameSinkOptions beside_simulation();
  /// A replay has every core: llvmpipe rasterises on all of them, and one encoder per two cores
  /// keeps up (a frame encodes in a third of its drawing time); more take cores from drawing.
  static FrameSinkOptions replay();
};

class FrameSink final : public SnapshotSink {
 public:
  /// Starts the render thread (making its GL context) and the encoders; throws
  /// std::runtime_error when there is no GL context, the output folder cannot be made, or the
  /// section is invalid (colour quantity, overlay, movie extension). Without ffmpeg on PATH it
  /// says so on stderr and writes the frames only.
  FrameSink(const RenderSection& render, const std::string& out_dir, FrameSinkOptions options = {});
  /// Finishes if finish() was not called (errors are then only reported on stderr).
  ~FrameSink() override;

  /// Queues a snapshot (waiting while the queue is full); snapshots outside
  /// [render.t_start, render.t_end] are skipped. Rethrows an error of the render or encoder
  /// threads.
  void consume(Snapshot snapshot) override;
  /// Waits for every frame and the movie, then writes the manifest and contact sheet; rethrows
  /// the first error of the render or encoder threads. A failed ffmpeg is not an error here:
  /// the frames and the manifest are kept, and movie_written() is false. Further calls do
  /// nothing.
  void finish() override;

  /// Whether finish() produced the movie; movie_status() says what happened either way.
  bool movie_written() const;
  /// Whether a movie was wanted and ffmpeg failed (not: no ffmpeg on PATH, no frames).
  bool movie_failed() const;
  std::string movie_status() const;
  /// PNG frames written so far.
  std::size_t frames_written() const;

 private:
  class Pipeline;
  std::unique_ptr<Pipeline> pipeline_;
};

}  // namespace saltation::render

namespace saltation {

/// The sink the app attaches when the scene has a [render] table: a render::FrameSink (cast to
/// it for movie_written() and movie_status()). Beside a simulation, which keeps one core busy,
/// it has one encoder fewer than the cores and one rasteriser thread; a replay has every core.
std::unique_ptr<saltation::SnapshotSink> make_frame_sink(const saltation::RenderSection& render,
                                                         const std::string& out_dir,
                                                         bool beside_simulation = true);

}  // namespace saltation
