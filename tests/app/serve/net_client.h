// The network side of the serve tests: a WebSocket client (Boost.Beast, the server's library)
// and raw HTTP requests, each with a timeout so that a server that does not answer fails the
// test instead of hanging it. The browser tests (cdp_client.h) talk to Chromium through it too.
#pragma once

// <utility> first: Boost 1.74's asio/awaitable.hpp uses std::exchange without including it.
#include <utility>
// clang-format off
#include <boost/asio.hpp>
// clang-format on
#include <boost/beast/core.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <cstdlib>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

namespace saltation::testing::net {

namespace beast = boost::beast;
namespace websocket = beast::websocket;
namespace asio = boost::asio;
using tcp = asio::ip::tcp;

/// Runs handlers until `done` or `seconds` pass; `done` then.
inline bool run_until(asio::io_context& ioc, const bool& done, double seconds) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!done && std::chrono::steady_clock::now() < end) {
    if (ioc.stopped()) ioc.restart();
    ioc.run_one_for(std::chrono::milliseconds(20));
  }
  return done;
}

class WsClient {
 public:
  struct Message {
    bool binary = false;
    std::string data;
  };

  WsClient() = default;
  WsClient(const WsClient&) = delete;
  WsClient& operator=(const WsClient&) = delete;

  /// Connects to 127.0.0.1:port and opens `target`; false when refused, with the HTTP status
  /// of the refusal in `status` (0: no answer).
  bool connect(unsigned short port, const std::string& target, int* status = nullptr,
               double seconds = 10) {
    if (status) *status = 0;
    tcp::resolver resolver(ioc_);
    beast::error_code ec;
    const auto endpoints = resolver.resolve("127.0.0.1", std::to_string(port), ec);
    if (ec) return false;
    bool done = false;
    beast::get_lowest_layer(ws_).async_connect(endpoints,
                                               [&](beast::error_code e, const tcp::endpoint&) {
                                                 ec = e;
                                                 done = true;
                                               });
    if (!run_until(ioc_, done, seconds) || ec) return false;
    websocket::response_type response;
    done = false;
    ws_.read_message_max(64 << 20);
    ws_.async_handshake(response, "127.0.0.1:" + std::to_string(port), target,
                        [&](beast::error_code e) {
                          ec = e;
                          done = true;
                        });
    const bool answered = run_until(ioc_, done, seconds);
    if (status && answered) *status = static_cast<int>(response.result_int());
    return answered && !ec;
  }

  /// The next message, or none after `seconds` or when the connection closed (closed() then).
  std::optional<Message> read(double seconds = 10) {
    if (!reading_) {
      reading_ = true;
      read_done_ = false;
      ws_.async_read(buffer_, [this](beast::error_code e, std::size_t) {
        read_ec_ = e;
        read_done_ = true;
      });
    }
    if (!run_until(ioc_, read_done_, seconds)) return std::nullopt;
    reading_ = false;
    if (read_ec_) {
      closed_ = true;
      return std::nullopt;
    }
    Message m{ws_.got_binary(), beast::buffers_to_string(buffer_.data())};
    buffer_.consume(buffer_.size());
    return m;
  }

  /// Reads until a JSON text message that `want` accepts, for at most `seconds`.
  std::optional<nlohmann::json> read_json(const std::function<bool(const nlohmann::json&)>& want,
                                          double seconds = 10) {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < end) {
      const double left =
          std::chrono::duration<double>(end - std::chrono::steady_clock::now()).count();
      auto m = read(left > 0 ? left : 0.01);
      if (!m) {
        if (closed_) return std::nullopt;
        continue;
      }
      if (m->binary) {
        ++frames_;
        continue;
      }
      const auto j = nlohmann::json::parse(m->data, nullptr, false);
      if (!j.is_discarded() && want(j)) return j;
    }
    return std::nullopt;
  }

  /// Sends a text message (or binary); false when it could not be sent in time.
  bool send(const std::string& text, bool binary = false, double seconds = 10) {
    bool done = false;
    beast::error_code ec;
    ws_.binary(binary);
    ws_.async_write(asio::buffer(text), [&](beast::error_code e, std::size_t) {
      ec = e;
      done = true;
    });
    return run_until(ioc_, done, seconds) && !ec;
  }

  bool closed() const { return closed_; }
  /// The close frame's reason, once closed.
  std::string close_reason() const { return std::string(ws_.reason().reason.c_str()); }
  int close_code() const { return static_cast<int>(ws_.reason().code); }
  long frames_seen() const { return frames_; }

 private:
  asio::io_context ioc_;
  websocket::stream<beast::tcp_stream> ws_{ioc_};
  beast::flat_buffer buffer_;
  bool reading_ = false, read_done_ = false, closed_ = false;
  beast::error_code read_ec_;
  long frames_ = 0;
};

/// Sends `request` as bytes to 127.0.0.1:port and returns everything the server writes back
/// until it closes or `seconds` pass ("" when it cannot connect).
inline std::string http_raw(unsigned short port, const std::string& request, double seconds = 10) {
  asio::io_context ioc;
  tcp::socket socket(ioc);
  beast::error_code ec;
  socket.connect(tcp::endpoint(asio::ip::make_address("127.0.0.1"), port), ec);
  if (ec) return "";
  asio::write(socket, asio::buffer(request), ec);
  std::string out;
  char chunk[4096];
  bool done = false;
  std::function<void()> next = [&] {
    socket.async_read_some(asio::buffer(chunk), [&](beast::error_code e, std::size_t n) {
      out.append(chunk, n);
      if (e)
        done = true;
      else
        next();
    });
  };
  next();
  run_until(ioc, done, seconds);
  return out;
}

/// The status code of an HTTP response (0 when there is none).
inline int http_status(const std::string& response) {
  if (response.rfind("HTTP/1.", 0) != 0 || response.size() < 12) return 0;
  return std::atoi(response.substr(9, 3).c_str());
}

/// A GET of `target`, the connection closed after it.
inline std::string http_get(unsigned short port, const std::string& target) {
  return http_raw(port,
                  "GET " + target + " HTTP/1.1\r\nHost: 127.0.0.1\r\nConnection: close\r\n\r\n");
}

/// The body of an HTTP response.
inline std::string http_body(const std::string& response) {
  const auto at = response.find("\r\n\r\n");
  return at == std::string::npos ? "" : response.substr(at + 4);
}

}  // namespace saltation::testing::net
