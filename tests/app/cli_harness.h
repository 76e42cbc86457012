// The program as the CLI tests meet it: run it and collect what it printed (with what it reads on
// its standard input, if need be), or start it in the background (to kill it, or signal it) and
// wait for its exit status; and the files it wrote, read back.
#pragma once

#include <fcntl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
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

inline nlohmann::json read_json(const fs::path& p) {
  nlohmann::json j;
  std::ifstream(p) >> j;
  return j;
}

/// A file of the source tree.
inline std::string source(const std::string& rel) {
  return std::string(SALTATION_SOURCE_DIR) + "/" + rel;
}

/// A scene of assets/scenes.
inline std::string scene(const std::string& name) {
  return source("assets/scenes/" + name);
}

/// Runs a shell command line; its exit status, -1 when a signal ended it.
inline int shell(const std::string& command) {
  const int raw = std::system(command.c_str());
  return WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
}

/// Runs a shell command line: its exit status and what it wrote (standard output and error).
inline Result run_command(const std::string& command) {
  const fs::path log = temp("cli", "log");
  const int status = shell(command + " > " + log.string() + " 2>&1");
  Result result{status, read_text(log)};
  fs::remove(log);
  return result;
}

/// Runs the program with `args` (through the shell); `env` (e.g. "PATH=... ") goes in front.
inline Result run(const std::string& args, const std::string& env = "") {
  return run_command(env + std::string(SALTATION_EXE) + " " + args);
}

/// What the program wrote, its standard output and its standard error apart.
struct Streams {
  int status;  // the exit status; -1 when a signal ended the program
  std::string out, err;
};

/// Runs the program with `args` (through the shell) and `input` on its standard input.
inline Streams run_with_input(const std::string& args, const std::string& input) {
  const fs::path in = temp("cli", "stdin"), out = temp("cli", "stdout"),
                 err = temp("cli", "stderr");
  std::ofstream(in) << input;
  const int status = shell(std::string(SALTATION_EXE) + " " + args + " < " + in.string() + " > " +
                           out.string() + " 2> " + err.string());
  Streams r{status, read_text(out), read_text(err)};
  fs::remove(in), fs::remove(out), fs::remove(err);
  return r;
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

/// Asks done() every 100 ms until it says yes or `seconds` have passed; its last answer.
inline bool wait_until(const std::function<bool()>& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return done();
}

}  // namespace saltation::testing::cli
