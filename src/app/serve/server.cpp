// The server (server.h). Everything on the network side runs on one thread, the io_context's:
// the sessions, the table of viewers and the connection count need no locks. The simulation's
// thread reaches it through asio::post (frames, status, replies) and the mutex of the controls.
#include "app/serve/server.h"

#include <atomic>
// <utility> first: Boost 1.74's asio/awaitable.hpp uses std::exchange without including it.
#include <utility>
// clang-format off
#include <boost/asio.hpp>
// clang-format on
#include <algorithm>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>

namespace saltation::serve {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;

std::string random_token() {
  std::ifstream in("/dev/urandom", std::ios::binary);
  unsigned char bytes[16];
  if (!in.read(reinterpret_cast<char*>(bytes), sizeof bytes))
    throw std::runtime_error("cannot read /dev/urandom for the control token");
  std::string hex;
  for (unsigned char b : bytes) {
    char s[3];
    std::snprintf(s, sizeof s, "%02x", b);
    hex += s;
  }
  return hex;
}

namespace {

constexpr std::size_t kMaxReplies = 16;  // answers waiting for one viewer; more are dropped

/// Compares without stopping at the first difference.
bool same_token(std::string_view a, std::string_view b) {
  if (a.size() != b.size() || a.empty()) return false;
  unsigned char d = 0;
  for (std::size_t i = 0; i < a.size(); ++i) d |= static_cast<unsigned char>(a[i] ^ b[i]);
  return d == 0;
}

/// The value of `key` in the query of a target ("" when absent), and the path before it.
std::string query_value(std::string_view target, std::string_view key) {
  const auto q = target.find('?');
  if (q == std::string_view::npos) return "";
  std::string_view rest = target.substr(q + 1);
  while (!rest.empty()) {
    const auto amp = rest.find('&');
    const std::string_view pair = rest.substr(0, amp);
    const auto eq = pair.find('=');
    if (pair.substr(0, eq) == key && eq != std::string_view::npos)
      return std::string(pair.substr(eq + 1));
    if (amp == std::string_view::npos) break;
    rest = rest.substr(amp + 1);
  }
  return "";
}

std::string_view path_of(std::string_view target) {
  return target.substr(0, target.find('?'));
}

std::string error_json(std::string_view message) {
  std::string out = "{\"error\":\"";
  for (char c : message) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) continue;
    out += c;
  }
  return out + "\"}";
}

class WsSession;

}  // namespace

struct Server::Impl {
  ServerOptions options;
  std::map<std::string, StaticFile> files;
  Validator validate;
  // The network side, on the io thread only.
  std::size_t connections = 0;
  std::uint64_t next_id = 1;
  std::map<std::uint64_t, std::weak_ptr<WsSession>> sessions;
  std::atomic<std::size_t> viewers{0};
  std::atomic<bool> encoding{false};
  // The controls, from the io thread to the simulation's.
  std::mutex mutex;
  std::condition_variable arrived;
  std::vector<Incoming> incoming;
  // Declared last: destroyed first, with the sessions its handlers hold (which touch the above).
  net::io_context ioc{1};
  tcp::acceptor acceptor{ioc};
  std::thread thread;

  void push(Incoming in) {
    {
      std::lock_guard lock(mutex);
      incoming.push_back(std::move(in));
    }
    arrived.notify_one();
  }
  void accept();
  template <class F>
  void each_session(F f);
};

namespace {

/// One open connection, counted while it lives.
class Slot {
 public:
  explicit Slot(Server::Impl& s) : s_(&s) { ++s_->connections; }
  Slot(Slot&& o) noexcept : s_(o.s_) { o.s_ = nullptr; }
  Slot(const Slot&) = delete;
  Slot& operator=(const Slot&) = delete;
  Slot& operator=(Slot&&) = delete;
  ~Slot() {
    if (s_) --s_->connections;
  }

