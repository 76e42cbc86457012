#include "render/frame_sink.h"

#include <pthread.h>

#include <atomic>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "render/bounded_queue.h"
#include "render/contact_sheet.h"
#include "render/movie_writer.h"
#include "render/png_io.h"
#include "render/renderer.h"

namespace saltation::render {
namespace fs = std::filesystem;

namespace {

/// One rendered frame on its way to the PNG encoders and the movie.
struct Frame {
  long index = 0;
  long sheet_n = -1;  // the frame's number for the contact sheet, -1: not sampled
  std::vector<std::uint8_t> rgba;
};
using FramePtr = std::shared_ptr<const Frame>;

/// A fixed set of frame buffers, reused. The render thread draws straight into one (no copy, no
/// 4 MB allocation per frame), and waits for a free one when the encoders fall behind.
class FramePool {
 public:
  FramePool(std::size_t count, std::size_t bytes) : free_(count) {
    for (std::size_t i = 0; i < count; ++i) {
      auto frame = std::make_unique<Frame>();
      frame->rgba.resize(bytes);
      free_.push(std::move(frame));
    }
  }
  /// A free buffer (waiting for one); null once the pool is closed. It returns to the pool when
  /// its last user lets go.
  std::shared_ptr<Frame> acquire() {
    std::optional<std::unique_ptr<Frame>> frame = free_.pop();
    if (!frame) return nullptr;
    return {frame->release(), [this](Frame* f) { free_.push(std::unique_ptr<Frame>(f)); }};
  }
  void close() { free_.close(); }

