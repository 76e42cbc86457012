// The page of `saltation serve` in a real browser: Debian's headless Chromium, driven through its
// DevTools protocol (cdp_client.h). The page loads from the binary and shows frames; its θ slider,
// perturb and pause buttons act on the session; two pages see the same session; what the canvas
// shows is the frame the renderer made. The other controls: test_browser_controls.cpp; hostile
// input while a page watches: test_browser_hostile.cpp. Skipped only when no Chromium is
// installed (CI installs it: scripts/install-deps.sh).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>
#include <string>
#include <thread>

#include "app/serve/browser_page.h"

namespace {

namespace cdp = saltation::testing::cdp;
using saltation::testing::serve::ServeProcess;
using json = nlohmann::json;
using namespace saltation::testing::browser;

TEST(Browser, PageLoadsAndFramesArrive) {
  ServeProcess p("browser-load", {}, "640x192");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("load");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  EXPECT_EQ(page.eval("saltation.control"), true);
  EXPECT_EQ(page.eval("document.getElementById('frame').width"), 640);
  const json words = page.eval("document.getElementById('status').textContent");
  ASSERT_TRUE(words.is_string());
  EXPECT_NE(words.get<std::string>().find("real time"), std::string::npos) << words;
  EXPECT_TRUE(page.wait_for("saltation.history.length > 5"));
  // The live plots are drawn: q̃(t), airborne(t) and the wind profile beside the log law.
  for (const char* plot : {"plot-q", "plot-air", "plot-wind"})
    EXPECT_TRUE(page.wait_for(std::string("(() => { const c = document.getElementById('") + plot +
                              "'); const a = c.getContext('2d').getImageData(0, 0, c.width, "
                              "c.height).data; let n = 0; for (let i = 3; i < a.length; i += 4) "
                              "n += a[i] > 0; return n > 500; })()"))
        << plot;
  // The screenshot the README shows (SALTATION_SERVE_SCREENSHOT=FILE keeps it).
  const std::string png = page.screenshot();
  EXPECT_EQ(png.substr(0, 4), "\x89PNG");
  if (const char* keep = std::getenv("SALTATION_SERVE_SCREENSHOT"))
    std::ofstream(keep, std::ios::binary) << png;
}

TEST(Browser, MovingTheThetaSliderChangesTheThetaTheStatusReports) {
  ServeProcess p("browser-theta");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("theta");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  ASSERT_EQ(page.eval("const s = document.getElementById('theta'); s.value = '0.045';"
                      "s.dispatchEvent(new Event('input')); s.dispatchEvent(new Event('change'));"
                      "true"),
            true);
  EXPECT_TRUE(page.wait_for("Math.abs(saltation.status.theta - 0.045) < 1e-9", 20));
  // Typed, too.
  ASSERT_EQ(page.eval("const n = document.getElementById('theta-typed'); n.value = '0.0625';"
                      "n.dispatchEvent(new Event('change')); true"),
            true);
  EXPECT_TRUE(page.wait_for("Math.abs(saltation.status.theta - 0.0625) < 1e-9", 20));
  // A typed value out of range is refused, and the page says why.
  ASSERT_EQ(page.eval("const m = document.getElementById('theta-typed'); m.value = '50';"
                      "m.dispatchEvent(new Event('change')); true"),
            true);
  EXPECT_TRUE(page.wait_for("saltation.errors.length > 0", 20));
  EXPECT_TRUE(page.wait_for("document.getElementById('message').textContent.includes('0 to 10')"));
  EXPECT_TRUE(page.wait_for("Math.abs(saltation.status.theta - 0.0625) < 1e-9", 20));
}

TEST(Browser, PerturbLiftsGrains) {
  // No wind: the grains settle, and only the perturbation lifts any.
  ServeProcess p("browser-perturb", {"--set", "wind.shields=0"});
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("perturb");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  ASSERT_TRUE(page.wait_for("saltation.status.airborne == 0 && saltation.status.t > 0.3", 60))
      << page.eval("saltation.status").dump();
  click(page, "perturb");
  EXPECT_TRUE(page.wait_for("saltation.status.airborne > 0", 20));
  EXPECT_TRUE(
      page.wait_for("saltation.answers.some(a => a.ok == 'perturb' && "
                    "a.message.includes('grains lifted'))"));
}

TEST(Browser, PauseStopsTheFrameCounter) {
  ServeProcess p("browser-pause");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("pause");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  click(page, "pause");
  ASSERT_TRUE(page.wait_for("saltation.status.paused", 20));
  EXPECT_EQ(page.eval("document.getElementById('pause').textContent"), "Resume");
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  const json a = page.eval("saltation.frameIndex");
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_EQ(page.eval("saltation.frameIndex"), a);
  click(page, "step");
  EXPECT_TRUE(page.wait_for("saltation.frameIndex > " + a.dump(), 20));
  click(page, "pause");  // resumes
  EXPECT_TRUE(page.wait_for(
      "!saltation.status.paused && saltation.frameIndex > " + std::to_string(a.get<long>() + 5),
      20));
}

TEST(Browser, TwoPagesSeeTheSameSession) {
  ServeProcess p("browser-two");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("two");
  NEED_CHROMIUM(browser);
  cdp::Page projector, laptop;
  open_page(projector, browser, p);
  open_page(laptop, browser, p);
  // The laptop pauses; the projector shows the same frame, the same time.
  click(laptop, "pause");
  ASSERT_TRUE(projector.wait_for("saltation.status.paused", 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const json a = projector.eval("[saltation.frameIndex, saltation.status.t]");
  const json b = laptop.eval("[saltation.frameIndex, saltation.status.t]");
  EXPECT_EQ(a, b);
  EXPECT_EQ(projector.eval("saltation.status.viewers"), 2);
}

TEST(Browser, TheLessonButtonPlaysALessonWithItsCaptions) {
  ServeProcess p("browser-lesson");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("lesson");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  ASSERT_EQ(page.eval("document.getElementById('lesson').value = 'hysteresis', true"), true);
  click(page, "lesson-play");
  EXPECT_TRUE(
      page.wait_for("saltation.status.lesson && saltation.status.lesson.name == "
                    "'hysteresis' && saltation.status.caption.includes('0.05')",
                    20));
  EXPECT_TRUE(page.wait_for(
      "document.getElementById('lesson-status').textContent.includes('playing hysteresis')"));
  click(page, "lesson-stop");
  EXPECT_TRUE(page.wait_for("saltation.status.lesson === null", 20));
}

TEST(Browser, TheCanvasShowsTheRenderersFrame) {
  ServeProcess p("browser-pixels", {}, "480x144");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("pixels");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  click(page, "pause");
  ASSERT_TRUE(page.wait_for("saltation.status.paused", 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));
  // The PNG the page got, decoded by the browser, against the canvas's pixels.
  const json same = page.eval(R"(
    (async () => {
      const c = document.getElementById('frame');
      const bitmap = await createImageBitmap(saltation.lastFrame);
      const o = new OffscreenCanvas(bitmap.width, bitmap.height);
      o.getContext('2d').drawImage(bitmap, 0, 0);
      const a = o.getContext('2d').getImageData(0, 0, bitmap.width, bitmap.height).data;
      const b = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
      if (a.length != b.length) return -1;
      let differ = 0;
      for (let i = 0; i < a.length; ++i) if (a[i] != b[i]) ++differ;
      return differ;
    })()
  )");
  EXPECT_EQ(same, 0) << page.last_error();
  EXPECT_EQ(page.eval("[document.getElementById('frame').width, "
                      "document.getElementById('frame').height]"),
            json::array({480, 144}));
}

}  // namespace
