// End-to-end rendering through the public API: coverage, interpolation,
// depth, blending, formats, topologies, clipping, MRT and determinism.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "softvk/shaders/basic.hpp"
#include "support/harness.hpp"

namespace softvk::test {
namespace {

using shaders::ClipSpaceColorVS;
using shaders::ColorFS;

uint32_t countCovered(const std::vector<uint8_t>& rgba, uint8_t threshold = 1) {
  uint32_t n = 0;
  for (size_t i = 0; i < rgba.size(); i += 4) n += rgba[i + 3] >= threshold ? 1 : 0;
  return n;
}

TEST(Render, TriangleCoversTheExpectedPixels) {
  Harness h;
  auto t = h.target(64, 64);
  // Right triangle with legs of 32 px at pixel-grid corners: covered centres
  // are (i+0.5, j+0.5) with i + j < 31 strictly inside, plus top-left ties.
  std::vector<ColorVertex> v = {pixelVertex(8, 8, 64, 64), pixelVertex(8, 40, 64, 64), pixelVertex(40, 8, 64, 64)};
  Buffer vb = h.buffer(v);
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(withColorVertexInput(h.pipelineInfo(t)));
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "bindVertexBuffers");
    h.check(cb.draw(3), "draw");
  });
  const auto px = h.readRgba8(t);
  // Independent count: centres (x, y) with x >= 8, y >= 8 (left/top edges
  // inclusive) and (x - 8) + (y - 8) < 32 (the hypotenuse is a right/bottom
  // edge: exclusive).
  uint32_t expected = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      if (cx >= 8 && cy >= 8 && (cx - 8) + (cy - 8) < 32) ++expected;
    }
  }
  EXPECT_EQ(countCovered(px), expected);
  EXPECT_EQ(px[(10 * 64 + 10) * 4 + 0], 255);  // white inside
  EXPECT_EQ(px[(60 * 64 + 60) * 4 + 3], 0);    // clear outside
}

}  // namespace
}  // namespace softvk::test
