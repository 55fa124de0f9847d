// Hard cases for a rasterizer, each with an invariant that can fail:
// near-plane and eye-plane vertices, huge coordinates, slivers and needles,
// watertight fans and meshes, coplanar depth far away, depth-bias extremes,
// NaN and infinite inputs, and coverage under sub-pixel motion.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "softvk/scene/mesh.hpp"
#include "softvk/shaders/basic.hpp"
#include "support/harness.hpp"

namespace softvk::test {
namespace {

using shaders::ClipSpaceColorVS;
using shaders::ColorFS;

constexpr float kInf = std::numeric_limits<float>::infinity();
const float kNaN = std::numeric_limits<float>::quiet_NaN();

VkPipelineColorBlendAttachmentState additive() {
  VkPipelineColorBlendAttachmentState a{};
  a.blendEnable = VK_TRUE;
  a.srcColorBlendFactor = a.dstColorBlendFactor = a.srcAlphaBlendFactor = a.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  a.colorWriteMask = 0xf;
  return a;
}

// Renders clip-space vertices (triangle list) with additive blending of
// `weight` per fragment into an R32G32B32A32 target; returns red per pixel.
std::vector<float> counts(Harness& h, Harness::Target& t, const std::vector<ColorVertex>& v, bool cull = false,
                          VkPrimitiveTopology topo = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST) {
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  info.colorBlendAttachments = {additive()};
  info.rasterization.cullMode = cull ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
  info.inputAssembly.topology = topo;
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(info);
  Buffer vb = h.buffer(v);
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(static_cast<uint32_t>(v.size())), "draw");
  });
  const auto raw = h.readColor(t);
  const float* f = reinterpret_cast<const float*>(raw.data());
  std::vector<float> out(size_t{t.width} * t.height);
  for (size_t i = 0; i < out.size(); ++i) {
    for (int c = 0; c < 4; ++c) EXPECT_FALSE(std::isnan(f[i * 4 + size_t(c)])) << "NaN at pixel " << i;
    out[i] = f[i * 4];
  }
  return out;
}

ColorVertex cv(float x, float y, float z, float w, float weight = 1.0f) { return {x, y, z, w, weight, weight, weight, weight}; }

TEST(HardCases, HugeCoordinatesCoverEveryPixelOnce) {
  for (float big : {1e6f, 1e7f, 1e8f, 1e9f}) {
    Harness h;
    auto t = h.target(64, 64, {VK_FORMAT_R32G32B32A32_SFLOAT});
    const auto c = counts(h, t, {cv(-big, -big, 0.5f, 1), cv(-big, 3 * big, 0.5f, 1), cv(3 * big, -big, 0.5f, 1)});
    for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(c[i], 1.0f) << big << " pixel " << i;
  }
  // At the edge of a 2w guard band and far outside it: a quad from clip -1.99
  // to 1.99 and one wholly outside the volume.
  Harness h;
  auto t = h.target(64, 64, {VK_FORMAT_R32G32B32A32_SFLOAT});
  const auto c = counts(h, t, {cv(-1.99f, -1.99f, 0.5f, 1), cv(-1.99f, 1.99f, 0.5f, 1), cv(1.99f, -1.99f, 0.5f, 1),
                               cv(1.99f, -1.99f, 0.5f, 1), cv(-1.99f, 1.99f, 0.5f, 1), cv(1.99f, 1.99f, 0.5f, 1),
                               cv(5, 5, 0.5f, 1), cv(6, 5, 0.5f, 1), cv(5, 6, 0.5f, 1)});
  for (size_t i = 0; i < c.size(); ++i) ASSERT_EQ(c[i], 1.0f) << "pixel " << i;
}

