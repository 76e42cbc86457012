// Bad and hostile input to `saltation serve` while a headless Chromium page watches: each gets a
// clear 4xx (or its socket closed with the reason) and the page's frames keep coming. What a
// browser can send, the page sends itself (fetch, WebSockets of its own); what no browser sends
// (malformed HTTP, a literal "/../", a reader that stops) comes from raw sockets of the test.
// And the token: without it a page is refused, or with --allow-watchers it watches and cannot
// drive the session.
#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <thread>

#include "app/serve/browser_page.h"
#include "app/serve/net_client.h"

namespace {

namespace cdp = saltation::testing::cdp;
namespace net = saltation::testing::net;
using saltation::testing::serve::ServeProcess;
using json = nlohmann::json;
using namespace saltation::testing::browser;

/// The page still shows a running session: frames drawn after now.
void still_served(cdp::Page& page, const std::string& after) {
  const long frames = page.eval("saltation.frames").get<long>();
  EXPECT_TRUE(page.wait_for("saltation.frames > " + std::to_string(frames + 5), 20))
      << "after " << after;
  EXPECT_EQ(page.eval("saltation.connected"), true) << "after " << after;
}

TEST(BrowserHostile, BadControlsFromThePageAreA4xxWithTheReason) {
  ServeProcess p("hostile-controls");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("hostile-controls");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  // [target, method, body] -> [status, body], through the browser's own fetch.
  const auto fetch = [&](const std::string& target, const std::string& method,
                         const std::string& body) {
    const json r = page.eval("(async () => { const r = await fetch(" + json(target).dump() +
                             ", {method: " + json(method).dump() +
                             (method == "POST" ? ", body: " + body : std::string()) +
                             "}); return [r.status, await r.text()]; })()");
    EXPECT_TRUE(r.is_array()) << target << ": " << page.last_error();
    return r.is_array() ? r : json::array({0, ""});
  };
  const std::string control = "/control?token=" + p.url().substr(p.url().find("token=") + 6);
  struct Case {
    std::string target, method, body;
    int status;
    std::string says;
  };
  const std::vector<Case> cases = {
      {control, "POST", R"('{"cmd":"theta","value":"NaN"}')", 400, "must be a number"},
      {control, "POST", R"('{"cmd":"theta","value":NaN}')", 400, "not JSON"},
      {control, "POST", R"('{"cmd":"theta","value":20}')", 400, "0 to 10"},
      {control, "POST", R"('{"cmd":"theta","value":-1}')", 400, "wind.shields"},
      {control, "POST", R"('{"cmd":"speed","value":-2}')", 400, "speed"},
      {control, "POST", R"('{"cmd":"explode"}')", 400, "unknown control"},
      {control, "POST", R"('{')", 400, "not JSON"},
      {control, "POST", "'x'.repeat(100000)", 413, "larger than"},
      {control, "GET", "", 405, "POST a JSON control"},
      {"/control", "POST", R"('{"cmd":"perturb"}')", 403, "needs the token"},
      {"/control?token=0123456789abcdef0123456789abcdef", "POST", R"('{"cmd":"perturb"}')", 403,
       "wrong token"},
      {"/ws", "GET", "", 400, "WebSocket"},
      {"/..%2f..%2fetc%2fpasswd", "GET", "", 404, "not found"},
      {"/%2e%2e/%2e%2e/etc/passwd", "GET", "", 404, "not found"},
      {"/index.html%00.js", "GET", "", 404, "not found"},
  };
  for (const Case& c : cases) {
    const json r = fetch(c.target, c.method, c.body);
    EXPECT_EQ(r[0], c.status) << c.method << " " << c.target << " " << c.body;
    EXPECT_NE(r[1].get<std::string>().find(c.says), std::string::npos)
        << c.target << " " << c.body << " -> " << r[1];
  }
  EXPECT_DOUBLE_EQ(page.eval("saltation.status.theta").get<double>(), 0.1);  // nothing applied
  still_served(page, "bad controls over HTTP");

  // The same over a WebSocket of the page's own: an error answer each, an oversized control
  // included.
  const json ws = page.eval(R"((async () => {
    const ws = new WebSocket("ws://" + location.host + "/ws" + location.search);
    const errors = [];
    let closed = null;
    ws.onmessage = (e) => {
      if (typeof e.data !== "string") return;
      const m = JSON.parse(e.data);
      if (m.error) errors.push(m.error);
    };
    ws.onclose = (e) => { closed = e.code; };
    await new Promise((r) => { ws.onopen = r; });
    for (const t of ['{"cmd":"theta","value":1e999}', '{"cmd":"speed","value":-2}',
                     '{"cmd":"explode"}', '[1,2]'])
      ws.send(t);
    ws.send(new Uint8Array([1, 2, 3]));
    ws.send("x".repeat(100000));
    const until = performance.now() + 10000;
    while (errors.length < 6 && performance.now() < until)
      await new Promise((r) => setTimeout(r, 50));
    ws.close();
    return {errors, closed};
  })())");
  ASSERT_TRUE(ws.is_object()) << page.last_error();
  ASSERT_EQ(ws["errors"].size(), 6u) << ws.dump();
  EXPECT_NE(ws["errors"][1].get<std::string>().find("speed"), std::string::npos) << ws.dump();
  EXPECT_NE(ws["errors"][2].get<std::string>().find("unknown control"), std::string::npos);
  EXPECT_NE(ws["errors"][4].get<std::string>().find("text messages"), std::string::npos);
  EXPECT_EQ(ws["errors"][5], "the control is 100000 bytes, more than 8192");
  EXPECT_EQ(ws["closed"], nullptr) << ws.dump();  // the server kept the socket open
  still_served(page, "bad controls over a WebSocket");
}

