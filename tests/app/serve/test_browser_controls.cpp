// Every control of the page of `saltation serve`, worked in headless Chromium as a teacher works
// it: the effect boxes, the speed menu, colour-by, overlays and the colour lock, zoom and pan, the
// caption, record, and the snapshot the browser downloads. Each is checked twice: in the status
// the session reports, and where it shows (the canvas's pixels, the files written).
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <thread>

#include "app/serve/browser_page.h"
#include "render/png_io.h"

namespace {

namespace cdp = saltation::testing::cdp;
namespace fs = std::filesystem;
using saltation::testing::serve::ServeProcess;
using json = nlohmann::json;
using namespace saltation::testing::browser;

/// Pauses the session and waits until the page shows the paused frame.
void pause(cdp::Page& page) {
  click(page, "pause");
  ASSERT_TRUE(page.wait_for("saltation.status.paused", 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(800));  // the frame drawn after it
}

/// Works a control of the paused page and waits for the frame it redraws; that frame's pixels.
json redrawn(cdp::Page& page, const std::string& action) {
  const long before = page.eval("saltation.frameIndex").get<long>();
  EXPECT_EQ(page.eval("(" + action + "), true"), true) << action << ": " << page.last_error();
  EXPECT_TRUE(page.wait_for("saltation.frameIndex > " + std::to_string(before), 20)) << action;
  std::this_thread::sleep_for(std::chrono::milliseconds(200));  // drawn (createImageBitmap)
  return canvas_sum(page);
}

TEST(BrowserControls, TheEffectBoxesSwitchLiftFeedbackAndPerturbation) {
  ServeProcess p("controls-effects");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("effects");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  for (const std::string id : {"lift", "feedback", "perturbation"}) {
    const json was = page.eval("saltation.status.effects." + id);
    ASSERT_TRUE(was.is_boolean()) << id;
    EXPECT_EQ(page.eval("document.getElementById('" + id + "').checked"), was) << id;
    const std::string flipped = was.get<bool>() ? "false" : "true";
    click(page, id);
    EXPECT_TRUE(page.wait_for("saltation.status.effects." + id + " === " + flipped, 20)) << id;
    // The box shows what the session does, after the page stops holding its own change.
    std::this_thread::sleep_for(std::chrono::milliseconds(1700));
    EXPECT_EQ(page.eval("document.getElementById('" + id + "').checked").dump(), flipped) << id;
    click(page, id);
    EXPECT_TRUE(page.wait_for("saltation.status.effects." + id + " === " + was.dump(), 20)) << id;
  }
}

TEST(BrowserControls, TheSpeedMenuHoldsTheRunToTheRateAsked) {
  ServeProcess p("controls-speed");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("speed");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  // Simulated seconds per wall second, measured by the page over `seconds`.
  const auto rate = [&](double seconds) {
    return page
        .eval(
            "(async () => { const t0 = saltation.status.t, w0 = performance.now();"
            "await new Promise(r => setTimeout(r, " +
                std::to_string(int(seconds * 1000)) +
                "));"
                "return (saltation.status.t - t0) / ((performance.now() - w0) / 1000); })()",
            seconds + 10)
        .get<double>();
  };
  choose(page, "speed", "0.01");  // 100× slow motion
  ASSERT_TRUE(page.wait_for("saltation.status.speed == 0.01", 20));
  EXPECT_TRUE(page.wait_for("saltation.status.status.includes('(speed limit 0.01)')", 20))
      << page.eval("saltation.status.status");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const double slow = rate(3);
  // At most the rate asked (the frame period rounds the measurement: 10%), and not far below it
  // on this small bed, which runs several times faster than that even on a loaded machine.
  EXPECT_LT(slow, 0.011);
  EXPECT_GT(slow, 0.005);
  choose(page, "speed", "0");
  ASSERT_TRUE(page.wait_for("saltation.status.speed == 0", 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_GT(rate(3), 2 * slow);
  EXPECT_EQ(page.eval("saltation.status.status").get<std::string>().find("speed limit"),
            std::string::npos);
}

TEST(BrowserControls, ColourByOverlaysAndTheColourLockRedrawThePausedFrame) {
  ServeProcess p("controls-colour", {}, "480x144");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("colour");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  pause(page);
  const json speed = canvas_sum(page);
  const json vx = redrawn(page, choice("color-by", "vx"));
  EXPECT_EQ(page.eval("saltation.status.color_by"), "vx");
  EXPECT_NE(vx, speed);
  const json wind = redrawn(page, "document.querySelector('input[value=wind]').click()");
  EXPECT_EQ(page.eval("saltation.status.overlays"), json::array({"wind"}));
  EXPECT_NE(wind, vx);
  const json both = redrawn(page, "document.querySelector('input[value=h0]').click()");
  EXPECT_EQ(page.eval("saltation.status.overlays"), json::array({"wind", "h0"}));
  EXPECT_NE(both, wind);
  // Back to speed without overlays: the first frame again, pixel for pixel.
  redrawn(page, "document.querySelector('input[value=wind]').click()");
  redrawn(page, "document.querySelector('input[value=h0]').click()");
  const json again = redrawn(page, choice("color-by", "speed"));
  EXPECT_EQ(page.eval("saltation.status.overlays"), json::array());
  EXPECT_EQ(again, speed);
  // The colour range set free: each frame takes its own.
  redrawn(page, "document.getElementById('color-lock').click()");
  EXPECT_EQ(page.eval("saltation.status.color_locked"), false);
}

TEST(BrowserControls, ZoomAndPanShowAPartOfTheDomainAndWholeShowsItAll) {
  ServeProcess p("controls-zoom", {}, "480x144");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("zoom");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  pause(page);
  const json whole = canvas_sum(page);
  const json in = redrawn(page, "document.getElementById('zoom-in').click()");
  EXPECT_EQ(page.eval("saltation.status.zoomed"), true);
  EXPECT_NE(in, whole);
  const json right = redrawn(page, "document.getElementById('pan-right').click()");
  EXPECT_NE(right, in);
  const json left = redrawn(page, "document.getElementById('pan-left').click()");
  EXPECT_EQ(left, in);  // one step right and one back: the same part of the domain
  redrawn(page, "document.getElementById('zoom-out').click()");
  const json reset = redrawn(page, "document.getElementById('zoom-reset').click()");
  EXPECT_EQ(page.eval("saltation.status.zoomed"), false);
  EXPECT_EQ(reset, whole);
}

TEST(BrowserControls, ACaptionTypedIsDrawnOnTheFrames) {
  ServeProcess p("controls-caption", {}, "480x144");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("caption");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  pause(page);
  const json plain = canvas_sum(page);
  const json captioned = redrawn(page, choice("caption", "the wind rises"));
  EXPECT_EQ(page.eval("saltation.status.caption"), "the wind rises");
  EXPECT_NE(captioned, plain);
}

TEST(BrowserControls, RecordWritesAMovieAndSnapshotDownloadsTheFrameShown) {
  ServeProcess p("controls-keep", {}, "480x144");
  ASSERT_TRUE(p.started()) << p.log();
  cdp::Chromium browser("keep");
  NEED_CHROMIUM(browser);
  cdp::Page page;
  open_page(page, browser, p);
  // Record: the button starts and stops a movie in the output folder.
  click(page, "record");
  ASSERT_TRUE(
      page.wait_for("saltation.status.recording && saltation.status.frames_recorded > 3", 30));
  EXPECT_EQ(page.eval("document.getElementById('record').textContent"), "Stop recording");
  click(page, "record");
  ASSERT_TRUE(page.wait_for("!saltation.status.recording", 20));
  EXPECT_TRUE(fs::exists(p.out() / "recording_1" / "frames" / "manifest.json"));
  EXPECT_TRUE(fs::exists(p.out() / "recording_1" / "frames" / "frame_000000.png"));
  // Snapshot: the browser downloads the frame it shows; the session keeps its own copy.
  const fs::path downloads = p.out().string() + "-downloads";
  fs::create_directories(downloads);
  ASSERT_TRUE(page.call("Page.setDownloadBehavior",
                        {{"behavior", "allow"}, {"downloadPath", downloads.string()}}))
      << page.last_error();
  pause(page);
  const json shown = canvas_sum(page);
  click(page, "snapshot");
  ASSERT_TRUE(page.wait_for("saltation.answers.some(a => a.snapshot)", 20));
  const std::string kept =
      page.eval("saltation.answers.find(a => a.snapshot).snapshot").get<std::string>();
  EXPECT_TRUE(fs::exists(kept)) << kept;
  fs::path file;
  for (int i = 0; i < 100 && file.empty(); ++i) {
    for (const auto& e : fs::directory_iterator(downloads))
      if (e.path().extension() == ".png") file = e.path();
    if (file.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_FALSE(file.empty()) << "no download in " << downloads;
  EXPECT_EQ(file.filename().string().rfind("saltation-t", 0), 0u) << file;
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // written out
  const saltation::render::Image got = saltation::render::read_png(file.string());
  EXPECT_EQ(got.width, 480);
  EXPECT_EQ(got.height, 144);
  // The file holds the pixels the canvas shows.
  std::uint32_t h = 0;
  for (std::uint8_t v : got.rgba) h = h * 31 + v;
  EXPECT_EQ(json(h), shown);
  fs::remove_all(downloads);
}

}  // namespace
