#include "render/movie_writer.h"

#include <fcntl.h>
#include <pthread.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "core/scene.h"

extern char** environ;

namespace saltation::render {
namespace {

std::string extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

/// write(2) of the whole buffer. SIGPIPE is blocked on this thread while it runs, so a vanished
/// ffmpeg shows up as EPIPE here rather than killing the process; a pending SIGPIPE is consumed.
bool write_all(int fd, const std::uint8_t* data, std::size_t size) {
  sigset_t pipe_signal, previous;
  sigemptyset(&pipe_signal);
  sigaddset(&pipe_signal, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_signal, &previous);
  bool ok = true;
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      ok = false;
      break;
    }
    data += written;
    size -= static_cast<std::size_t>(written);
  }
  if (!ok && errno == EPIPE) {
    const timespec no_wait{0, 0};
    sigtimedwait(&pipe_signal, nullptr, &no_wait);
  }
  pthread_sigmask(SIG_SETMASK, &previous, nullptr);
  return ok;
}

}  // namespace

std::string MovieWriter::find_ffmpeg() {
  const char* path = std::getenv("PATH");
  std::string dirs = path ? path : "";
  std::size_t start = 0;
  while (start <= dirs.size()) {
    const std::size_t end = std::min(dirs.find(':', start), dirs.size());
    const std::string dir = dirs.substr(start, end - start);
    if (!dir.empty()) {
      const std::string candidate = dir + "/ffmpeg";
      if (::access(candidate.c_str(), X_OK) == 0 && !std::filesystem::is_directory(candidate))
        return candidate;
    }
    start = end + 1;
  }
  return "";
}

bool MovieWriter::supported(const std::string& path) {
  return movie_format_supported(path);
}

MovieWriter::MovieWriter(const std::string& ffmpeg, const std::string& path, int width, int height,
                         double fps)
    : path_(path), frame_bytes_(static_cast<std::size_t>(width) * height * 4) {
  if (!supported(path))
    throw std::runtime_error("movie " + path +
                             ": unsupported extension (.mp4, .mkv, .mov or .gif)");
  char size[32], rate[32];
  std::snprintf(size, sizeof size, "%dx%d", width, height);
  std::snprintf(rate, sizeof rate, "%g", fps);
  std::vector<std::string> args = {ffmpeg, "-hide_banner", "-loglevel", "error", "-nostats", "-y",
                                   "-f",   "rawvideo",     "-pix_fmt",  "rgba",  "-s",       size,
                                   "-r",   rate,           "-i",        "-"};
  if (extension(path) == ".gif") {
    // One palette for the whole movie: far better colours than gif's fixed default palette.
    args.insert(args.end(), {"-vf", "split[a][b];[a]palettegen[p];[b][p]paletteuse"});
  } else {
    // yuv420p plays everywhere (browsers, presentation software); it halves the chroma
    // resolution, so it needs even sizes (odd ones are padded by a pixel), and the renderer keeps
    // coloured strokes two pixels wide on even rows. The conversion uses the BT.709 matrix in
    // limited range and the stream says so, so players show the frames' colours.
    std::string filter = "scale=out_color_matrix=bt709:out_range=tv";
    if (width % 2 || height % 2) filter = "pad=ceil(iw/2)*2:ceil(ih/2)*2," + filter;
    args.insert(args.end(), {"-vf", filter, "-color_primaries", "bt709", "-color_trc", "bt709",
                             "-colorspace", "bt709", "-color_range", "tv"});
    // One encoder thread: a movie is a few frames per wall second, and more threads would only
    // take the simulation's core.
    args.insert(args.end(),
                {"-c:v", "libx264", "-preset", "veryfast", "-threads", "1", "-pix_fmt", "yuv420p"});
  }
  args.push_back(path);

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0)
    throw std::runtime_error("movie " + path + ": pipe: " + std::strerror(errno));
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[0], STDIN_FILENO);  // dup2 clears CLOEXEC
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  // In a process group of its own: Ctrl-C at the terminal reaches saltation, which ends the run
  // and closes the movie with the frames so far, and not ffmpeg, which would leave it broken.
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  posix_spawnattr_setpgroup(&attributes, 0);
  const int status =
      posix_spawn(&child_, ffmpeg.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  ::close(fds[0]);
  if (status != 0) {
    ::close(fds[1]);
    child_ = -1;
    throw std::runtime_error("movie " + path + ": cannot start " + ffmpeg + ": " +
                             std::strerror(status));
  }
  pipe_ = fds[1];
}

MovieWriter::~MovieWriter() {
  if (pipe_ >= 0) ::close(pipe_);
  if (child_ > 0) wait();
}

void MovieWriter::write(const std::uint8_t* rgba) {
  if (pipe_ < 0) throw std::runtime_error("movie " + path_ + ": write after close");
  if (!write_all(pipe_, rgba, frame_bytes_)) {
    const int error = errno;
    ::close(pipe_);
    pipe_ = -1;
    const std::string why = wait();
    throw std::runtime_error("movie " + path_ + ": ffmpeg stopped reading frames (" +
                             std::strerror(error) + (why.empty() ? "" : "; " + why) + ")");
  }
}

void MovieWriter::close() {
  if (pipe_ >= 0) ::close(pipe_);
  pipe_ = -1;
  if (child_ <= 0) return;
  if (const std::string why = wait(); !why.empty())
    throw std::runtime_error("movie " + path_ + ": " + why);
}

std::string MovieWriter::wait() {
  int status = 0;
  pid_t done;
  do done = ::waitpid(child_, &status, 0);
  while (done < 0 && errno == EINTR);
  child_ = -1;
  if (done < 0) return std::string("waitpid: ") + std::strerror(errno);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 0) return "";
  if (WIFEXITED(status)) return "ffmpeg exited with status " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) return "ffmpeg killed by signal " + std::to_string(WTERMSIG(status));
  return "ffmpeg ended abnormally";
}

}  // namespace saltation::render
