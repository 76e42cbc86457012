// Files are whole or absent: a failed write (here a file-size limit, as `ulimit -f` makes one)
// throws, names the file, keeps what was there before and leaves no temporary behind.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "core/atomic_file.h"
#include "scratch.h"

using namespace saltation;
namespace fs = std::filesystem;
using saltation::testing::fresh_dir;
using saltation::testing::read_text;

namespace {

/// Files in the folder, the temporaries included.
int files_in(const fs::path& dir) {
  int n = 0;
  for (const auto& entry : fs::directory_iterator(dir)) n += entry.is_regular_file();
  return n;
}

}  // namespace

TEST(AtomicFile, WritesTheTextAndReplacesTheOldFile) {
  const fs::path dir = fresh_dir("atomic");
  const std::string path = (dir / "summary.json").string();
  write_file_atomically(path, std::string("first\n"));
  write_file_atomically(path, std::string("second, longer\n"));
  EXPECT_EQ(read_text(path), "second, longer\n");
  EXPECT_EQ(files_in(dir), 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, FailedWriteKeepsTheOldFileAndLeavesNoTemporary) {
  const fs::path dir = fresh_dir("atomic_fail");
  const std::string path = (dir / "timeseries.csv").string();
  write_file_atomically(path, std::string("old\n"));

  // A writer that says it failed.
  EXPECT_THROW(write_file_atomically(path, [](std::FILE*) { return false; }), std::runtime_error);
  EXPECT_EQ(read_text(path), "old\n");
  EXPECT_EQ(files_in(dir), 1);

  // The disk refusing bytes: a 4 kB file-size limit and a 64 kB text (EFBIG, not SIGXFSZ).
  rlimit saved{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &saved), 0);
  const auto previous = std::signal(SIGXFSZ, SIG_IGN);
  rlimit small = saved;
  small.rlim_cur = 4096;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string message;
  try {
    write_file_atomically(path, std::string(65536, 'x'));
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  ::setrlimit(RLIMIT_FSIZE, &saved);
  std::signal(SIGXFSZ, previous);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_EQ(read_text(path), "old\n");
  EXPECT_EQ(files_in(dir), 1);

  // A folder that does not exist.
  EXPECT_THROW(write_file_atomically((dir / "no" / "such.csv").string(), std::string("x")),
               std::runtime_error);
  fs::remove_all(dir);
}