TEST(BrowserHostile, RawBadHttpDroppedConnectionsAndAStalledReaderLeaveThePageServed) {
  ServeProcess p("hostile-raw");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("hostile-raw");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  EXPECT_EQ(net::http_status(net::http_raw(p.port(), "NONSENSE\r\n\r\n")), 400);
  EXPECT_EQ(net::http_status(net::http_raw(p.port(), "GET / HTTP/1.1\r\nBad header\r\n\r\n")), 400);
  const std::string passwd = net::http_get(p.port(), "/../../etc/passwd");
  EXPECT_EQ(net::http_status(passwd), 404);
  EXPECT_EQ(passwd.find("root:"), std::string::npos);
  still_served(page, "malformed HTTP and a path traversal");

  // 100 connections opened and dropped: WebSockets from the page, raw ones from here.
  const json opened = page.eval(R"((async () => {
    let opened = 0;
    for (let i = 0; i < 100; ++i) {
      const ws = new WebSocket("ws://" + location.host + "/ws" + location.search);
      const ok = await new Promise((r) => { ws.onopen = () => r(true); ws.onerror = () => r(false); });
      if (ok) ++opened;
      ws.close();
    }
    return opened;
  })())",
                                60);
  EXPECT_EQ(opened, 100) << page.last_error();
  for (int i = 0; i < 100; ++i) net::http_raw(p.port(), i % 2 ? "GET / HTTP/1.1\r\nHo" : "", 0.01);
  still_served(page, "100 connections opened and dropped");
  EXPECT_TRUE(page.wait_for("saltation.status.viewers == 1", 20))
      << page.eval("saltation.status.viewers");

  // A viewer that connects and never reads: the session and the page go on.
  net::WsClient stalled;
  ASSERT_TRUE(stalled.connect(p.port(), p.target()));
  ASSERT_TRUE(page.wait_for("saltation.status.viewers == 2", 20));
  const long t0 = page.eval("saltation.status.steps").get<long>();
  std::this_thread::sleep_for(std::chrono::seconds(4));
  still_served(page, "a viewer that stopped reading");
  EXPECT_GT(page.eval("saltation.status.steps").get<long>(), t0 + 1000);
}

TEST(BrowserHostile, WithoutTheTokenAPageIsRefusedAndSaysWhy) {
  ServeProcess p("hostile-token");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("hostile-token");
  NEED_CHROMIUM(browser);
  const std::string base = "http://127.0.0.1:" + std::to_string(p.port()) + "/";
  for (const std::string url : {base, base + "?token=0123456789abcdef0123456789abcdef"}) {
    cdp::Page page;
    ASSERT_TRUE(page.open(browser)) << browser.log();
    ASSERT_TRUE(page.navigate(url));
    EXPECT_TRUE(
        page.wait_for("window.saltation && document.getElementById('status').textContent.includes("
                      "'the URL lacks the token')",
                      30))
        << url << ": " << page.eval("document.body.innerText").dump();
    EXPECT_EQ(page.eval("saltation.frames"), 0) << url;
    EXPECT_EQ(page.eval("saltation.status"), nullptr) << url;
  }
}

TEST(BrowserHostile, AllowedWatchersSeeTheSessionButTheirControlsAreRefused) {
  ServeProcess p("hostile-watchers", {"--allow-watchers"});
  ASSERT_TRUE(p.started()) << p.log();
  EXPECT_NE(p.log().find("alone watches"), std::string::npos) << p.log();
  cdp::Chromium browser("hostile-watchers");
  NEED_CHROMIUM(browser);
  cdp::Page teacher, projector;
  open_page(teacher, browser, p);
  open_url(projector, browser, "http://127.0.0.1:" + std::to_string(p.port()) + "/");
  EXPECT_EQ(projector.eval("saltation.control"), false);
  EXPECT_EQ(projector.eval("document.body.classList.contains('watcher')"), true);
  EXPECT_TRUE(projector.wait_for(
      "document.getElementById('message').textContent.includes('the controls need the URL')"));
  EXPECT_EQ(teacher.eval("saltation.control"), true);
  // The teacher drives; the projector follows.
  click(teacher, "pause");
  EXPECT_TRUE(projector.wait_for("saltation.status.paused", 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  EXPECT_EQ(projector.eval("[saltation.frameIndex, saltation.status.t]"),
            teacher.eval("[saltation.frameIndex, saltation.status.t]"));
  // A control from the projector (its controls are greyed out; sent by hand): refused, and its
  // socket closed with the reason. The session is the teacher's as before.
  ASSERT_EQ(projector.eval("saltation.send({cmd: 'theta', value: 0.05})"), true);
  EXPECT_TRUE(projector.wait_for(
      "!saltation.connected && document.getElementById('status').textContent.includes("
      "'control needs the token')",
      20))
      << projector.eval("document.getElementById('status').textContent");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_DOUBLE_EQ(teacher.eval("saltation.status.theta").get<double>(), 0.1);
  click(teacher, "pause");  // resumes
  still_served(teacher, "a watcher's control");
}

}  // namespace