 private:
  Server::Impl* s_;
};

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket socket, Server::Impl& s, Slot slot, bool control)
      : ws_(std::move(socket)),
        s_(s),
        slot_(std::move(slot)),
        id_(s.next_id++),
        control_(control) {}
  ~WsSession() {
    if (open_) --s_.viewers;
    s_.sessions.erase(id_);
  }

  void accept(http::request<http::string_body> request) {
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.read_message_max(std::max(s_.options.max_read, s_.options.max_message));
    ws_.async_accept(request, beast::bind_front_handler(&WsSession::on_accept, shared_from_this()));
  }

  void send_frame(std::shared_ptr<const std::string> png) {
    frame_ = std::move(png);
    kick();
  }
  void send_status(std::shared_ptr<const std::string> status) {
    status_ = std::move(status);
    kick();
  }
  void send_reply(std::string text) {
    if (replies_.size() < kMaxReplies) replies_.push_back(std::move(text));
    kick();
  }

 private:
  void on_accept(beast::error_code ec) {
    if (ec) return;
    open_ = true;
    ++s_.viewers;
    s_.sessions[id_] = weak_from_this();
    send_reply(std::string("{\"hello\":\"saltation serve\",\"viewer\":") + std::to_string(id_) +
               ",\"control\":" + (control_ ? "true" : "false") + "}");
    read();
  }

  void read() {
    ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::on_read, shared_from_this()));
  }

  void on_read(beast::error_code ec, std::size_t) {
    // Closed, broken, or too big (Beast closes with 1009 then): the session ends here.
    if (ec) return;
    const bool text = ws_.got_text();
    std::string message = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    if (!control_) {
      // A watcher's control: refused, and the socket closed with the reason.
      closing_ = true;
      ws_.async_close(
          websocket::close_reason(websocket::close_code::policy_error, "control needs the token"),
          [self = shared_from_this()](beast::error_code) {});
      return;
    }
    if (message.size() > s_.options.max_message) {
      send_reply(error_json("the control is " + std::to_string(message.size()) +
                            " bytes, more than " + std::to_string(s_.options.max_message)));
    } else if (!text) {
      send_reply(error_json("controls are text messages (JSON)"));
    } else if (std::string error = s_.validate(message); !error.empty()) {
      send_reply(error_json(error));
    } else {
      s_.push({id_, std::move(message)});
    }
    read();
  }

  void kick() {
    if (writing_ || !open_ || closing_) return;
    if (!replies_.empty()) {
      text_ = std::move(replies_.front());
      replies_.pop_front();
      write_text();
    } else if (status_) {
      out_ = std::move(status_);
      ws_.text(true);
      write(net::buffer(*out_));
    } else if (frame_) {
      out_ = std::move(frame_);
      ws_.binary(true);
      write(net::buffer(*out_));
    }
  }
  void write_text() {
    ws_.text(true);
    write(net::buffer(text_));
  }
  void write(net::const_buffer buffer) {
    writing_ = true;
    ws_.async_write(buffer, beast::bind_front_handler(&WsSession::on_write, shared_from_this()));
  }
  void on_write(beast::error_code ec, std::size_t) {
    writing_ = false;
    out_.reset();
    if (ec) return;
    kick();
  }

  websocket::stream<beast::tcp_stream> ws_;
  Server::Impl& s_;
  Slot slot_;
  std::uint64_t id_;
  bool control_;
  beast::flat_buffer buffer_;
  bool open_ = false, writing_ = false, closing_ = false;
  std::shared_ptr<const std::string> frame_, status_, out_;
  std::deque<std::string> replies_;
  std::string text_;
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, Server::Impl& s, Slot slot)
      : stream_(std::move(socket)), s_(s), slot_(std::move(slot)) {}

  void read() {
    parser_.emplace();
    parser_->header_limit(8 * 1024);
    parser_->body_limit(s_.options.max_message);
    stream_.expires_after(std::chrono::seconds(15));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::on_read, shared_from_this()));
  }

 private:
  void on_read(beast::error_code ec, std::size_t) {
    if (ec == http::error::end_of_stream || ec == beast::error::timeout ||
        ec == net::error::operation_aborted || ec == net::error::connection_reset ||
        ec == net::error::eof) {
      close();
      return;
    }
    if (ec == http::error::body_limit) {
      respond(http::status::payload_too_large, "application/json",
              error_json("the body is larger than " + std::to_string(s_.options.max_message) +
                         " bytes"),
              false);
      return;
    }
    if (ec) {
      respond(http::status::bad_request, "application/json",
              error_json("malformed HTTP request: " + ec.message()), false);
      return;
    }
    http::request<http::string_body> request = parser_->release();
    const std::string_view target(request.target().data(), request.target().size());
    const std::string_view path = path_of(target);
    const std::string token = query_value(target, "token");
    const bool holder = same_token(token, s_.options.token);
    if (path == "/ws") {
      if (!websocket::is_upgrade(request)) {
        respond(http::status::bad_request, "application/json", error_json("/ws is a WebSocket"),
                false);
        return;
      }
      if (!holder && !(token.empty() && s_.options.allow_watchers)) {
        respond(http::status::forbidden, "application/json",
                error_json(token.empty() ? "the URL needs the token (?token=...)" : "wrong token"),
                false);
        return;
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), s_, std::move(slot_), holder)
          ->accept(std::move(request));
      return;
    }
    if (path == "/control") {
      if (request.method() != http::verb::post) {
        respond(http::status::method_not_allowed, "application/json",
                error_json("POST a JSON control"), request.keep_alive());
      } else if (!holder) {
        respond(http::status::forbidden, "application/json",
                error_json(token.empty() ? "control needs the token (?token=...)" : "wrong token"),
                request.keep_alive());
      } else if (std::string error = s_.validate(request.body()); !error.empty()) {
        respond(http::status::bad_request, "application/json", error_json(error),
                request.keep_alive());
      } else {
        s_.push({0, request.body()});
        respond(http::status::accepted, "application/json", "{\"ok\":true}", request.keep_alive());
      }
      return;
    }
    if (request.method() != http::verb::get) {
      respond(http::status::method_not_allowed, "text/plain", "GET only\n", false);
      return;
    }
    const std::string name = path == "/" ? std::string("index.html") : std::string(path.substr(1));
    const auto file = s_.files.find(name);
    if (file == s_.files.end() || path.empty() || path[0] != '/') {
      respond(http::status::not_found, "text/plain", "not found\n", request.keep_alive());
      return;
    }
    respond(http::status::ok, file->second.type, std::string(file->second.body),
            request.keep_alive());
  }

  void respond(http::status status, std::string_view type, std::string body, bool keep_alive) {
    auto response = std::make_shared<http::response<http::string_body>>(status, 11);
    response->set(http::field::server, "saltation");
    response->set(http::field::content_type, std::string(type));
    response->set(http::field::cache_control, "no-store");
    response->set("X-Content-Type-Options", "nosniff");
    response->keep_alive(keep_alive);
    response->body() = std::move(body);
    response->prepare_payload();
    response_ = response;
    http::async_write(stream_, *response,
                      [self = shared_from_this(), keep_alive](beast::error_code ec, std::size_t) {
                        self->response_.reset();
                        if (ec || !keep_alive)
                          self->close();
                        else
                          self->read();
                      });
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
  }

  beast::tcp_stream stream_;
  Server::Impl& s_;
  Slot slot_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
  std::shared_ptr<void> response_;
};

}  // namespace