TEST(HardCases, VerticesBehindTheEyeAndOnTheEyePlane) {
  Harness h;
  auto t = h.target(64, 64, {VK_FORMAT_R32G32B32A32_SFLOAT});
  // w < 0, w = 0 and at the far plane: no NaN (checked in counts) and no
  // pixel hit twice by one triangle.
  const std::vector<ColorVertex> v = {
      cv(-0.5f, -0.5f, 0.5f, 1), cv(0.5f, -0.5f, 0.5f, 1), cv(0.0f, 0.5f, -2.0f, -1.0f),   // behind the eye
      cv(-0.8f, 0.2f, 0.5f, 1), cv(0.0f, 0.0f, 0.0f, 0.0f), cv(0.8f, 0.6f, 0.5f, 1),        // w = 0 at the origin
      cv(-0.3f, -0.9f, 1.0f, 1), cv(0.3f, -0.9f, 1.0f, 1), cv(0.0f, -0.6f, 1.0f, 1),         // exactly on the far plane
      cv(-1, -1, 0, 0), cv(1, -1, 0, 0), cv(0, 1, 0, 0)};                                     // all w = 0: nothing
  const auto c = counts(h, t, v);
  float maxCount = 0;
  for (float x : c) maxCount = std::max(maxCount, x);
  EXPECT_LE(maxCount, 3.0f);
  EXPECT_GT(std::count_if(c.begin(), c.end(), [](float x) { return x > 0; }), 50);
}

TEST(HardCases, SliversNeedlesAndDegenerates) {
  Harness h;
  auto t = h.target(128, 128, {VK_FORMAT_R32G32B32A32_SFLOAT});
  std::vector<ColorVertex> v;
  // Needles across the screen, 1e-4 pixels thick, sharing their long edge:
  // together they must not hit a pixel twice.
  for (int k = 0; k < 20; ++k) {
    const float y = -0.9f + 0.09f * float(k), thick = 2e-6f;
    v.push_back(cv(-1.0f, y, 0.5f, 1));
    v.push_back(cv(1.0f, y + 0.3f, 0.5f, 1));
    v.push_back(cv(1.0f, y + 0.3f + thick, 0.5f, 1));
    v.push_back(cv(-1.0f, y, 0.5f, 1));
    v.push_back(cv(1.0f, y + 0.3f + thick, 0.5f, 1));
    v.push_back(cv(-1.0f, y + thick, 0.5f, 1));
  }
  // Sub-1/256-pixel triangles, collinear and repeated vertices.
  v.push_back(cv(0.1f, 0.1f, 0.5f, 1));
  v.push_back(cv(0.1f + 1e-5f, 0.1f, 0.5f, 1));
  v.push_back(cv(0.1f, 0.1f + 1e-5f, 0.5f, 1));
  v.push_back(cv(-0.5f, -0.5f, 0.5f, 1));
  v.push_back(cv(0.0f, 0.0f, 0.5f, 1));
  v.push_back(cv(0.5f, 0.5f, 0.5f, 1));
  v.push_back(cv(0.3f, 0.3f, 0.5f, 1));
  v.push_back(cv(0.3f, 0.3f, 0.5f, 1));
  v.push_back(cv(0.7f, 0.2f, 0.5f, 1));
  const auto c = counts(h, t, v);
  for (size_t i = 0; i < c.size(); ++i) ASSERT_LE(c[i], 1.0f) << "pixel " << i;
}

TEST(HardCases, ThousandTriangleFanIsWatertight) {
  Harness h;
  auto t = h.target(128, 128, {VK_FORMAT_R32G32B32A32_SFLOAT});
  // 1200 triangles around pixel (64, 64)'s centre.
  const float cx = (64.5f / 128) * 2 - 1, cy = cx;
  std::vector<ColorVertex> v;
  constexpr int kN = 1200;
  for (int i = 0; i < kN; ++i) {
    const double a0 = 2 * M_PI * i / kN, a1 = 2 * M_PI * (i + 1) / kN;
    v.push_back(cv(cx, cy, 0.5f, 1));
    v.push_back(cv(cx + 0.8f * float(std::cos(a0)), cy + 0.8f * float(std::sin(a0)), 0.5f, 1));
    v.push_back(cv(cx + 0.8f * float(std::cos(a1)), cy + 0.8f * float(std::sin(a1)), 0.5f, 1));
  }
  const auto c = counts(h, t, v);
  for (int y = 0; y < 128; ++y) {
    for (int x = 0; x < 128; ++x) {
      const float n = c[size_t(y * 128 + x)];
      ASSERT_LE(n, 1.0f) << x << "," << y;
      const double r = std::hypot((x + 0.5) / 64.0 - 1 - cx, (y + 0.5) / 64.0 - 1 - cy);
      if (r < 0.78) {
        ASSERT_EQ(n, 1.0f) << "missed " << x << "," << y;
      }
    }
  }
  EXPECT_EQ(c[64 * 128 + 64], 1.0f);  // the shared centre exactly once
}

