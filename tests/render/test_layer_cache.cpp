// The header layer is drawn again exactly when what it is drawn from changes, and a header
// taken from the cache is the header drawn afresh.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "render/gl_context.h"
#include "render/layer_cache.h"
#include "render/renderer.h"
#include "render_test_support.h"

namespace saltation::render {
namespace {

std::span<const std::byte> bytes(const std::vector<int>& v) {
  return std::as_bytes(std::span(v));
}

TEST(LayerCache, StaleOnlyWhenWhatItIsDrawnFromChanges) {
  std::vector<std::uint8_t> target(64 * 32 * 4);
  const auto context = make_gl_context(64, 32, target.data());
  LayerCache layer(64, 32);
  const std::vector<int> a = {1, 2, 3}, b = {4, 5}, c = {1, 2, 3, 4};
  EXPECT_TRUE(layer.stale({bytes(a), bytes(b)}));  // nothing drawn yet
  EXPECT_FALSE(layer.stale({bytes(a), bytes(b)}));
  EXPECT_TRUE(layer.stale({bytes(c), bytes(b)}));  // one part longer
  EXPECT_TRUE(layer.stale({bytes(a), bytes(b)}));  // and back
  EXPECT_TRUE(layer.stale({bytes(a)}));            // a part gone
}

// Frames 0..3 of one run, the caption changing at frame 2, against frame 3 drawn by a renderer
// that saw no frame before: the headers must be the same pixels, the caption the new one.
TEST(LayerCache, HeaderFromTheCacheIsTheHeaderDrawnAfresh) {
  RenderSection render = testing::small_section({"wind", "h0"});
  render.title = "cached header";
  render.color_min = 0, render.color_max = 2;  // the same range for a renderer started late
  auto frame = [](int n) {
    Snapshot s = testing::small_scene(n);
    s.caption = n < 2 ? "first caption" : "second caption";
    return s;
  };
  Renderer running(render);
  for (int n = 0; n < 3; ++n) running.draw(frame(n));
  const std::vector<std::uint8_t> cached = running.draw(frame(3));
  const int header_rows = static_cast<int>(running.layout().plot_top);
  ASSERT_GT(header_rows, 0);

  Renderer fresh(render);
  const std::vector<std::uint8_t> afresh = fresh.draw(frame(3));
  ASSERT_EQ(fresh.layout().plot_top, header_rows);
  const std::size_t header_bytes = static_cast<std::size_t>(header_rows) * render.width * 4;
  EXPECT_TRUE(std::equal(cached.begin(), cached.begin() + header_bytes, afresh.begin()))
      << "a header kept from before the caption changed, or a status line left out";
}

}  // namespace
}  // namespace saltation::render