 private:
  BoundedQueue<std::unique_ptr<Frame>> free_;
};

/// Names the calling thread (as top -H and perf show it); at most 15 characters.
void name_thread(const char* name) {
  pthread_setname_np(pthread_self(), name);
}

std::string frame_file(long index) {
  char name[32];
  std::snprintf(name, sizeof name, "frame_%06ld.png", index);
  return name;
}

}  // namespace

class FrameSink::Pipeline {
 public:
  Pipeline(const RenderSection& render, const std::string& out_dir, FrameSinkOptions options)
      : render_(render),
        out_dir_(out_dir),
        frames_dir_(fs::path(out_dir) / "frames"),
        snapshots_(options.queue_capacity),
        encoder_count_(options.encoder_threads > 0
                           ? options.encoder_threads
                           : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()))),
        // A buffer per encoder, one being filled, one waiting, and one for the movie's lag.
        pool_(static_cast<std::size_t>(encoder_count_) + 3,
              static_cast<std::size_t>(render.width) * render.height * 4),
        to_encode_(static_cast<std::size_t>(encoder_count_) + 3),
        to_movie_(4),
        sheet_(render.width, render.height) {
    std::error_code error;
    fs::create_directories(frames_dir_, error);
    if (error)
      throw std::runtime_error("frame sink: cannot create " + frames_dir_.string() + ": " +
                               error.message());
    contact_sheet_ = options.contact_sheet;
    raster_threads_ = options.raster_threads;
    prepare_movie();

    // The render thread makes the GL context; wait for it, so a missing context fails here.
    std::promise<void> ready;
    std::future<void> started = ready.get_future();
    render_thread_ = std::thread([this, &ready] { render_loop(ready); });
    try {
      started.get();
    } catch (...) {
      render_thread_.join();
      throw;
    }
    for (int i = 0; i < encoder_count_; ++i) encoders_.emplace_back([this] { encode_loop(); });
    if (movie_wanted_) movie_thread_ = std::thread([this] { movie_loop(); });
  }

  ~Pipeline() {
    if (finished_) return;
    try {
      finish();
    } catch (const std::exception& e) {
      std::cerr << "saltation: frame sink: " << e.what() << "\n";
    }
  }

  void consume(Snapshot snapshot) {
    if (finished_) throw std::runtime_error("frame sink: consume() after finish()");
    rethrow_if_failed();
    if (snapshot.t < render_.t_start || (render_.t_end >= 0 && snapshot.t > render_.t_end)) return;
    if (!snapshots_.push(std::move(snapshot))) rethrow_if_failed();
  }

  void finish() {
    if (finished_) return;
    finished_ = true;
    snapshots_.close();
    render_thread_.join();
    for (std::thread& encoder : encoders_) encoder.join();
    if (movie_thread_.joinable()) movie_thread_.join();
    rethrow_if_failed();
    write_manifest();
    if (contact_sheet_) sheet_.write((fs::path(out_dir_) / "contact_sheet.png").string());
    // A failed movie costs the movie, not the run: movie_written() and movie_status() say so.
  }

  bool movie_written() const { return movie_written_; }
  bool movie_failed() const {
    std::lock_guard lock(status_mutex_);
    return !movie_error_.empty();
  }
  std::string movie_status() const {
    std::lock_guard lock(status_mutex_);
    return movie_status_;
  }
  std::size_t frames_written() const { return frames_written_; }

 private:
  struct ManifestEntry {
    long index;
    double t, q_tilde, theta;
    std::string caption;
  };

  void prepare_movie() {
    if (render_.movie.empty()) {
      movie_status_ = "no movie requested";
      return;
    }
    movie_path_ = (fs::path(out_dir_) / render_.movie).string();
    if (!MovieWriter::supported(movie_path_))
      throw std::runtime_error("render.movie: unsupported extension in '" + render_.movie +
                               "' (.mp4, .mkv, .mov or .gif)");
    ffmpeg_ = MovieWriter::find_ffmpeg();
    if (ffmpeg_.empty()) {
      movie_status_ =
          "ffmpeg not found on PATH: movie " + movie_path_ + " not written (the PNG frames are)";
      std::cerr << "saltation: " << movie_status_ << "\n";
      return;
    }
    movie_wanted_ = true;
    movie_status_ = "movie " + movie_path_ + " pending";
  }

  void render_loop(std::promise<void>& ready) {
    name_thread("saltation-draw");
    std::unique_ptr<Renderer> renderer;
    try {
      renderer = std::make_unique<Renderer>(render_, raster_threads_);
    } catch (...) {
      ready.set_exception(std::current_exception());
      return;
    }
    ready.set_value();
    try {
      long n = 0;
      while (std::optional<Snapshot> snapshot = snapshots_.pop()) {
        if (failed_) continue;  // drain, so a blocked consume() returns
        std::shared_ptr<Frame> frame = pool_.acquire();
        if (!frame) break;
        frame->index = snapshot->frame;
        renderer->draw_into(*snapshot, frame->rgba.data());
        manifest_.push_back(
            {snapshot->frame, snapshot->t, snapshot->q_tilde, snapshot->theta, snapshot->caption});
        // The encoder makes the thumbnail: a 4 MB box filter is off this thread's critical path.
        frame->sheet_n = contact_sheet_ && sheet_.wants(n) ? n : -1;
        ++n;
        color_range_ = renderer->color_range();
        wind_axis_ = renderer->layout().wind.full_scale;
        if (movie_wanted_) to_movie_.push(frame);
        to_encode_.push(std::move(frame));
      }
    } catch (...) {
      fail(std::current_exception());
    }
    to_encode_.close();
    to_movie_.close();
  }

  void encode_loop() {
    name_thread("saltation-png");
    while (std::optional<FramePtr> frame = to_encode_.pop()) {
      if (failed_) continue;
      try {
        write_png((frames_dir_ / frame_file((*frame)->index)).string(), (*frame)->rgba,
                  render_.width, render_.height);
        ++frames_written_;
        if ((*frame)->sheet_n >= 0) sheet_.add((*frame)->sheet_n, (*frame)->rgba.data());
      } catch (...) {
        fail(std::current_exception());
      }
    }
  }

  void movie_loop() {
    name_thread("saltation-movie");
    // ffmpeg starts with the first frame, so a run with no frames leaves no broken movie.
    std::unique_ptr<MovieWriter> movie;
    long frames = 0;
    std::string error;
    while (std::optional<FramePtr> frame = to_movie_.pop()) {
      if (!error.empty() || failed_) continue;  // keep draining: the frames still go to PNG
      try {
        if (!movie)
          // At the playback rate: fps / playback_fps is the slow motion the header announces.
          movie = std::make_unique<MovieWriter>(ffmpeg_, movie_path_, render_.width, render_.height,
                                                render_.playback_fps);
        movie->write((*frame)->rgba.data());
        ++frames;
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
    try {
      if (movie && error.empty()) movie->close();
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard lock(status_mutex_);
    if (!error.empty()) {
      movie_error_ = error;
      movie_status_ = "movie failed: " + error;
    } else if (frames == 0) {
      movie_status_ = "no frames: movie " + movie_path_ + " not written";
    } else {
      movie_written_ = true;
      movie_status_ = "movie " + movie_path_ + " written (" + std::to_string(frames) + " frames)";
    }
  }

  void write_manifest() const {
    nlohmann::ordered_json frames = nlohmann::ordered_json::array();
    for (const ManifestEntry& e : manifest_) {
      frames.push_back({{"index", e.index},
                        {"t", e.t},
                        {"q_tilde", e.q_tilde},
                        {"theta", e.theta},
                        {"file", frame_file(e.index)}});
      // Only where there is one, so the manifests of runs without captions stay as they were.
      if (!e.caption.empty()) frames.back()["caption"] = e.caption;
    }
    const nlohmann::ordered_json manifest = {
        {"width", render_.width},
        {"height", render_.height},
        {"fps", render_.fps},
        {"playback_fps", render_.playback_fps},
        {"slow_motion", render_.fps / render_.playback_fps},
        {"color_by", render_.color_by},
        // One range for every frame: a pixel's colour can be read back as a value.
        {"color_range", color_range_
                            ? nlohmann::ordered_json::array({color_range_->min, color_range_->max})
                            : nlohmann::ordered_json()},
        {"wind_axis_max",
         wind_axis_ > 0 ? nlohmann::ordered_json(wind_axis_) : nlohmann::ordered_json()},
        {"overlays", render_.overlays},
        {"movie",
         render_.movie.empty() ? nlohmann::ordered_json() : nlohmann::ordered_json(render_.movie)},
        {"movie_written", movie_written_.load()},
        {"frames", frames}};
    const fs::path path = frames_dir_ / "manifest.json";
    std::ofstream out(path);
    out << manifest.dump(2) << "\n";
    if (!out) throw std::runtime_error("frame sink: cannot write " + path.string());
  }

  /// Records the first error and unblocks every thread: they drain their queues and stop.
  void fail(std::exception_ptr error) {
    {
      std::lock_guard lock(error_mutex_);
      if (!error_) error_ = error;
    }
    failed_ = true;
    snapshots_.close();
    pool_.close();
  }

  void rethrow_if_failed() {
    if (!failed_) return;
    std::lock_guard lock(error_mutex_);
    std::rethrow_exception(error_);
  }

  const RenderSection render_;
  const std::string out_dir_;
  const fs::path frames_dir_;
  BoundedQueue<Snapshot> snapshots_;
  const int encoder_count_;
  FramePool pool_;
  BoundedQueue<FramePtr> to_encode_, to_movie_;

  // Touched by the render thread only, until it is joined.
  std::vector<ManifestEntry> manifest_;
  std::optional<ColorRange> color_range_;
  double wind_axis_ = 0;  // m/s
  ContactSheet sheet_;    // and the encoders, which add to it
  bool contact_sheet_ = true;
  int raster_threads_ = 1;

  bool movie_wanted_ = false;
  std::string ffmpeg_, movie_path_;
  std::atomic<bool> movie_written_ = false;
  mutable std::mutex status_mutex_;
  std::string movie_status_, movie_error_;

  std::atomic<std::size_t> frames_written_ = 0;
  std::atomic<bool> failed_ = false;
  std::mutex error_mutex_;
  std::exception_ptr error_;
  bool finished_ = false;

  std::thread render_thread_;
  std::vector<std::thread> encoders_;
  std::thread movie_thread_;
};

FrameSinkOptions FrameSinkOptions::beside_simulation() {
  FrameSinkOptions options;
  options.encoder_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency() - 1));
  options.raster_threads = 1;
  return options;
}

