// Headless Chromium driven through its DevTools protocol (CDP) for the browser tests of
// `saltation serve`: the browser started with --remote-debugging-port=0 (the port it picked is
// in DevToolsActivePort in its profile folder), a page opened through the /json/new endpoint, and
// commands (Page.navigate, Runtime.evaluate, Page.captureScreenshot) over the page's WebSocket
// with the Beast client of net_client.h. Debian's `chromium`; nothing is downloaded.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "app/serve/net_client.h"

namespace saltation::testing::cdp {

namespace fs = std::filesystem;
using json = nlohmann::json;

/// The Chromium on PATH ("" when there is none).
inline std::string find_chromium() {
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    const std::string probe = std::string("command -v ") + name + " > /dev/null 2>&1";
    if (std::system(probe.c_str()) == 0) {
      FILE* p = ::popen((std::string("command -v ") + name).c_str(), "r");
      char path[512] = "";
      if (p) {
        if (!std::fgets(path, sizeof path, p)) path[0] = '\0';
        ::pclose(p);
      }
      std::string s(path);
      while (!s.empty() && (s.back() == '\n' || s.back() == '\r')) s.pop_back();
      if (!s.empty()) return s;
    }
  }
  return "";
}

inline std::string base64_decode(const std::string& in) {
  static const std::string chars =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  unsigned value = 0;
  int bits = -8;
  for (char c : in) {
    const auto k = chars.find(c);
    if (k == std::string::npos) continue;  // '=' and line breaks
    value = (value << 6) | static_cast<unsigned>(k);
    bits += 6;
    if (bits >= 0) {
      out.push_back(static_cast<char>((value >> bits) & 0xff));
      bits -= 8;
    }
  }
  return out;
}

/// A headless Chromium with its own profile folder, ended (SIGTERM) with this object.
class Chromium {
 public:
  explicit Chromium(const std::string& name)
      : dir_(fs::temp_directory_path() /
             ("saltation-chromium-" + name + "-" + std::to_string(::getpid()))) {
    binary_ = find_chromium();
    if (binary_.empty()) return;
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    pid_ = ::fork();
    if (pid_ == 0) {
      const std::string log = (dir_ / "chromium.log").string();
      FILE* f = std::fopen(log.c_str(), "w");
      if (f) {
        ::dup2(fileno(f), 1);
        ::dup2(fileno(f), 2);
      }
      std::vector<std::string> args = {binary_,
                                       "--headless=new",
                                       "--no-sandbox",
                                       "--disable-gpu",
                                       "--disable-dev-shm-usage",
                                       "--no-first-run",
                                       "--no-default-browser-check",
                                       "--disable-extensions",
                                       "--disable-background-networking",
                                       "--disable-background-timer-throttling",
                                       "--disable-renderer-backgrounding",
                                       "--disable-backgrounding-occluded-windows",
                                       "--window-size=1400,900",
                                       "--remote-debugging-port=0",
                                       "--user-data-dir=" + dir_.string(),
                                       "about:blank"};
      std::vector<char*> argv;
      for (auto& a : args) argv.push_back(a.data());
      argv.push_back(nullptr);
      ::execv(binary_.c_str(), argv.data());
      ::_exit(127);
    }
    // The port it picked, once it listens.
    const auto end = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (std::chrono::steady_clock::now() < end && port_ == 0) {
      std::ifstream in(dir_ / "DevToolsActivePort");
      int port = 0;
      std::string path;
      if (in >> port >> path) port_ = static_cast<unsigned short>(port);
      if (port_ == 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  }
  ~Chromium() {
    if (pid_ > 0) {
      ::kill(pid_, SIGTERM);
      int status = 0;
      for (int i = 0; i < 50 && ::waitpid(pid_, &status, WNOHANG) == 0; ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      if (::waitpid(pid_, &status, WNOHANG) == 0) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &status, 0);
      }
    }
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Chromium(const Chromium&) = delete;
  Chromium& operator=(const Chromium&) = delete;

  bool installed() const { return !binary_.empty(); }
  bool running() const { return port_ != 0; }
  unsigned short port() const { return port_; }
  std::string log() const {
    std::ifstream in(dir_ / "chromium.log");
    return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
  }

  /// Opens a new blank page; the path of its DevTools WebSocket ("" on failure).
  std::string new_page() const {
    const std::string r = net::http_raw(
        port_,
        "PUT /json/new?about:blank HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
    const json j = json::parse(net::http_body(r), nullptr, false);
    if (j.is_discarded() || !j.contains("webSocketDebuggerUrl")) return "";
    const std::string url = j["webSocketDebuggerUrl"];
    const auto slash = url.find('/', std::string("ws://").size());
    return slash == std::string::npos ? "" : url.substr(slash);
  }

 private:
  fs::path dir_;
  std::string binary_;
  pid_t pid_ = -1;
  unsigned short port_ = 0;
};

/// One page of the browser, driven through CDP.
class Page {
 public:
  bool open(const Chromium& browser) {
    const std::string path = browser.new_page();
    return !path.empty() && ws_.connect(browser.port(), path);
  }

  /// A CDP command's result; none on error or after `seconds`.
  std::optional<json> call(const std::string& method, const json& params = json::object(),
                           double seconds = 30) {
    const int id = ++id_;
    if (!ws_.send(json{{"id", id}, {"method", method}, {"params", params}}.dump())) return {};
    const auto r =
        ws_.read_json([id](const json& j) { return j.contains("id") && j["id"] == id; }, seconds);
    if (!r || r->contains("error")) {
      last_error_ = r ? (*r)["error"].dump() : "no answer to " + method;
      return {};
    }
    return (*r)["result"];
  }

  bool navigate(const std::string& url) {
    return call("Page.navigate", {{"url", url}}).has_value();
  }

  /// The value of a JavaScript expression in the page (promises awaited); null on failure.
  json eval(const std::string& expression, double seconds = 30) {
    const auto r = call(
        "Runtime.evaluate",
        {{"expression", expression}, {"returnByValue", true}, {"awaitPromise", true}}, seconds);
    if (!r || r->contains("exceptionDetails")) {
      if (r) last_error_ = (*r)["exceptionDetails"].dump();
      return nullptr;
    }
    const json& result = (*r)["result"];
    return result.contains("value") ? result["value"] : json(nullptr);
  }

  /// Evaluates `condition` every 100 ms until it is true or `seconds` pass.
  bool wait_for(const std::string& condition, double seconds = 30) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      if (eval("!!(" + condition + ")", 10) == true) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

  /// A PNG of the page as shown ("" on failure).
  std::string screenshot() {
    const auto r = call("Page.captureScreenshot", {{"format", "png"}});
    return r ? base64_decode((*r)["data"].get<std::string>()) : "";
  }

  const std::string& last_error() const { return last_error_; }

 private:
  net::WsClient ws_;
  int id_ = 0;
  std::string last_error_;
};

}  // namespace saltation::testing::cdp
