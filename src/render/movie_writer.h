// Movies by piping raw RGBA frames into an ffmpeg child process (as LAMMPS and matplotlib do):
// x264 in yuv420p for .mp4/.mkv/.mov, a palette-optimised .gif otherwise.
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <cstdint>
#include <string>

namespace saltation::render {

class MovieWriter {
 public:
  /// Starts ffmpeg (the executable at `ffmpeg`) writing `path` from width x height frames at
  /// fps; throws std::runtime_error for an unsupported extension or when it cannot start.
  MovieWriter(const std::string& ffmpeg, const std::string& path, int width, int height,
              double fps);
  /// Closes the pipe and waits for ffmpeg if close() was not called; never throws.
  ~MovieWriter();
  MovieWriter(const MovieWriter&) = delete;
  MovieWriter& operator=(const MovieWriter&) = delete;

  /// Sends one RGBA frame (top row first); throws std::runtime_error when ffmpeg has stopped.
  void write(const std::uint8_t* rgba);
  /// Ends the stream and waits for ffmpeg; throws std::runtime_error when it failed.
  void close();

  /// The ffmpeg executable found on PATH, or "" when there is none.
  static std::string find_ffmpeg();
  /// True when the movie's extension is one MovieWriter can make.
  static bool supported(const std::string& path);

 private:
  /// Waits for ffmpeg; "" when it exited with status 0, else what went wrong.
  std::string wait();

  std::string path_;
  std::size_t frame_bytes_;
  int pipe_ = -1;  // write end of ffmpeg's stdin
  pid_t child_ = -1;
};

}  // namespace saltation::render