FrameSinkOptions FrameSinkOptions::replay() {
  // Measured at 1920 x 576 with trails on 2 cores: 1 encoder 99, 2 encoders 89, 3 encoders 85
  // frames/s (bench_render, medians of 3).
  FrameSinkOptions options;
  options.encoder_threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency() / 2));
  options.raster_threads = 0;
  return options;
}

FrameSink::FrameSink(const RenderSection& render, const std::string& out_dir,
                     FrameSinkOptions options)
    : pipeline_(std::make_unique<Pipeline>(render, out_dir, options)) {}

FrameSink::~FrameSink() = default;

void FrameSink::consume(Snapshot snapshot) {
  pipeline_->consume(std::move(snapshot));
}
void FrameSink::finish() {
  pipeline_->finish();
}
bool FrameSink::movie_written() const {
  return pipeline_->movie_written();
}
bool FrameSink::movie_failed() const {
  return pipeline_->movie_failed();
}
std::string FrameSink::movie_status() const {
  return pipeline_->movie_status();
}
std::size_t FrameSink::frames_written() const {
  return pipeline_->frames_written();
}

}  // namespace saltation::render

std::unique_ptr<saltation::SnapshotSink> saltation::make_frame_sink(
    const saltation::RenderSection& render, const std::string& out_dir, bool beside_simulation) {
  return std::make_unique<render::FrameSink>(render, out_dir,
                                             beside_simulation
                                                 ? render::FrameSinkOptions::beside_simulation()
                                                 : render::FrameSinkOptions::replay());
}
