// The program as the CLI tests meet it: run it and collect what it printed, or start it in the
// background (to kill it, or signal it) and wait for its exit status.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace saltation::testing::cli {

namespace fs = std::filesystem;

struct Result {
  int status;          // the exit status; -1 when a signal ended the program
  std::string output;  // stdout and stderr together
};

/// A path in the temp folder for this test process: saltation-<prefix>-<name>-<pid>.
inline fs::path temp(const std::string& prefix, const std::string& name) {
  return fs::temp_directory_path() /
         ("saltation-" + prefix + "-" + name + "-" + std::to_string(::getpid()));
}

inline std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// A file of the source tree.
inline std::string source(const std::string& rel) {
  return std::string(SALTATION_SOURCE_DIR) + "/" + rel;
}

/// Runs the program with `args` (through the shell); `env` (e.g. "PATH=... ") goes in front.
inline Result run(const std::string& args, const std::string& env = "") {
  const fs::path log = temp("cli", "log");
  const std::string cmd =
      env + std::string(SALTATION_EXE) + " " + args + " > " + log.string() + " 2>&1";
  const int raw = std::system(cmd.c_str());
  Result result{WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, read_text(log)};
  fs::remove(log);
  return result;
}

/// Starts the program in a child process, its output into `log`; returns the child's pid.
inline pid_t spawn(const std::vector<std::string>& args, const fs::path& log) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    std::vector<std::string> all = {SALTATION_EXE};
    all.insert(all.end(), args.begin(), args.end());
    std::vector<char*> argv;
    for (auto& a : all) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(SALTATION_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

/// The child's exit status; -1 when a signal ended it.
inline int wait_for(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace saltation::testing::cli