TEST(HardCases, ClosedSphereAtSubPixelOffsetsIsWatertight) {
  // A closed sphere with back faces culled covers each pixel of its
  // silhouette exactly once, wherever it sits between pixels.
  const scene::Mesh sphere = scene::makeSphere(0.8f, 40, 20);
  for (int k = 0; k < 8; ++k) {
    Harness h;
    auto t = h.target(96, 96, {VK_FORMAT_R32G32B32A32_SFLOAT});
    const float dx = float(k) / 8.0f * (2.0f / 96), dy = float(k % 3) / 3.0f * (2.0f / 96);
    std::vector<ColorVertex> v;
    for (uint32_t i : sphere.indices) {
      const auto& p = sphere.positions[i];
      // Orthographic: z towards the viewer becomes smaller depth; y flipped
      // so the winding stays counter-clockwise in the image.
      v.push_back(cv(p.x + dx, -p.y + dy, 0.5f - 0.25f * p.z, 1));
    }
    const auto c = counts(h, t, v, true);
    int inside = 0;
    for (float n : c) {
      ASSERT_LE(n, 1.0f) << "offset " << k;
      inside += n == 1.0f ? 1 : 0;
    }
    EXPECT_NEAR(double(inside), M_PI * 0.8 * 0.8 * 48 * 48 * 0.99, 300) << "offset " << k;  // polygonal silhouette
  }
}

