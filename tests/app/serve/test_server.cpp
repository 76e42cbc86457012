// The server alone, in this process (no simulation): it serves only the files it was given,
// wants the token for controls and WebSockets, answers bad HTTP with a 4xx, caps connections and
// message sizes, and hands frames to viewers newest first.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "app/serve/net_client.h"
#include "app/serve/server.h"

namespace saltation::serve {
namespace {

namespace net = saltation::testing::net;

class ServerTest : public ::testing::Test {
 protected:
  void start(bool watchers = false, std::size_t max_connections = 64) {
    ServerOptions o;
    o.port = 0;
    o.token = token;
    o.allow_watchers = watchers;
    o.max_connections = max_connections;
    o.max_message = 1024;
    o.max_read = 4096;
    server = std::make_unique<Server>(
        o,
        std::map<std::string, StaticFile>{{"index.html", {"text/html", "<p>page</p>"}},
                                          {"app.js", {"text/javascript", "let x = 1;"}}},
        [](std::string_view text) {
          return text.find("bad") == std::string_view::npos ? std::string() : "bad control";
        });
  }
  unsigned short port() const { return server->port(); }
  std::string ws_target() const { return "/ws?token=" + token; }

  const std::string token = random_token();
  std::unique_ptr<Server> server;
};

TEST(ServerToken, Is128RandomBitsInHex) {
  const std::string a = random_token(), b = random_token();
  EXPECT_EQ(a.size(), 32u);
  EXPECT_EQ(a.find_first_not_of("0123456789abcdef"), std::string::npos);
  EXPECT_NE(a, b);
}

TEST_F(ServerTest, ServesOnlyItsFiles) {
  start();
  const std::string page = net::http_get(port(), "/");
  EXPECT_EQ(net::http_status(page), 200);
  EXPECT_EQ(net::http_body(page), "<p>page</p>");
  EXPECT_NE(page.find("Content-Type: text/html"), std::string::npos);
  EXPECT_EQ(net::http_status(net::http_get(port(), "/app.js")), 200);
  for (const char* target : {"/../../etc/passwd", "/..%2f..%2fetc%2fpasswd", "/etc/passwd",
                             "//etc/passwd", "/app.js/../index.html", "/nothing", "/ws/.."})
    EXPECT_EQ(net::http_status(net::http_get(port(), target)), 404) << target;
  EXPECT_EQ(net::http_status(net::http_get(port(), "*")), 404);
}

TEST_F(ServerTest, BadHttpIsA4xxAndTheServerCarriesOn) {
  start();
  EXPECT_EQ(net::http_status(net::http_raw(port(), "NONSENSE\r\n\r\n")), 400);
  EXPECT_EQ(
      net::http_status(net::http_raw(port(), "GET / HTTP/1.1\r\nHost: x\r\nBad header\r\n\r\n")),
      400);
  const std::string big(8000, 'x');
  EXPECT_EQ(
      net::http_status(net::http_raw(port(), "POST /control?token=" + token +
                                                 " HTTP/1.1\r\nHost: x\r\nContent-Length: " +
                                                 std::to_string(big.size()) + "\r\n\r\n" + big)),
      413);
  EXPECT_EQ(net::http_status(
                net::http_raw(port(), "DELETE / HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n")),
            405);
  EXPECT_EQ(net::http_status(net::http_get(port(), "/")), 200);
}

TEST_F(ServerTest, ControlsNeedTheToken) {
  start();
  const auto post = [&](const std::string& target, const std::string& body) {
    return net::http_status(net::http_raw(
        port(), "POST " + target + " HTTP/1.1\r\nHost: x\r\nConnection: close\r\nContent-Length: " +
                    std::to_string(body.size()) + "\r\n\r\n" + body));
  };
  EXPECT_EQ(post("/control", "{}"), 403);
  EXPECT_EQ(post("/control?token=0123", "{}"), 403);
  EXPECT_EQ(post("/control?token=" + token, "bad"), 400);
  EXPECT_EQ(post("/control?token=" + token, "{\"cmd\":\"perturb\"}"), 202);
  const auto in = server->take();
  ASSERT_EQ(in.size(), 1u);
  EXPECT_EQ(in[0].text, "{\"cmd\":\"perturb\"}");
  EXPECT_EQ(net::http_status(net::http_get(port(), "/control?token=" + token)), 405);

  net::WsClient none, wrong;
  int status = 0;
  EXPECT_FALSE(none.connect(port(), "/ws", &status));
  EXPECT_EQ(status, 403);
  EXPECT_FALSE(wrong.connect(port(), "/ws?token=" + std::string(32, 'a'), &status));
  EXPECT_EQ(status, 403);
  EXPECT_EQ(server->viewers(), 0u);
}

TEST_F(ServerTest, WatchersWatchAndTheirControlClosesThem) {
  start(true);
  net::WsClient watcher, holder;
  ASSERT_TRUE(watcher.connect(port(), "/ws"));
  ASSERT_TRUE(holder.connect(port(), ws_target()));
  const auto hello = watcher.read_json([](const auto& j) { return j.contains("hello"); });
  ASSERT_TRUE(hello);
  EXPECT_EQ((*hello)["control"], false);
  ASSERT_TRUE(watcher.send("{\"cmd\":\"perturb\"}"));
  EXPECT_FALSE(watcher.read_json([](const auto&) { return false; }, 5));
  EXPECT_TRUE(watcher.closed());
  EXPECT_EQ(watcher.close_reason(), "control needs the token");
  // The holder still gets what is published.
  server->publish_status("{\"frame\":1}");
  EXPECT_TRUE(holder.read_json([](const auto& j) { return j.contains("frame"); }));
  EXPECT_TRUE(server->take().empty());
}

TEST_F(ServerTest, BadControlsAreAnsweredAndGoodOnesQueued) {
  start();
  net::WsClient c;
  ASSERT_TRUE(c.connect(port(), ws_target()));
  ASSERT_TRUE(c.send("{\"bad\":1}"));
  const auto error = c.read_json([](const auto& j) { return j.contains("error"); });
  ASSERT_TRUE(error);
  EXPECT_EQ((*error)["error"], "bad control");
  ASSERT_TRUE(c.send("binary", true));
  EXPECT_TRUE(c.read_json([](const auto& j) { return j.contains("error"); }));
  ASSERT_TRUE(c.send("{\"cmd\":\"step\"}"));
  server->wait(2000);
  const auto in = server->take();
  ASSERT_EQ(in.size(), 1u);
  server->reply(in[0].viewer, "{\"ok\":\"step\"}");
  EXPECT_TRUE(c.read_json([](const auto& j) { return j.contains("ok"); }));
  // Longer than a control: read, and answered with the sizes.
  ASSERT_TRUE(c.send(std::string(2000, ' ')));
  const auto long_one = c.read_json([](const auto& j) { return j.contains("error"); });
  ASSERT_TRUE(long_one);
  EXPECT_EQ((*long_one)["error"], "the control is 2000 bytes, more than 1024");
  // Past what the server reads: closed (1009, message too big), the server carries on.
  c.send(std::string(5000, ' '));  // the server may close before all of it is written
  EXPECT_FALSE(c.read_json([](const auto&) { return false; }, 5));
  EXPECT_TRUE(c.closed());
  // 1009 (message too big), when the close frame gets here before the reset of the rest.
  EXPECT_TRUE(c.close_code() == 1009 || c.close_code() == 0) << c.close_code();
  net::WsClient d;
  EXPECT_TRUE(d.connect(port(), ws_target()));
}

bool settles(const Server& server, std::size_t viewers) {
  for (int i = 0; i < 100; ++i) {
    if (server.viewers() == viewers) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return false;
}

TEST_F(ServerTest, AHundredConnectionsOpenedAndDropped) {
  start();
  for (int i = 0; i < 100; ++i) {
    net::WsClient c;
    ASSERT_TRUE(c.connect(port(), ws_target())) << i;
  }
  // And 100 that send half a request, or nothing, and go.
  for (int i = 0; i < 100; ++i) net::http_raw(port(), i % 2 ? "GET / HT" : "", 0.01);
  EXPECT_TRUE(settles(*server, 0));
  net::WsClient c;
  EXPECT_TRUE(c.connect(port(), ws_target()));
  EXPECT_EQ(net::http_status(net::http_get(port(), "/")), 200);
}

TEST_F(ServerTest, ConnectionsAreCapped) {
  start(false, 8);
  {
    std::vector<std::unique_ptr<net::WsClient>> many;
    int refused = 0;
    for (int i = 0; i < 12; ++i) {
      many.push_back(std::make_unique<net::WsClient>());
      if (!many.back()->connect(port(), ws_target(), nullptr, 3)) ++refused;
    }
    EXPECT_EQ(refused, 4);
  }
  EXPECT_TRUE(settles(*server, 0));
  net::WsClient c;
  EXPECT_TRUE(c.connect(port(), ws_target()));
}

TEST_F(ServerTest, AViewerHoldsTheNewestFrameOnly) {
  start();
  net::WsClient c;
  ASSERT_TRUE(c.connect(port(), ws_target()));
  ASSERT_TRUE(c.read_json([](const auto& j) { return j.contains("hello"); }));
  // Frames of 1 MB published faster than the viewer reads: it skips, the publisher never waits.
  const auto start_time = std::chrono::steady_clock::now();
  for (int i = 0; i < 200; ++i) {
    while (server->frame_in_flight()) std::this_thread::yield();
    server->publish_frame([i] { return std::to_string(i) + std::string(1 << 20, 'x'); },
                          "{\"frame\":" + std::to_string(i) + "}");
  }
  const double took =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_time).count();
  EXPECT_LT(took, 10.0);
  int frames = 0, last = -1;
  for (;;) {
    auto m = c.read(2);
    if (!m) break;
    if (!m->binary) continue;
    ++frames;
    last = std::stoi(m->data.substr(0, m->data.find('x')));
  }
  EXPECT_EQ(last, 199);
  EXPECT_LT(frames, 200);
}

}  // namespace
}  // namespace saltation::serve
