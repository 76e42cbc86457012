// The HTTP and WebSocket server of `saltation serve` (Boost.Beast on asio, its own thread).
//   GET /, /app.js, ...      the page: only the files compiled into the binary (anything else,
//                            /../../etc/passwd included, is 404 by construction)
//   GET /ws?token=T          WebSocket: binary messages are PNG frames, text messages JSON status
//                            and answers; the page's text messages are JSON controls
//   POST /control?token=T    one JSON control in the body (202, or 400/403/413)
// Without the token a WebSocket is refused (403), or with allow_watchers it may watch: frames and
// status, and its first control closes it (policy, "control needs the token").
//
// Back-pressure: each viewer holds at most one frame and one status waiting to be sent; a newer
// one replaces it. A viewer that reads slowly, or not at all, skips frames; the simulation never
// waits for it. Frames are PNG-encoded here too, on the server's thread, off the simulation's.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace saltation::serve {

struct StaticFile {
  std::string_view type;  // Content-Type
  std::string_view body;
};

struct ServerOptions {
  std::string bind = "127.0.0.1";
  unsigned short port = 0;  // 0: a free one (Server::port() says which)
  std::string token;
  bool allow_watchers = false;
  std::size_t max_connections = 64;    // open HTTP and WebSocket connections together
  std::size_t max_message = 8 * 1024;  // bytes of a control (WebSocket message or HTTP body)
  // A longer WebSocket message is read and answered with an error (a browser then hears why);
  // past this one the reading stops and the socket closes (1009).
  std::size_t max_read = 1024 * 1024;
};

/// A control from a token holder, checked by the validator; viewer 0 is an HTTP request.
struct Incoming {
  std::uint64_t viewer = 0;
  std::string text;
};

/// The error of a control ("" when it is one); runs on the server's thread.
using Validator = std::function<std::string(std::string_view)>;

/// 32 hex digits: 128 bits from /dev/urandom; throws std::runtime_error when it cannot be read.
std::string random_token();

class Server {
 public:
  /// Binds and starts serving; throws std::runtime_error when the address cannot be bound.
  Server(ServerOptions options, std::map<std::string, StaticFile> files, Validator validate);
  ~Server();
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  unsigned short port() const;
  /// Open WebSocket connections (watchers included).
  std::size_t viewers() const;
  /// Whether a frame handed over is still being encoded (the next one would wait anyway).
  bool frame_in_flight() const;
  /// Hands a frame to every viewer: `encode` runs on the server's thread and its bytes go out as
  /// one binary message, with `status` (JSON text) just before it.
  void publish_frame(std::function<std::string()> encode, std::string status);
  /// A status message to every viewer (replaces the one waiting, if any).
  void publish_status(std::string status);
  /// A text message to one viewer (an answer to its control); dropped when it is gone.
  void reply(std::uint64_t viewer, std::string text);
  /// The controls received since the last call, oldest first.
  std::vector<Incoming> take();
  /// Waits up to `ms` milliseconds for a control to arrive.
  void wait(int ms);

  struct Impl;

 private:
  std::shared_ptr<Impl> impl_;
};

}  // namespace saltation::serve
