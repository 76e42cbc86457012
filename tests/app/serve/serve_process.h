// `saltation serve` in a child process on a free port, for the serve and browser tests: the
// URL read from what it prints, SIGTERM and the exit status at the end.
#pragma once

#include <signal.h>

#include <regex>
#include <string>
#include <vector>

#include "app/cli_harness.h"

namespace saltation::testing::serve {

using namespace saltation::testing::cli;

/// A `saltation serve` in a child process, on a free port.
class ServeProcess {
 public:
  explicit ServeProcess(const std::string& name, std::vector<std::string> extra = {},
                        const std::string& size = "320x96")
      : out_(temp("serve", name)), log_(temp("serve", name + "-log")) {
    std::vector<std::string> args = {
        "serve",      scene("test_small_bed.toml"), "--port", "0", "--size", size, "--out",
        out_.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    pid_ = spawn(args, log_);
    const std::regex url(R"(http://127\.0\.0\.1:(\d+)/\?token=([0-9a-f]{32}))");
    wait_until(
        [&] {
          std::smatch m;
          const std::string text = read_text(log_);
          if (!std::regex_search(text, m, url)) return false;
          port_ = static_cast<unsigned short>(std::stoi(m[1]));
          token_ = m[2];
          return true;
        },
        120);
  }
  ~ServeProcess() {
    if (pid_ > 0) stop();
    fs::remove_all(out_);
    fs::remove(log_);
  }
  ServeProcess(const ServeProcess&) = delete;
  ServeProcess& operator=(const ServeProcess&) = delete;

  bool started() const { return port_ != 0; }
  unsigned short port() const { return port_; }
  std::string target() const { return "/ws?token=" + token_; }
  const fs::path& out() const { return out_; }
  /// The page's URL, with the token.
  std::string url() const {
    return "http://127.0.0.1:" + std::to_string(port_) + "/?token=" + token_;
  }
  std::string log() const { return read_text(log_); }
  /// SIGTERM; the exit status.
  int stop() {
    ::kill(pid_, SIGTERM);
    const int status = wait_for(pid_);
    pid_ = -1;
    return status;
  }

 private:
  fs::path out_, log_;
  pid_t pid_ = -1;
  unsigned short port_ = 0;
  std::string token_;
};

}  // namespace saltation::testing::serve
