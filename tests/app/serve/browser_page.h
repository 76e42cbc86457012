// What the browser tests of `saltation serve` share: a Chromium (skipped only when none is
// installed), a page of it showing the served page with frames arriving, and the page's controls
// worked as a user works them (a click, a value chosen and its change event).
#pragma once

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

#include "app/serve/cdp_client.h"
#include "app/serve/serve_process.h"

namespace saltation::testing::browser {

using json = nlohmann::json;

#define NEED_CHROMIUM(browser)                                              \
  if (!(browser).installed())                                               \
    GTEST_SKIP() << "chromium is not installed (apt-get install chromium)"; \
  ASSERT_TRUE((browser).running()) << (browser).log()

/// A page of the browser showing `url`, frames arriving.
inline void open_url(cdp::Page& page, const cdp::Chromium& browser, const std::string& url) {
  ASSERT_TRUE(page.open(browser)) << browser.log();
  ASSERT_TRUE(page.call("Runtime.enable"));
  ASSERT_TRUE(page.navigate(url));
  ASSERT_TRUE(page.wait_for("window.saltation && saltation.frames > 2", 60))
      << page.last_error() << "\n"
      << page.eval("document.body.innerText").dump();
}

/// A page of the browser showing the served page (with the token), frames arriving.
inline void open_page(cdp::Page& page, const cdp::Chromium& browser, const serve::ServeProcess& p) {
  open_url(page, browser, p.url());
}

/// Clicks a button (or a checkbox) of the page by its id.
inline void click(cdp::Page& page, const std::string& id) {
  ASSERT_EQ(page.eval("document.getElementById('" + id + "').click(), true"), true)
      << page.last_error();
}

/// The JavaScript that chooses `value` in a select or text field by its id and fires its change
/// event; true when the field took the value.
inline std::string choice(const std::string& id, const std::string& value) {
  return "(() => { const e = document.getElementById('" + id + "'); e.value = '" + value +
         "'; e.dispatchEvent(new Event('change')); return e.value == '" + value + "'; })()";
}

/// Chooses `value` in a select or text field by its id, and fires its change event.
inline void choose(cdp::Page& page, const std::string& id, const std::string& value) {
  ASSERT_EQ(page.eval(choice(id, value)), true)
      << id << " = " << value << ": " << page.last_error();
}

/// Waits for the next frame the page draws; its index.
inline long next_frame(cdp::Page& page) {
  const long now = page.eval("saltation.frameIndex").get<long>();
  EXPECT_TRUE(page.wait_for("saltation.frameIndex > " + std::to_string(now), 20));
  return page.eval("saltation.frameIndex").get<long>();
}

/// A checksum of the canvas's pixels (what the viewer sees), to tell frames apart.
inline json canvas_sum(cdp::Page& page) {
  return page.eval(R"((() => {
    const c = document.getElementById('frame');
    const a = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let h = 0;
    for (let i = 0; i < a.length; ++i) h = (h * 31 + a[i]) >>> 0;
    return h;
  })())");
}

}  // namespace saltation::testing::browser
