// Files that are whole or absent: written under a temporary name next to the final one and
// renamed over it only when every byte is written and the file is closed. A reader, a crash, a
// kill or a full disk never leaves half a file under the final name. Header-only, so the
// renderer (which links no core library) writes its PNG frames the same way.
#pragma once

#include <unistd.h>

#include <cerrno>
#include <concepts>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <string_view>

namespace saltation {

/// Writes `path` through `<path>.tmp-<pid>`: `write(FILE*)` returns whether it wrote everything.
/// Throws std::runtime_error naming the file and the cause; the temporary is removed then.
template <std::invocable<std::FILE*> Write>
void write_file_atomically(const std::string& path, Write&& write) {
  const std::string tmp = path + ".tmp-" + std::to_string(::getpid());
  std::FILE* file = std::fopen(tmp.c_str(), "wb");
  if (!file) throw std::runtime_error("cannot write " + path + ": " + std::strerror(errno));
  const bool written = write(file) && !std::ferror(file);
  int error = written ? 0 : errno;
  const bool closed = std::fclose(file) == 0;  // a full disk often shows only here
  if (!closed && error == 0) error = errno;
  if (!written || !closed) {
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " +
                             (error != 0 ? std::strerror(error) : "write failed"));
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    error = errno;
    std::remove(tmp.c_str());
    throw std::runtime_error("cannot write " + path + ": " + std::strerror(error));
  }
}

/// The same for a text held in memory.
inline void write_file_atomically(const std::string& path, std::string_view text) {
  write_file_atomically(path, [&](std::FILE* file) {
    return std::fwrite(text.data(), 1, text.size(), file) == text.size();
  });
}

}  // namespace saltation