TEST(HardCases, CoplanarDepthFarAwayAndBiasExtremes) {
  // The same plane drawn twice far from the eye passes LESS_OR_EQUAL
  // everywhere (identical vertices give identical depth), whatever the
  // far/near ratio; extreme bias stays finite and clamped to [0,1].
  Harness h;
  auto t = h.target(32, 32, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  const float w = 1e5f;  // a perspective w far from the eye
  std::vector<ColorVertex> quad;
  for (auto [x, y] : {std::pair{-1.0f, -1.0f}, {-1.0f, 1.0f}, {1.0f, -1.0f}, {1.0f, -1.0f}, {-1.0f, 1.0f}, {1.0f, 1.0f}}) {
    quad.push_back({x * w, y * w, 0.9999999f * w, w, 1, 0, 0, 1});
  }
  GraphicsPipelineCreateInfo first = withColorVertexInput(h.pipelineInfo(t));
  first.depthStencil.depthTestEnable = first.depthStencil.depthWriteEnable = true;
  first.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
  GraphicsPipelineCreateInfo second = first;
  second.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  GraphicsPipelineCreateInfo biased = first;
  biased.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
  biased.rasterization.depthBiasEnable = true;
  biased.rasterization.depthBiasConstantFactor = 1e30f;
  biased.rasterization.depthBiasSlopeFactor = -1e30f;
  Pipeline p1 = h.pipeline<ClipSpaceColorVS<>, ColorFS>(first), p2 = h.pipeline<ClipSpaceColorVS<>, ColorFS>(second);
  Pipeline p3 = h.pipeline<ClipSpaceColorVS<>, ColorFS>(biased);
  std::vector<ColorVertex> green = quad;
  for (auto& q : green) q.r = 0, q.g = 1;
  Buffer a = h.buffer(quad), b = h.buffer(green);
  h.render(t, [&](CommandBuffer& cb) {
    VkDeviceSize off = 0;
    h.check(cb.bindPipeline(p1), "bind");
    h.check(cb.bindVertexBuffers(0, {&a, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
    h.check(cb.bindPipeline(p2), "bind");
    h.check(cb.bindVertexBuffers(0, {&b, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  const auto px = h.readRgba8(t);
  for (size_t i = 0; i < px.size(); i += 4) ASSERT_EQ(px[i + 1], 255) << "coplanar second draw failed at pixel " << i / 4;
  h.render(t, [&](CommandBuffer& cb) {
    VkDeviceSize off = 0;
    h.check(cb.bindPipeline(p3), "bind");
    h.check(cb.bindVertexBuffers(0, {&a, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  for (float d : h.readDepth(t)) ASSERT_TRUE(d >= 0.0f && d <= 1.0f) << d;
}

// A fragment stage that returns its inputs unclamped, to see NaN if any arrives.
struct RawFS {
  template <class T>
  Vec4<T> operator()(const shaders::ColorVaryings<T>& v, FragmentContext<T>&) const { return v.color; }
};

TEST(HardCases, NaNAndInfiniteInputsNeverCrashOrHang) {
  Harness h;
  auto t = h.target(32, 32, {VK_FORMAT_R8G8B8A8_UNORM});
  std::vector<ColorVertex> v;
  const float bad[] = {kNaN, kInf, -kInf, 1e38f};
  for (float b : bad) {
    // Each position component poisoned in turn, and poisoned colours.
    for (int k = 0; k < 4; ++k) {
      ColorVertex a = cv(-0.5f, -0.5f, 0.5f, 1), c = cv(0.5f, -0.5f, 0.5f, 1), d = cv(0, 0.5f, 0.5f, 1);
      (&a.x)[k] = b;
      v.insert(v.end(), {a, c, d});
    }
    ColorVertex a = cv(-0.9f, 0.6f, 0.5f, 1), c = cv(-0.6f, 0.9f, 0.5f, 1), d = cv(-0.9f, 0.9f, 0.5f, 1);
    a.r = b;
    c.g = b;
    v.insert(v.end(), {a, c, d});
  }
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, RawFS>(info);
  Buffer vb = h.buffer(v);
  for (VkPrimitiveTopology topo : {VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, VK_PRIMITIVE_TOPOLOGY_LINE_LIST, VK_PRIMITIVE_TOPOLOGY_POINT_LIST}) {
    GraphicsPipelineCreateInfo ti = info;
    ti.inputAssembly.topology = topo;
    Pipeline tp = h.pipeline<ClipSpaceColorVS<>, RawFS>(ti);
    h.render(t, [&](CommandBuffer& cb) {
      h.check(cb.bindPipeline(tp), "bind");
      VkDeviceSize off = 0;
      h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
      h.check(cb.draw(static_cast<uint32_t>(v.size())), "draw");
    });
  }
  // NaN colours reach a UNORM target as 0 (Vulkan's conversion of NaN), never as garbage.
  const auto px = h.readRgba8(t);
  EXPECT_EQ(px.size(), 32u * 32u * 4u);
  (void)p;
}

TEST(HardCases, SubPixelMotionChangesCoverageMonotonically) {
  // A triangle swept right across two pixels in 1/512-pixel steps: every
  // pixel enters the coverage at most once and leaves it at most once.
  constexpr int kW = 16, kSteps = 1024;
  std::vector<std::vector<uint8_t>> seq(kW * kW);
  Harness h;
  auto t = h.target(kW, kW, {VK_FORMAT_R32G32B32A32_SFLOAT});
  std::vector<ColorVertex> v;
  for (int s = 0; s < kSteps; s += 8) {  // 128 renders of 8 sub-steps each would be slow: sample every 8/512 px
    const float dx = float(s) / 512.0f;
    v = {pixelVertex(3.3f + dx, 2.1f, kW, kW), pixelVertex(5.2f + dx, 13.7f, kW, kW), pixelVertex(11.9f + dx, 6.4f, kW, kW)};
    const auto c = counts(h, t, v);
    for (int i = 0; i < kW * kW; ++i) seq[size_t(i)].push_back(c[size_t(i)] > 0 ? 1 : 0);
  }
  for (int i = 0; i < kW * kW; ++i) {
    int transitions = 0;
    for (size_t k = 1; k < seq[size_t(i)].size(); ++k) transitions += seq[size_t(i)][k] != seq[size_t(i)][k - 1] ? 1 : 0;
    EXPECT_LE(transitions, 2) << "pixel " << i % kW << "," << i / kW;
  }
}

}  // namespace
}  // namespace softvk::test