void Server::Impl::accept() {
  acceptor.async_accept([this](beast::error_code ec, tcp::socket socket) {
    if (ec == net::error::operation_aborted) return;
    if (!ec) {
      if (connections >= options.max_connections) {
        beast::error_code ignored;
        socket.close(ignored);  // full: refused at once
      } else {
        std::make_shared<HttpSession>(std::move(socket), *this, Slot(*this))->read();
      }
    }
    accept();
  });
}

template <class F>
void Server::Impl::each_session(F f) {
  for (auto it = sessions.begin(); it != sessions.end();) {
    if (auto s = it->second.lock()) {
      f(*s);
      ++it;
    } else {
      it = sessions.erase(it);
    }
  }
}

Server::Server(ServerOptions options, std::map<std::string, StaticFile> files, Validator validate)
    : impl_(std::make_shared<Impl>()) {
  Impl& s = *impl_;
  s.options = std::move(options);
  s.files = std::move(files);
  s.validate = std::move(validate);
  beast::error_code ec;
  const net::ip::address address = net::ip::make_address(s.options.bind, ec);
  if (ec) throw std::runtime_error("--bind " + s.options.bind + ": not an IP address");
  const tcp::endpoint endpoint(address, s.options.port);
  s.acceptor.open(endpoint.protocol(), ec);
  if (!ec) s.acceptor.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) s.acceptor.bind(endpoint, ec);
  if (!ec) s.acceptor.listen(net::socket_base::max_listen_connections, ec);
  if (ec)
    throw std::runtime_error("cannot listen on " + s.options.bind + ":" +
                             std::to_string(s.options.port) + ": " + ec.message());
  s.accept();
  s.thread = std::thread([&s] {
    for (;;) {
      try {
        s.ioc.run();
        return;
      } catch (const std::exception& e) {
        // A handler's failure costs its connection, never the server.
        std::fprintf(stderr, "saltation serve: %s\n", e.what());
      }
    }
  });
}

Server::~Server() {
  impl_->ioc.stop();
  if (impl_->thread.joinable()) impl_->thread.join();
}

unsigned short Server::port() const {
  return impl_->acceptor.local_endpoint().port();
}
std::size_t Server::viewers() const {
  return impl_->viewers.load();
}
bool Server::frame_in_flight() const {
  return impl_->encoding.load();
}

void Server::publish_frame(std::function<std::string()> encode, std::string status) {
  impl_->encoding = true;
  net::post(impl_->ioc, [s = impl_.get(), encode = std::move(encode), status = std::move(status)] {
    std::shared_ptr<const std::string> png;
    try {
      png = std::make_shared<const std::string>(encode());
    } catch (const std::exception& e) {
      std::fprintf(stderr, "saltation serve: frame not sent: %s\n", e.what());
    }
    s->encoding = false;
    auto text = std::make_shared<const std::string>(status);
    s->each_session([&](WsSession& w) {
      w.send_status(text);
      if (png) w.send_frame(png);
    });
  });
}

void Server::publish_status(std::string status) {
  net::post(impl_->ioc, [s = impl_.get(), status = std::move(status)] {
    auto text = std::make_shared<const std::string>(status);
    s->each_session([&](WsSession& w) { w.send_status(text); });
  });
}

void Server::reply(std::uint64_t viewer, std::string text) {
  if (viewer == 0) return;
  net::post(impl_->ioc, [s = impl_.get(), viewer, text = std::move(text)]() mutable {
    const auto it = s->sessions.find(viewer);
    if (it == s->sessions.end()) return;
    if (auto w = it->second.lock()) w->send_reply(std::move(text));
  });
}

std::vector<Incoming> Server::take() {
  std::lock_guard lock(impl_->mutex);
  return std::exchange(impl_->incoming, {});
}

void Server::wait(int ms) {
  std::unique_lock lock(impl_->mutex);
  impl_->arrived.wait_for(lock, std::chrono::milliseconds(ms),
                          [&] { return !impl_->incoming.empty(); });
}

}  // namespace saltation::serve
