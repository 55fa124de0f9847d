// End-to-end rendering through the public API: coverage, interpolation,
// depth, blending, formats, stencil, topologies, clipping, MRT, resources,
// robustness and determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <functional>
#include <random>
#include <set>

#include "softvk/conformance/blend_reference.hpp"
#include "softvk/pipeline/format.hpp"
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

const uint8_t* pixel(const std::vector<uint8_t>& rgba, uint32_t w, uint32_t x, uint32_t y) {
  return &rgba[(size_t{y} * w + x) * 4];
}

// The basic colour shaders with depth test LESS and depth writes, into `t`.
Pipeline depthTestedColorPipeline(Harness& h, Harness::Target& t) {
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  info.depthStencil.depthTestEnable = true;
  info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
  return h.pipeline<ClipSpaceColorVS<>, ColorFS>(info);
}

// Draws `v` as `topology` with the basic colour shaders (or VS and FS) into `t`.
template <class VS = ClipSpaceColorVS<>, class FS = ColorFS>
void drawColored(Harness& h, Harness::Target& t, const std::vector<ColorVertex>& v,
                 GraphicsPipelineCreateInfo info, const Harness::Clear& clear = {}) {
  info = withColorVertexInput(info);
  Buffer vb = h.buffer(v);
  Pipeline p = h.pipeline<VS, FS>(info);
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bindPipeline");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "bindVertexBuffers");
    h.check(cb.draw(static_cast<uint32_t>(v.size())), "draw");
  }, clear);
}

VkPipelineColorBlendAttachmentState additive() {
  VkPipelineColorBlendAttachmentState a{};
  a.blendEnable = VK_TRUE;
  a.srcColorBlendFactor = a.dstColorBlendFactor = a.srcAlphaBlendFactor = a.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  a.colorBlendOp = a.alphaBlendOp = VK_BLEND_OP_ADD;
  a.colorWriteMask = 0xf;
  return a;
}

TEST(Render, TriangleCoversTheExpectedPixels) {
  Harness h;
  auto t = h.target(64, 64);
  drawColored(h, t, {pixelVertex(8, 8, 64, 64), pixelVertex(8, 40, 64, 64), pixelVertex(40, 8, 64, 64)}, h.pipelineInfo(t));
  const auto px = h.readRgba8(t);
  // Centres with x >= 8, y >= 8 (left/top edges inclusive) and (x-8)+(y-8) < 32
  // (the hypotenuse is a right/bottom edge: exclusive).
  uint32_t expected = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const double cx = x + 0.5, cy = y + 0.5;
      if (cx >= 8 && cy >= 8 && (cx - 8) + (cy - 8) < 32) ++expected;
    }
  }
  EXPECT_EQ(countCovered(px), expected);
  EXPECT_EQ(pixel(px, 64, 10, 10)[0], 255);
  EXPECT_EQ(pixel(px, 64, 60, 60)[3], 0);
}

TEST(Render, FanThroughTheWholePipelineHitsEachPixelOnce) {
  // Additive blending of 1/255 per fragment counts how often each pixel is hit.
  Harness h;
  auto t = h.target(64, 64);
  std::vector<ColorVertex> v;
  const float step = 1.0f / 255.0f;
  constexpr int kN = 37;
  for (int i = 0; i < kN; ++i) {
    const double a0 = 2 * M_PI * i / kN, a1 = 2 * M_PI * (i + 1) / kN;
    v.push_back(pixelVertex(31.5f, 30.5f, 64, 64, 0.5f, {step, step, step, step}));
    v.push_back(pixelVertex(31.5f + 25 * float(std::cos(a0)), 30.5f + 25 * float(std::sin(a0)), 64, 64, 0.5f, {step, step, step, step}));
    v.push_back(pixelVertex(31.5f + 25 * float(std::cos(a1)), 30.5f + 25 * float(std::sin(a1)), 64, 64, 0.5f, {step, step, step, step}));
  }
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.colorBlendAttachments = {additive()};
  drawColored(h, t, v, info);
  const auto px = h.readRgba8(t);
  uint32_t once = 0;
  for (size_t i = 0; i < px.size(); i += 4) {
    EXPECT_LE(px[i], 1) << "pixel " << i / 4 << " hit " << int(px[i]) << " times";
    once += px[i] == 1 ? 1 : 0;
  }
  EXPECT_GT(once, 1800u);  // ≈ π·25² minus the polygon's chord losses
}

// Varyings with one float of each interpolation.
template <class T>
struct MixedVaryings {
  T smooth, linear, flat;
  static constexpr std::array<Interpolation, 3> interpolation = {Interpolation::Smooth, Interpolation::NoPerspective,
                                                                 Interpolation::Flat};
};
struct MixedVS {
  template <class T> using Varyings = MixedVaryings<T>;
  template <class T>
  VertexOutput<T, MixedVaryings<T>> operator()(const VertexInput<T>& in, const ShaderResources&) const {
    VertexOutput<T, MixedVaryings<T>> o;
    o.position = in.attribute(0);
    const T a = in.attribute(1).x;
    o.varyings = {a, a, a};
    return o;
  }
};
struct MixedFS {
  template <class T>
  Vec4<T> operator()(const MixedVaryings<T>& v, FragmentContext<T>& ctx) const {
    return {v.smooth, v.linear, v.flat, ctx.fragCoord().w};
  }
};

TEST(Render, InterpolationMatchesTheSpecFormulas) {
  Harness h;
  auto t = h.target(64, 64, {VK_FORMAT_R32G32B32A32_SFLOAT});
  // A triangle with different w per vertex and attribute values 0, 1, 2.
  const float w[3] = {1.0f, 2.5f, 4.0f};
  const float px[3] = {4.0f, 60.0f, 10.0f}, py[3] = {6.0f, 20.0f, 58.0f};
  std::vector<ColorVertex> v;
  for (int i = 0; i < 3; ++i) {
    ColorVertex c = pixelVertex(px[i], py[i], 64, 64, 0.5f, {float(i), 0, 0, 1}, w[i]);
    v.push_back(c);
  }
  drawColored<MixedVS, MixedFS>(h, t, v, h.pipelineInfo(t));
  const auto raw = h.readColor(t);
  const float* f = reinterpret_cast<const float*>(raw.data());
  int checked = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const float* c = f + (y * 64 + x) * 4;
      if (c[3] == 0.0f) continue;  // not covered
      // Screen-space barycentrics at the pixel centre, in double.
      const double X = x + 0.5, Y = y + 0.5;
      auto area = [](double ax, double ay, double bx, double by, double cx, double cy) {
        return (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
      };
      const double A = area(px[0], py[0], px[1], py[1], px[2], py[2]);
      const double b0 = area(X, Y, px[1], py[1], px[2], py[2]) / A;
      const double b1 = area(px[0], py[0], X, Y, px[2], py[2]) / A;
      const double b2 = 1 - b0 - b1;
      const double linear = b1 * 1 + b2 * 2;
      const double persp = (b1 * 1 / w[1] + b2 * 2 / w[2]) / (b0 / w[0] + b1 / w[1] + b2 / w[2]);
      const double invW = b0 / w[0] + b1 / w[1] + b2 / w[2];
      EXPECT_NEAR(c[0], persp, 2e-5) << x << "," << y;
      EXPECT_NEAR(c[1], linear, 2e-5) << x << "," << y;
      EXPECT_EQ(c[2], 0.0f);  // flat: the provoking (first) vertex
      EXPECT_NEAR(c[3], invW, 1e-6);
      ++checked;
    }
  }
  EXPECT_GT(checked, 1000);
}

// A flat varying is the provoking vertex's value bit for bit, -0 included
// (evaluating its plane, 0·x + a0, would give +0).
TEST(Render, FlatVaryingsKeepTheProvokingValueBitForBit) {
  Harness h;
  auto t = h.target(64, 64, {VK_FORMAT_R32G32B32A32_SFLOAT});
  const float values[2] = {-0.0f, 0.1f};
  for (const float value : values) {
    std::vector<ColorVertex> v = {pixelVertex(4, 6, 64, 64, 0.5f, {value, 0, 0, 1}, 1.0f),
                                  pixelVertex(60, 20, 64, 64, 0.5f, {5.0f, 0, 0, 1}, 2.0f),
                                  pixelVertex(10, 58, 64, 64, 0.5f, {-7.0f, 0, 0, 1}, 3.0f)};
    drawColored<MixedVS, MixedFS>(h, t, v, h.pipelineInfo(t));
    const auto raw = h.readColor(t);
    const float* f = reinterpret_cast<const float*>(raw.data());
    int checked = 0;
    for (int i = 0; i < 64 * 64; ++i) {
      if (f[i * 4 + 3] == 0.0f) continue;  // not covered
      EXPECT_EQ(std::bit_cast<uint32_t>(f[i * 4 + 2]), std::bit_cast<uint32_t>(value)) << "pixel " << i;
      ++checked;
    }
    EXPECT_GT(checked, 1000);
  }
}

struct DepthCase {
  VkFormat format;
  VkCompareOp op;
};

class DepthCompareTest : public ::testing::TestWithParam<DepthCase> {};

TEST_P(DepthCompareTest, QuadAgainstClearedDepth) {
  // Depth cleared to 0.5; three quads at z = 0.25, 0.5 and 0.75 in separate
  // columns; which columns pass tells the compare op, and the depth buffer
  // holds the fragment depth exactly where depth writes happened.
  const auto [format, op] = GetParam();
  Harness h;
  auto t = h.target(48, 16, {VK_FORMAT_R8G8B8A8_UNORM}, format);
  std::vector<ColorVertex> v;
  const float zs[3] = {0.25f, 0.5f, 0.75f};
  for (int q = 0; q < 3; ++q) {
    const float x0 = 16.0f * float(q), x1 = x0 + 16.0f;
    const std::array<float, 4> c{1, 1, 1, 1};
    for (auto [x, y] : {std::pair{x0, 0.0f}, {x0, 16.0f}, {x1, 0.0f}, {x1, 0.0f}, {x0, 16.0f}, {x1, 16.0f}}) {
      v.push_back(pixelVertex(x, y, 48, 16, zs[q], c));
    }
  }
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.depthStencil.depthTestEnable = true;
  info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = op;
  Harness::Clear clear;
  clear.depth = 0.5f;
  drawColored(h, t, v, info, clear);
  const auto px = h.readRgba8(t);
  const auto depth = h.readDepth(t);
  for (int q = 0; q < 3; ++q) {
    const float z = quantizeDepth(format, zs[q]), stored = quantizeDepth(format, 0.5f);
    const bool pass = compare(op, z, stored);
    const uint32_t x = 16u * uint32_t(q) + 8u;
    EXPECT_EQ(pixel(px, 48, x, 8)[0], pass ? 255 : 0) << "column " << q;
    EXPECT_FLOAT_EQ(depth[8 * 48 + x], pass ? z : stored) << "column " << q;
  }
}

std::vector<DepthCase> depthCases() {
  std::vector<DepthCase> cases;
  for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM, VK_FORMAT_D24_UNORM_S8_UINT}) {
    for (int op = VK_COMPARE_OP_NEVER; op <= VK_COMPARE_OP_ALWAYS; ++op) cases.push_back({f, VkCompareOp(op)});
  }
  return cases;
}
INSTANTIATE_TEST_SUITE_P(AllFormatsAndOps, DepthCompareTest, ::testing::ValuesIn(depthCases()),
                         [](const ::testing::TestParamInfo<DepthCase>& p) {
                           return std::string(formatName(p.param.format)) + "_op" + std::to_string(p.param.op);
                         });

TEST(Render, BlendingThroughThePipelineMatchesTheDoubleReference) {
  // A full-screen quad of one colour over a background of another, for a set
  // of factor/op combinations; UNORM8 results within rounding of the exact value.
  const VkBlendFactor factors[] = {VK_BLEND_FACTOR_SRC_ALPHA, VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA, VK_BLEND_FACTOR_DST_COLOR,
                                   VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA, VK_BLEND_FACTOR_CONSTANT_COLOR,
                                   VK_BLEND_FACTOR_SRC_ALPHA_SATURATE, VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_ZERO};
  const VkBlendOp ops[] = {VK_BLEND_OP_ADD, VK_BLEND_OP_SUBTRACT, VK_BLEND_OP_REVERSE_SUBTRACT, VK_BLEND_OP_MIN, VK_BLEND_OP_MAX};
  const std::array<float, 4> src{0.8f, 0.35f, 0.1f, 0.6f}, dst{0.2f, 0.5f, 0.9f, 0.3f}, k{0.25f, 0.5f, 0.75f, 0.4f};
  Harness h;
  auto t = h.target(4, 4);
  int combos = 0;
  for (VkBlendFactor sf : factors) {
    for (VkBlendFactor df : factors) {
      for (VkBlendOp op : ops) {
        GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
        VkPipelineColorBlendAttachmentState a{};
        a.blendEnable = VK_TRUE;
        a.srcColorBlendFactor = a.srcAlphaBlendFactor = sf;
        a.dstColorBlendFactor = a.dstAlphaBlendFactor = df;
        a.colorBlendOp = a.alphaBlendOp = op;
        a.colorWriteMask = 0xf;
        info.colorBlendAttachments = {a};
        info.blendConstants = k;
        std::vector<ColorVertex> v;
        for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 4.0f}, {4.0f, 0.0f}, {4.0f, 0.0f}, {0.0f, 4.0f}, {4.0f, 4.0f}}) {
          v.push_back(pixelVertex(x, y, 4, 4, 0.5f, src));
        }
        Harness::Clear clear;
        clear.color = dst;
        drawColored(h, t, v, info, clear);
        const auto px = h.readRgba8(t);
        // The destination as stored (quantized), the source as the shader wrote it.
        reference::Color d;
        for (int c = 0; c < 4; ++c) d[c] = std::nearbyint(dst[c] * 255.0) / 255.0;
        const reference::Color want = reference::blend(sf, df, op, sf, df, op, {src[0], src[1], src[2], src[3]}, d,
                                                       {k[0], k[1], k[2], k[3]});
        for (int c = 0; c < 4; ++c) {
          const double exact = std::clamp(want[c], 0.0, 1.0) * 255.0;
          EXPECT_LE(std::fabs(pixel(px, 4, 1, 1)[c] - exact), 0.5 + 1e-3)
              << "factors " << sf << "/" << df << " op " << op << " channel " << c;
        }
        ++combos;
      }
    }
  }
  EXPECT_EQ(combos, 8 * 8 * 5);
}

TEST(Render, EveryColorFormatStoresTheShaderOutput) {
  for (VkFormat f : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB,
                     VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32_SFLOAT}) {
    Harness h;
    auto t = h.target(8, 8, {f});
    const std::array<float, 4> color{0.2f, 0.4f, 0.6f, 0.8f};
    std::vector<ColorVertex> v;
    for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 0.0f}, {8.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 8.0f}}) {
      v.push_back(pixelVertex(x, y, 8, 8, 0.5f, color));
    }
    drawColored(h, t, v, h.pipelineInfo(t));
    const auto raw = h.readColor(t);
    Vec4<float> expected{0.2f, 0.4f, 0.6f, 0.8f};
    std::array<std::byte, 16> texel{};
    storeColor(f, texel.data(), expected);
    EXPECT_EQ(std::memcmp(raw.data() + (3 * 8 + 3) * formatInfo(f).texelBytes, texel.data(), formatInfo(f).texelBytes), 0)
        << formatName(f);
  }
}

TEST(Render, StencilMasksASecondDraw) {
  Harness h;
  auto t = h.target(16, 16, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D24_UNORM_S8_UINT);
  auto quad = [](float x0, float y0, float x1, float y1, std::array<float, 4> c) {
    std::vector<ColorVertex> v;
    for (auto [x, y] : {std::pair{x0, y0}, {x0, y1}, {x1, y0}, {x1, y0}, {x0, y1}, {x1, y1}}) v.push_back(pixelVertex(x, y, 16, 16, 0.5f, c));
    return v;
  };
  // Pass 1 writes stencil 7 in the left half (colour writes masked off); pass 2
  // draws red everywhere where stencil == 7.
  GraphicsPipelineCreateInfo mark = withColorVertexInput(h.pipelineInfo(t));
  mark.depthStencil.stencilTestEnable = true;
  mark.depthStencil.front = mark.depthStencil.back = {VK_STENCIL_OP_KEEP, VK_STENCIL_OP_REPLACE, VK_STENCIL_OP_KEEP,
                                                      VK_COMPARE_OP_ALWAYS, 0xff, 0xff, 7};
  VkPipelineColorBlendAttachmentState noColor{};
  mark.colorBlendAttachments = {noColor};
  GraphicsPipelineCreateInfo test = withColorVertexInput(h.pipelineInfo(t));
  test.depthStencil.stencilTestEnable = true;
  test.depthStencil.front = test.depthStencil.back = {VK_STENCIL_OP_KEEP, VK_STENCIL_OP_INCREMENT_AND_CLAMP,
                                                      VK_STENCIL_OP_KEEP, VK_COMPARE_OP_EQUAL, 0xff, 0xff, 0};
  test.dynamicStates.push_back(VK_DYNAMIC_STATE_STENCIL_REFERENCE);
  Pipeline pm = h.pipeline<ClipSpaceColorVS<>, ColorFS>(mark), pt = h.pipeline<ClipSpaceColorVS<>, ColorFS>(test);
  Buffer left = h.buffer(quad(0, 0, 8, 16, {0, 1, 0, 1})), all = h.buffer(quad(0, 0, 16, 16, {1, 0, 0, 1}));
  h.render(t, [&](CommandBuffer& cb) {
    VkDeviceSize off = 0;
    h.check(cb.bindPipeline(pm), "bind");
    h.check(cb.bindVertexBuffers(0, {&left, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
    h.check(cb.bindPipeline(pt), "bind");
    h.check(cb.setStencilReference(VK_STENCIL_FACE_FRONT_AND_BACK, 7), "stencil ref");
    h.check(cb.bindVertexBuffers(0, {&all, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  const auto px = h.readRgba8(t);
  const auto stencil = h.readStencil(t);
  for (uint32_t y = 0; y < 16; ++y) {
    for (uint32_t x = 0; x < 16; ++x) {
      EXPECT_EQ(pixel(px, 16, x, y)[0], x < 8 ? 255 : 0) << x << "," << y;
      EXPECT_EQ(pixel(px, 16, x, y)[1], 0);
      EXPECT_EQ(stencil[y * 16 + x], x < 8 ? 8 : 0);  // replaced with 7, then incremented
    }
  }
}

// Load-op clears are applied by the back end tile by tile, before the
// pass's draws: a render area across tile boundaries clears exactly its
// pixels, the draws land on top, and clearing only the depth aspect of a
// combined depth-stencil target keeps the stencil.
TEST(Render, LoadOpClearsCoverTheRenderAreaAcrossTiles) {
  Harness h;
  constexpr uint32_t kW = 150, kH = 100;
  auto t = h.target(kW, kH, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D24_UNORM_S8_UINT);
  Pipeline p = depthTestedColorPipeline(h, t);
  // Pass 1: everything cleared (colour 0.2, depth 0.25, stencil 7), no draws.
  Harness::Clear first;
  first.color = {0.2f, 0.2f, 0.2f, 1.0f};
  first.depth = 0.25f;
  first.stencil = 7;
  h.render(t, [](CommandBuffer&) {}, first);
  // Pass 2: area x 37..126, y 5..94 (crosses the tile edge at 64 both ways);
  // colour 0.6 and depth 0.75 cleared, stencil loaded; a triangle at depth
  // 0.5 drawn over the clear inside the area.
  const VkRect2D area{{37, 5}, {90, 90}};
  const std::vector<ColorVertex> tri{pixelVertex(40, 10, kW, kH, 0.5f, {1, 0, 0, 1}), pixelVertex(40, 90, kW, kH, 0.5f, {1, 0, 0, 1}),
                                     pixelVertex(120, 10, kW, kH, 0.5f, {1, 0, 0, 1})};
  Buffer vb = h.buffer(tri);
  Harness::Clear second;
  second.color = {0.6f, 0.6f, 0.6f, 1.0f};
  second.depth = 0.75f;
  second.stencil = 3;
  second.keepStencil = true;
  second.area = area;
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bindPipeline");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "bindVertexBuffers");
    h.check(cb.draw(3), "draw");
  }, second);
  const auto px = h.readRgba8(t);
  const auto depth = h.readDepth(t);
  const auto stencil = h.readStencil(t);
  const uint8_t dark = static_cast<uint8_t>(std::lround(0.2 * 255)), light = static_cast<uint8_t>(std::lround(0.6 * 255));
  uint32_t drawn = 0;
  for (uint32_t y = 0; y < kH; ++y) {
    for (uint32_t x = 0; x < kW; ++x) {
      const bool inArea = x >= 37 && x < 127 && y >= 5 && y < 95;
      const double cx = x + 0.5, cy = y + 0.5;
      const bool inTriangle = cx >= 40 && cy >= 10 && (cx - 40) / 80 + (cy - 10) / 80 < 1;
      const uint8_t* c = pixel(px, kW, x, y);
      const float d = depth[size_t{y} * kW + x];
      ASSERT_EQ(stencil[size_t{y} * kW + x], 7) << x << "," << y;
      if (!inArea) {
        ASSERT_EQ(c[1], dark) << x << "," << y;
        ASSERT_FLOAT_EQ(d, 0.25f) << x << "," << y;
      } else if (inTriangle) {
        ASSERT_EQ(c[0], 255) << x << "," << y;
        ASSERT_EQ(c[1], 0) << x << "," << y;
        ASSERT_NEAR(d, 0.5f, 1e-6) << x << "," << y;
        ++drawn;
      } else {
        ASSERT_EQ(c[1], light) << x << "," << y;
        ASSERT_NEAR(d, 0.75f, 1e-6) << x << "," << y;
      }
    }
  }
  EXPECT_GT(drawn, 3000u);
}

// A render pass that stores neither depth nor stencil (storeOp DONT_CARE)
// keeps the target in the tiles: the same colour as a pass that stores
// them, the depth image untouched (its former contents, which the spec
// leaves undefined), for a render area that covers only part of some tiles
// (their buffers are loaded first), for LOAD, and across the flush a pass
// with more than the renderer's buffered primitives makes in its middle
// (depth written before it still hides what is drawn after it).
TEST(Render, DepthStoreOpDontCareRendersTheSameColour) {
  constexpr uint32_t kW = 150, kH = 100;
  auto tri = [&](float x0, float y0, float x1, float y1, float x2, float y2, float z, std::array<float, 4> c) {
    return std::vector<ColorVertex>{pixelVertex(x0, y0, kW, kH, z, c), pixelVertex(x1, y1, kW, kH, z, c), pixelVertex(x2, y2, kW, kH, z, c)};
  };
  for (const VkFormat depthFormat : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D24_UNORM_S8_UINT}) {
    for (int scenario = 0; scenario < (depthFormat == VK_FORMAT_D32_SFLOAT ? 3 : 2); ++scenario) {
      SCOPED_TRACE(testing::Message() << "depth format " << depthFormat << " scenario " << scenario);
      std::vector<uint8_t> colour[2];
      std::vector<float> depthAfter[2];
      for (const bool discard : {false, true}) {
        Harness h;
        auto t = h.target(kW, kH, {VK_FORMAT_R8G8B8A8_UNORM}, depthFormat);
        Pipeline p = depthTestedColorPipeline(h, t);
        // The image's depth before the pass: 0.25 everywhere, stored.
        Harness::Clear before;
        before.depth = 0.25f;
        h.render(t, [](CommandBuffer&) {}, before);
        Buffer near = h.buffer(tri(5, 5, 5, 95, 100, 5, 0.1f, {1, 0, 0, 1}));        // in front of 0.25
        Buffer middle = h.buffer(tri(20, 10, 20, 90, 140, 50, 0.5f, {0, 1, 0, 1}));  // behind the loaded 0.25
        Buffer far = h.buffer(tri(0, 0, 0, 200, 300, 0, 0.7f, {0, 0, 1, 1}));        // the whole target
        Buffer tiny = h.buffer(tri(130, 80, 130, 83, 133, 80, 0.6f, {1, 1, 0, 1}));
        Harness::Clear pass;
        pass.discardDepth = discard;
        if (scenario == 0) pass.area = VkRect2D{{37, 5}, {90, 90}};  // tiles partly cleared: the rest loaded
        if (scenario == 1) pass.load = true;                         // every tile loaded
        h.render(t, [&](CommandBuffer& cb) {
          VkDeviceSize off = 0;
          h.check(cb.bindPipeline(p), "bindPipeline");
          for (Buffer* b : {&near, &middle}) {
            h.check(cb.bindVertexBuffers(0, {b, 1}, {&off, 1}), "bindVertexBuffers");
            h.check(cb.draw(3), "draw");
          }
          if (scenario == 2) {  // more primitives than the renderer buffers: a flush inside the pass
            h.check(cb.bindVertexBuffers(0, {&tiny, 1}, {&off, 1}), "bindVertexBuffers");
            h.check(cb.draw(3, 70000), "draw");
          }
          h.check(cb.bindVertexBuffers(0, {&far, 1}, {&off, 1}), "bindVertexBuffers");
          h.check(cb.draw(3), "draw");
        }, pass);
        colour[discard] = h.readRgba8(t);
        depthAfter[discard] = h.readDepth(t);
      }
      ASSERT_EQ(colour[0].size(), colour[1].size());
      EXPECT_TRUE(colour[0] == colour[1]) << "DONT_CARE changed the colour";
      // Red (in front of everything) shows in every scenario; green and
      // blue only where depth was cleared to 1, not where 0.25 was loaded
      // (with LOAD: nowhere).
      for (int ch = 0; ch < 3; ++ch) {
        bool seen = false;
        for (size_t i = 0; i < colour[1].size(); i += 4) seen = seen || (colour[1][i + ch] == 255 && colour[1][i + (ch + 1) % 3] == 0);
        EXPECT_EQ(seen, ch == 0 || scenario != 1) << "channel " << ch;
      }
      if (scenario != 2) {  // one flush: the depth image keeps its 0.25
        for (size_t i = 0; i < depthAfter[1].size(); ++i) ASSERT_NEAR(depthAfter[1][i], 0.25f, 1e-6) << i;
        EXPECT_TRUE(depthAfter[0] != depthAfter[1]) << "the stored pass wrote depth";
      }
    }
  }
}

// The back end's ways with a tile's targets give the values of a plain
// clear and draw: tiles without a primitive get their clears streamed to
// memory (rows that start and end off the streaming stores' 32-byte
// alignment), a tile with a draw that starts by clearing all of it keeps
// its colour in a tile buffer written back at the end, and a tile with a
// draw that is only partly cleared works on the image. The render area
// lies inside the target (the rest keeps the previous pass's values);
// colour and a stored D32 depth.
TEST(Render, TilesClearedDrawnAndUntouchedKeepEveryValue) {
  constexpr uint32_t kW = 200, kH = 130;  // 4 x 3 tiles, the last column and row partial
  Harness h;
  auto t = h.target(kW, kH, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  Pipeline p = depthTestedColorPipeline(h, t);
  Harness::Clear first;
  first.color = {1, 0, 0, 1};
  first.depth = 0.75f;
  h.render(t, [](CommandBuffer&) {}, first);
  // Second pass: a render area from (3, 7) to the bottom edge, cleared to
  // green and depth 0.5; blue triangles at depth 0.25 inside tile (1, 1)
  // (cleared whole) and inside tile (0, 0) (cleared in part).
  const VkRect2D area{{3, 7}, {190, 123}};
  auto tri = [&](float x0, float y0, float x1, float y1, float x2, float y2) {
    return std::vector<ColorVertex>{pixelVertex(x0, y0, kW, kH, 0.25f, {0, 0, 1, 1}), pixelVertex(x1, y1, kW, kH, 0.25f, {0, 0, 1, 1}),
                                    pixelVertex(x2, y2, kW, kH, 0.25f, {0, 0, 1, 1})};
  };
  Buffer whole = h.buffer(tri(70, 70, 70, 120, 120, 70)), part = h.buffer(tri(10, 10, 10, 50, 50, 10));
  Harness::Clear second;
  second.color = {0, 1, 0, 1};
  second.depth = 0.5f;
  second.area = area;
  h.render(t, [&](CommandBuffer& cb) {
    VkDeviceSize off = 0;
    h.check(cb.bindPipeline(p), "bindPipeline");
    for (Buffer* b : {&whole, &part}) {
      h.check(cb.bindVertexBuffers(0, {b, 1}, {&off, 1}), "bindVertexBuffers");
      h.check(cb.draw(3), "draw");
    }
  }, second);
  const std::vector<uint8_t> colour = h.readRgba8(t);
  const std::vector<float> depth = h.readDepth(t);
  ASSERT_EQ(colour.size(), size_t{kW} * kH * 4);
  ASSERT_EQ(depth.size(), size_t{kW} * kH);
  size_t blue[2] = {0, 0};
  for (uint32_t y = 0; y < kH; ++y) {
    for (uint32_t x = 0; x < kW; ++x) {
      const size_t i = size_t{y} * kW + x;
      const uint8_t* c = &colour[i * 4];
      const bool inside = x >= 3 && x < 193 && y >= 7;
      if (c[2] == 255 && c[0] == 0 && c[1] == 0) {  // a triangle: only inside its tile
        const bool tile11 = x >= 64 && x < 128 && y >= 64 && y < 128, tile00 = x >= 10 && x < 64 && y >= 10 && y < 64;
        ASSERT_TRUE(tile11 || tile00) << x << "," << y;
        ASSERT_EQ(depth[i], 0.25f) << x << "," << y;
        ++blue[tile11 ? 0 : 1];
        continue;
      }
      const std::array<uint8_t, 4> want = inside ? std::array<uint8_t, 4>{0, 255, 0, 255} : std::array<uint8_t, 4>{255, 0, 0, 255};
      ASSERT_TRUE(std::equal(want.begin(), want.end(), c)) << "pixel " << x << "," << y << ": " << int(c[0]) << " " << int(c[1]) << " "
                                                           << int(c[2]) << " " << int(c[3]);
      ASSERT_EQ(depth[i], inside ? 0.5f : 0.75f) << "depth at " << x << "," << y;
    }
  }
  EXPECT_GT(blue[0], 1000u);  // both triangles were drawn (about 1250 and 800 pixels)
  EXPECT_GT(blue[1], 600u);
}

struct OffsetVS {
  template <class T> using Varyings = shaders::ColorVaryings<T>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources&) const {
    VertexOutput<T, Varyings<T>> o;
    const Vec4<T> p = in.attribute(0), off = in.attribute(2);
    o.position = {p.x + off.x, p.y + off.y, p.z, p.w};
    o.varyings.color = in.attribute(1);
    return o;
  }
};

struct SizedPointVS {
  template <class T> using Varyings = shaders::ColorVaryings<T>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources&) const {
    VertexOutput<T, Varyings<T>> o;
    o.position = in.attribute(0);
    o.varyings.color = in.attribute(1);
    o.pointSize = T(4);
    return o;
  }
};

TEST(Render, IndexedStripsFansRestartAndInstancing) {
  Harness h;
  auto t = h.target(32, 32);
  // Per-vertex positions; per-instance offsets in binding 1 (location 2).
  struct Offset {
    float dx, dy;
  };
  std::vector<ColorVertex> v = {pixelVertex(0, 0, 32, 32), pixelVertex(0, 8, 32, 32), pixelVertex(8, 0, 32, 32),
                                pixelVertex(8, 8, 32, 32)};
  const std::vector<Offset> offsets = {{0.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}};  // clip units: 16 px
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  info.vertexBindings.push_back({1, sizeof(Offset), VK_VERTEX_INPUT_RATE_INSTANCE});
  info.vertexAttributes.push_back({2, 1, VK_FORMAT_R32G32_SFLOAT, 0});
  info.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP;
  info.inputAssembly.primitiveRestartEnable = true;
  Pipeline strip = h.pipeline<OffsetVS, ColorFS>(info);
  // Indices: a 2-triangle strip quad, a restart, then one lone triangle
  // (vertices 0,1,2 after vertexOffset = 0) that overlaps the first.
  const std::vector<uint16_t> indices = {0, 1, 2, 3, 0xffff, 0, 1, 2};
  Buffer vb = h.buffer(v), ob = h.buffer(offsets), ib = h.buffer(indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(strip), "bind");
    const Buffer bufs[2] = {vb, ob};
    const VkDeviceSize offs[2] = {0, 0};
    h.check(cb.bindVertexBuffers(0, bufs, offs), "vb");
    h.check(cb.bindIndexBuffer(ib, 0, VK_INDEX_TYPE_UINT16), "ib");
    h.check(cb.drawIndexed(8, 3), "drawIndexed");
  });
  const auto px = h.readRgba8(t);
  // Three 8x8 quads: at (0,0), (16,0) and (0,16).
  for (uint32_t y = 0; y < 32; ++y) {
    for (uint32_t x = 0; x < 32; ++x) {
      const bool in = (x < 8 && y < 8) || (x >= 16 && x < 24 && y < 8) || (x < 8 && y >= 16 && y < 24);
      EXPECT_EQ(pixel(px, 32, x, y)[3], in ? 255 : 0) << x << "," << y;
    }
  }
}

TEST(Render, FansAndUint32IndicesWithVertexOffset) {
  Harness h;
  auto t = h.target(16, 16);
  std::vector<ColorVertex> v(4, pixelVertex(0, 0, 16, 16, 0.5f, {0, 0, 0, 0}));  // padding before the real vertices
  for (auto [x, y] : {std::pair{8.0f, 8.0f}, {0.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 16.0f}, {16.0f, 0.0f}, {0.0f, 0.0f}}) {
    v.push_back(pixelVertex(x, y, 16, 16));
  }
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  info.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN;
  info.colorBlendAttachments = {additive()};
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(info);
  const std::vector<uint32_t> indices = {0, 1, 2, 3, 4, 5};
  Buffer vb = h.buffer(v), ib = h.buffer(indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.bindIndexBuffer(ib, 0, VK_INDEX_TYPE_UINT32), "ib");
    h.check(cb.drawIndexed(6, 1, 0, 4), "drawIndexed");
  });
  const auto px = h.readRgba8(t);
  for (size_t i = 0; i < px.size(); i += 4) EXPECT_EQ(px[i + 3], 255) << "pixel " << i / 4;  // covered exactly once
}

TEST(Render, ClippingNearPlaneAndHugeCoordinates) {
  Harness h;
  auto t = h.target(64, 64, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  // A triangle far larger than the viewport (1e6 in clip space) covers every
  // pixel exactly once; a second one with a vertex behind the eye (w < 0)
  // covers only pixels in front.
  const float one = 1.0f / 255.0f;
  std::vector<ColorVertex> huge = {{-1e6f, -1e6f, 0.5f, 1, one, one, one, one},
                                   {-1e6f, 3e6f, 0.5f, 1, one, one, one, one},
                                   {3e6f, -1e6f, 0.5f, 1, one, one, one, one}};
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.colorBlendAttachments = {additive()};
  drawColored(h, t, huge, info);
  auto px = h.readRgba8(t);
  for (size_t i = 0; i < px.size(); i += 4) EXPECT_EQ(px[i], 1) << "pixel " << i / 4;

  // Behind the eye: vertices (x, y, z, w) with the third at w = -1.
  std::vector<ColorVertex> behind = {{-0.5f, -0.5f, 0.5f, 1, 1, 1, 1, 1},
                                     {0.5f, -0.5f, 0.5f, 1, 1, 1, 1, 1},
                                     {0.2f, 1.5f, -1.0f, -0.5f, 1, 1, 1, 1}};
  drawColored(h, t, behind, h.pipelineInfo(t));
  px = h.readRgba8(t);
  // Reference in double: clip against z >= 0 (the near plane), project, and
  // test pixel centres that are not within 1/64 px of an edge.
  std::vector<std::array<double, 4>> poly = {{-0.5, -0.5, 0.5, 1}, {0.5, -0.5, 0.5, 1}, {0.2, 1.5, -1.0, -0.5}};
  std::vector<std::array<double, 4>> clipped;
  for (size_t i = 0; i < poly.size(); ++i) {
    const auto& a = poly[i];
    const auto& b = poly[(i + 1) % poly.size()];
    if (a[2] >= 0) clipped.push_back(a);
    if ((a[2] >= 0) != (b[2] >= 0)) {
      const double s = a[2] / (a[2] - b[2]);
      std::array<double, 4> c;
      for (int k = 0; k < 4; ++k) c[k] = a[k] + s * (b[k] - a[k]);
      clipped.push_back(c);
    }
  }
  std::vector<std::pair<double, double>> screen;
  for (const auto& c : clipped) screen.push_back({(c[0] / c[3] + 1) * 32, (c[1] / c[3] + 1) * 32});
  int checked = 0, inside = 0;
  for (int y = 0; y < 64; ++y) {
    for (int x = 0; x < 64; ++x) {
      const double X = x + 0.5, Y = y + 0.5;
      int positive = 0, negative = 0;
      double minDist = 1e9;
      for (size_t i = 0; i < screen.size(); ++i) {
        const auto [ax, ay] = screen[i];
        const auto [bx, by] = screen[(i + 1) % screen.size()];
        const double cr = (bx - ax) * (Y - ay) - (by - ay) * (X - ax);
        const double len = std::hypot(bx - ax, by - ay);
        minDist = std::min(minDist, std::fabs(cr) / len);
        positive += cr > 0 ? 1 : 0;
        negative += cr < 0 ? 1 : 0;
      }
      const bool in = positive == int(screen.size()) || negative == int(screen.size());
      if (minDist < 1.0 / 64) continue;
      EXPECT_EQ(pixel(px, 64, uint32_t(x), uint32_t(y))[0] == 255, in) << x << "," << y;
      ++checked;
      inside += in ? 1 : 0;
    }
  }
  EXPECT_GT(inside, 300);
  EXPECT_GT(checked, 4000);
}

TEST(Render, DepthClampKeepsGeometryBeyondTheFarPlane) {
  Harness h;
  auto t = h.target(8, 8, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  std::vector<ColorVertex> v;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 0.0f}}) v.push_back(pixelVertex(x, y, 8, 8, 1.5f));
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  drawColored(h, t, v, info);
  EXPECT_EQ(countCovered(h.readRgba8(t)), 0u);  // clipped by the far plane
  info.rasterization.depthClampEnable = true;
  info.depthStencil.depthTestEnable = info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
  drawColored(h, t, v, info);
  EXPECT_GT(countCovered(h.readRgba8(t)), 20u);
  EXPECT_EQ(h.readDepth(t)[0], 1.0f);  // clamped to the viewport's maxDepth
}

TEST(Render, ScissorIsHalfOpen) {
  Harness h;
  auto t = h.target(16, 16);
  std::vector<ColorVertex> v;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 0.0f}, {16.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 16.0f}}) {
    v.push_back(pixelVertex(x, y, 16, 16));
  }
  Buffer vb = h.buffer(v);
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(withColorVertexInput(h.pipelineInfo(t)));
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    h.check(cb.setScissor({{3, 5}, {4, 2}}), "scissor");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  const auto px = h.readRgba8(t);
  for (uint32_t y = 0; y < 16; ++y) {
    for (uint32_t x = 0; x < 16; ++x) EXPECT_EQ(pixel(px, 16, x, y)[3], (x >= 3 && x < 7 && y >= 5 && y < 7) ? 255 : 0);
  }
}

TEST(Render, LinesAndPointsThroughTheApi) {
  Harness h;
  auto t = h.target(16, 16);
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
  info.rasterization.lineWidth = 3.0f;
  drawColored(h, t, {pixelVertex(2, 8.25f, 16, 16), pixelVertex(14, 8.25f, 16, 16)}, info);
  auto px = h.readRgba8(t);
  for (uint32_t y = 0; y < 16; ++y) {
    for (uint32_t x = 0; x < 16; ++x) EXPECT_EQ(pixel(px, 16, x, y)[3], (x >= 2 && x <= 13 && y >= 7 && y <= 9) ? 255 : 0);
  }
  info.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST;
  Buffer vb = h.buffer(std::vector<ColorVertex>{pixelVertex(4, 4, 16, 16), pixelVertex(12, 12, 16, 16)});
  Pipeline p = h.pipeline<SizedPointVS, ColorFS>(withColorVertexInput(info));
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(2), "draw");
  });
  px = h.readRgba8(t);
  EXPECT_EQ(countCovered(px), 32u);  // two 4x4 squares
  EXPECT_EQ(pixel(px, 16, 2, 2)[3], 255);
  EXPECT_EQ(pixel(px, 16, 5, 5)[3], 255);
  EXPECT_EQ(pixel(px, 16, 6, 6)[3], 0);
}

TEST(Render, PolygonModeLineDrawsTriangleEdges) {
  Harness h;
  auto t = h.target(32, 32);
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.rasterization.polygonMode = VK_POLYGON_MODE_LINE;
  drawColored(h, t, {pixelVertex(4, 4, 32, 32), pixelVertex(4, 28, 32, 32), pixelVertex(28, 4, 32, 32)}, info);
  const auto px = h.readRgba8(t);
  EXPECT_EQ(pixel(px, 32, 10, 10)[3], 0);     // interior empty
  EXPECT_EQ(pixel(px, 32, 3, 12)[3], 255);    // the 1-px line along x = 4.0 covers column 3 (left edge inclusive)
  EXPECT_EQ(pixel(px, 32, 4, 12)[3], 0);
  EXPECT_EQ(pixel(px, 32, 12, 3)[3], 255);    // on the top edge
  EXPECT_GT(countCovered(px), 60u);
  EXPECT_LT(countCovered(px), 130u);
}

// The edges of a polygon in LINE mode come out the same whether its records
// are used in place (no depth bias, no flat varyings) or copied first
// (depth bias on, here with zero factors); a triangle reaching past the
// view has its edges inside drawn.
TEST(Render, PolygonModeLineIsTheSameWithZeroDepthBiasAndClips) {
  Harness h;
  auto t = h.target(32, 32);
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.rasterization.polygonMode = VK_POLYGON_MODE_LINE;
  const std::vector<ColorVertex> tri = {pixelVertex(3, 5, 32, 32), pixelVertex(6, 29, 32, 32), pixelVertex(27, 8, 32, 32)};
  drawColored(h, t, tri, info);
  const auto inPlace = h.readRgba8(t);
  info.rasterization.depthBiasEnable = true;
  info.rasterization.depthBiasConstantFactor = 0.0f;
  info.rasterization.depthBiasSlopeFactor = 0.0f;
  drawColored(h, t, tri, info);
  EXPECT_EQ(h.readRgba8(t), inPlace);
  EXPECT_GT(countCovered(inPlace), 60u);
  info.rasterization.depthBiasEnable = false;
  drawColored(h, t, {pixelVertex(-16, 4, 32, 32), pixelVertex(16, 28, 32, 32), pixelVertex(16, 4, 32, 32)}, info);
  const auto clipped = h.readRgba8(t);
  EXPECT_EQ(pixel(clipped, 32, 15, 16)[3], 255);  // the edge along x = 16
  EXPECT_EQ(pixel(clipped, 32, 8, 3)[3], 255);    // the top edge (y = 4.0 covers row 3), inside the view
  EXPECT_EQ(pixel(clipped, 32, 8, 16)[3], 0);     // interior
  EXPECT_GT(countCovered(clipped), 30u);
}

// Multiple render targets and discard.
struct MrtFS {
  static constexpr bool kMayDiscard = true;
  template <class T>
  Vec4<T> operator()(const shaders::ColorVaryings<T>& v, FragmentContext<T>& ctx) const {
    ctx.output(1, {T(1) - v.color.x, T(1) - v.color.y, T(1) - v.color.z, T(1)});
    ctx.discard(ctx.fragCoord().x < T(4));
    return v.color;
  }
};

TEST(Render, MultipleRenderTargetsAndDiscard) {
  Harness h;
  auto t = h.target(8, 8, {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R32G32B32A32_SFLOAT});
  std::vector<ColorVertex> v;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 0.0f}, {8.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 8.0f}}) {
    v.push_back(pixelVertex(x, y, 8, 8, 0.5f, {0.25f, 0.5f, 1.0f, 1.0f}));
  }
  Buffer vb = h.buffer(v);
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, MrtFS>(withColorVertexInput(h.pipelineInfo(t)));
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  const auto a = h.readRgba8(t, 0);
  const auto braw = h.readColor(t, 1);
  const float* b = reinterpret_cast<const float*>(braw.data());
  for (uint32_t y = 0; y < 8; ++y) {
    for (uint32_t x = 0; x < 8; ++x) {
      const bool kept = x >= 4;
      EXPECT_EQ(pixel(a, 8, x, y)[2], kept ? 255 : 0);
      EXPECT_EQ(b[(y * 8 + x) * 4 + 0], kept ? 0.75f : 0.0f);
      EXPECT_EQ(b[(y * 8 + x) * 4 + 2], 0.0f);
    }
  }
}

// Uniform buffers and push constants reach both stages.
struct Tint {
  float scale;
  float pad[3];
  Vec4<float> color;
};
struct UniformVS {
  template <class T> using Varyings = shaders::ColorVaryings<T>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& r) const {
    VertexOutput<T, Varyings<T>> o;
    const Tint& tint = r.uniform<Tint>(0, 0);
    const Vec4<T> p = in.attribute(0);
    o.position = {p.x * T(tint.scale), p.y * T(tint.scale), p.z, p.w};
    o.varyings.color = Vec4<T>(tint.color);
    return o;
  }
};
struct PushFS {
  template <class T>
  Vec4<T> operator()(const shaders::ColorVaryings<T>& v, FragmentContext<T>& ctx) const {
    const auto k = ctx.template pushConstants<std::array<float, 4>>();
    return {v.color.x * T(k[0]), v.color.y * T(k[1]), v.color.z * T(k[2]), v.color.w * T(k[3])};
  }
};

TEST(Render, UniformBuffersAndPushConstants) {
  Harness h;
  Device& d = h.device();
  auto t = h.target(16, 16);
  DescriptorSetLayout sl;
  h.check(d.createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &sl), "set layout");
  PipelineLayout pl;
  h.check(d.createPipelineLayout({{sl}, 16}, &pl), "pipeline layout");
  DescriptorSet set;
  h.check(d.allocateDescriptorSets({{sl}}, &set), "allocate set");
  const Tint tint{0.5f, {}, {1.0f, 0.5f, 0.25f, 1.0f}};
  Buffer ub = h.buffer(std::vector<Tint>{tint}, VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
  WriteDescriptorSet w;
  w.dstSet = set;
  w.bufferInfo = {ub, 0, VK_WHOLE_SIZE};
  h.check(d.updateDescriptorSets({&w, 1}), "update");
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  info.layout = pl;
  Pipeline p = h.pipeline<UniformVS, PushFS>(info);
  std::vector<ColorVertex> v;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 0.0f}, {16.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 16.0f}}) {
    v.push_back(pixelVertex(x, y, 16, 16));
  }
  Buffer vb = h.buffer(v);
  const std::array<float, 4> push{1.0f, 1.0f, 2.0f, 1.0f};
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    h.check(cb.bindDescriptorSets(pl, 0, {&set, 1}), "sets");
    h.check(cb.pushConstants(pl, 0, std::as_bytes(std::span(push))), "push");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  const auto px = h.readRgba8(t);
  EXPECT_EQ(countCovered(px), 64u);  // scaled to the centre 8x8
  const uint8_t* c = pixel(px, 16, 8, 8);
  EXPECT_EQ(c[0], 255);
  EXPECT_EQ(c[1], 128);
  EXPECT_EQ(c[2], 128);  // 0.25 · 2
}

TEST(Render, OutOfRangeFetchesReadZeros) {
  // Positions are R32G32 (so a zero read fills to (0, 0, 0, 1): the centre)
  // and colours R32G32B32A32 (a zero read is (0, 0, 0, 0)). Two vertices
  // exist; the third of the draw, and index 1000000, read zeros.
  Harness h;
  auto t = h.target(16, 16, {VK_FORMAT_R32G32B32A32_SFLOAT});
  const std::vector<float> positions = {-1, -1, -1, 1};
  const std::vector<float> colors = {1, 1, 1, 1, 1, 1, 1, 1};
  Buffer pb = h.buffer(positions), cb2 = h.buffer(colors);
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.vertexBindings = {{0, 8, VK_VERTEX_INPUT_RATE_VERTEX}, {1, 16, VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{0, 0, VK_FORMAT_R32G32_SFLOAT, 0}, {1, 1, VK_FORMAT_R32G32B32A32_SFLOAT, 0}};
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(info);
  const std::vector<uint32_t> indices = {0, 1, 1000000};
  Buffer ib = h.buffer(indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT);
  auto coveredPixels = [&](bool indexed) {
    h.render(t, [&](CommandBuffer& cb) {
      h.check(cb.bindPipeline(p), "bind");
      const Buffer bufs[2] = {pb, cb2};
      const VkDeviceSize offs[2] = {0, 0};
      h.check(cb.bindVertexBuffers(0, bufs, offs), "vb");
      if (indexed) {
        h.check(cb.bindIndexBuffer(ib, 0, VK_INDEX_TYPE_UINT32), "ib");
        h.check(cb.drawIndexed(6), "drawIndexed past the index buffer's end");  // indices 3..5 read 0: degenerate
      } else {
        h.check(cb.draw(3), "draw");
      }
    });
    const auto raw = h.readColor(t);
    const float* f = reinterpret_cast<const float*>(raw.data());
    int covered = 0;
    for (int i = 0; i < 256; ++i) {
      for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isfinite(f[i * 4 + c]));
      covered += f[i * 4] > 0 ? 1 : 0;
    }
    return covered;
  };
  // The triangle (0,0)-(0,16)-(8,8) in pixels: both diagonals are right
  // edges (exclusive), so column x holds rows x+1 .. 14-x: 14+12+...+2 = 56.
  EXPECT_EQ(coveredPixels(false), 56);
  EXPECT_EQ(coveredPixels(true), 56);
}

TEST(Render, DepthBiasConstantSlopeAndClamp) {
  auto quad = [](float z) {
    std::vector<ColorVertex> v;
    for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 0.0f}, {8.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 8.0f}}) {
      v.push_back(pixelVertex(x, y, 8, 8, z));
    }
    return v;
  };
  for (VkFormat f : {VK_FORMAT_D32_SFLOAT, VK_FORMAT_D16_UNORM}) {
    Harness h;
    auto t = h.target(8, 8, {VK_FORMAT_R8G8B8A8_UNORM}, f);
    GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
    info.depthStencil.depthTestEnable = info.depthStencil.depthWriteEnable = true;
    info.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
    info.rasterization.depthBiasEnable = true;
    info.rasterization.depthBiasConstantFactor = 3.0f;
    drawColored(h, t, quad(0.5f), info);
    // r = 2^(e - 23) for float depth (e = -1 for 0.5), 2/(2^16 - 1) for D16.
    const float r = f == VK_FORMAT_D32_SFLOAT ? std::ldexp(1.0f, -24) : float(2.0 / 65535.0);
    EXPECT_EQ(h.readDepth(t)[27], quantizeDepth(f, 0.5f + 3.0f * r)) << formatName(f);
    info.rasterization.depthBiasClamp = 1.0f * r;  // clamps the offset to one r
    drawColored(h, t, quad(0.5f), info);
    EXPECT_EQ(h.readDepth(t)[27], quantizeDepth(f, 0.5f + r)) << formatName(f);
    info.rasterization.depthBiasClamp = 0.0f;
    info.rasterization.depthBiasConstantFactor = -2.0f;
    drawColored(h, t, quad(0.5f), info);
    EXPECT_EQ(h.readDepth(t)[27], quantizeDepth(f, 0.5f - 2.0f * r)) << formatName(f);
  }
  // Slope: a quad whose depth rises 1/64 per pixel in x; slope factor 2 adds 2/64.
  Harness h;
  auto t = h.target(8, 8, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  std::vector<ColorVertex> v;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 0.0f}, {8.0f, 0.0f}, {0.0f, 8.0f}, {8.0f, 8.0f}}) {
    v.push_back(pixelVertex(x, y, 8, 8, 0.25f + x / 64.0f));
  }
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.depthStencil.depthTestEnable = info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
  info.rasterization.depthBiasEnable = true;
  info.rasterization.depthBiasSlopeFactor = 2.0f;
  info.dynamicStates.push_back(VK_DYNAMIC_STATE_DEPTH_BIAS);
  Buffer vb = h.buffer(v);
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(withColorVertexInput(info));
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bind");
    h.check(cb.setDepthBias(0.0f, 0.0f, 2.0f), "setDepthBias");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(6), "draw");
  });
  EXPECT_NEAR(h.readDepth(t)[3 * 8 + 3], 0.25f + 3.5f / 64.0f + 2.0f / 64.0f, 1e-6f);
}

TEST(Render, ColorWriteMaskKeepsMaskedChannels) {
  Harness h;
  auto t = h.target(4, 4);
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  VkPipelineColorBlendAttachmentState a{};
  a.colorWriteMask = VK_COLOR_COMPONENT_R_BIT | VK_COLOR_COMPONENT_A_BIT;
  info.colorBlendAttachments = {a};
  std::vector<ColorVertex> v;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 4.0f}, {4.0f, 0.0f}, {4.0f, 0.0f}, {0.0f, 4.0f}, {4.0f, 4.0f}}) {
    v.push_back(pixelVertex(x, y, 4, 4, 0.5f, {1.0f, 1.0f, 1.0f, 1.0f}));
  }
  Harness::Clear clear;
  clear.color = {0.0f, 0.2f, 0.4f, 0.0f};
  drawColored(h, t, v, info, clear);
  const auto px = h.readRgba8(t);
  EXPECT_EQ(pixel(px, 4, 1, 1)[0], 255);
  EXPECT_EQ(pixel(px, 4, 1, 1)[1], 51);
  EXPECT_EQ(pixel(px, 4, 1, 1)[2], 102);
  EXPECT_EQ(pixel(px, 4, 1, 1)[3], 255);
}

// Position and texture coordinates, for ClipSpaceUvVS.
struct UvVertex {
  float x, y, z, w, u, v;
};

// ClipSpaceUvVS + FS (TextureFS unless said) into `t`, sampling `view`
// through `smp` (set 0, binding 0).
struct TexturedDraw {
  PipelineLayout layout;
  DescriptorSet set;
  Pipeline pipeline;
};
template <class FS = shaders::TextureFS>
TexturedDraw texturedDraw(Harness& h, const Harness::Target& t, ImageView view, Sampler smp) {
  Device& d = h.device();
  TexturedDraw r;
  DescriptorSetLayout sl;
  h.check(d.createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER}}}, &sl), "set layout");
  h.check(d.createPipelineLayout({{sl}}, &r.layout), "layout");
  h.check(d.allocateDescriptorSets({{sl}}, &r.set), "set");
  WriteDescriptorSet w;
  w.dstSet = r.set;
  w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  w.imageInfo = {smp, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  h.check(d.updateDescriptorSets({&w, 1}), "update");
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.vertexBindings = {{0, sizeof(UvVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32_SFLOAT, 16}};
  info.layout = r.layout;
  r.pipeline = h.pipeline<shaders::ClipSpaceUvVS, FS>(info);
  return r;
}

// Draws the triangle list `v` with `draw` into `t`.
void drawTextured(Harness& h, Harness::Target& t, const TexturedDraw& draw, const std::vector<UvVertex>& v) {
  Buffer vb = h.buffer(v);
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(draw.pipeline), "bind");
    h.check(cb.bindDescriptorSets(draw.layout, 0, {&draw.set, 1}), "sets");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
    h.check(cb.draw(static_cast<uint32_t>(v.size())), "draw");
  });
}

TEST(Render, TextureLodComesFromQuadDerivatives) {
  // A 16x16 texture: level 0 red, level 1 green, level 2 blue. Drawn on 8x8
  // pixels (two texels per pixel) the LOD is 1: green; on 4x4 it is 2: blue;
  // on 16x16 it is 0: red.
  Harness h;
  Device& d = h.device();
  Image tex;
  h.check(d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {16, 16}, 3, 1, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &tex),
          "createImage");
  const uint8_t colors[3][4] = {{255, 0, 0, 255}, {0, 255, 0, 255}, {0, 0, 255, 255}};
  for (uint32_t level = 0; level < 3; ++level) {
    const uint32_t n = 16u >> level;
    std::vector<std::byte> texels(size_t{n} * n * 4);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = std::byte(colors[level][i % 4]);
    h.check(writeImage(d, tex, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, level, 0}, texels),
            "writeImage");
  }
  ImageView view;
  h.check(d.createImageView({tex, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_UNDEFINED, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 3, 0, 1}}, &view), "view");
  Sampler smp;
  SamplerCreateInfo si;
  si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  h.check(d.createSampler(si, &smp), "sampler");
  auto t = h.target(32, 32);
  const TexturedDraw draw = texturedDraw(h, t, view, smp);
  auto square = [](float x0, float size) {
    std::vector<UvVertex> v;
    for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}}) {
      const ColorVertex c = pixelVertex(x0 + x * size, y * size, 32, 32);
      v.push_back({c.x, c.y, c.z, c.w, x, y});
    }
    return v;
  };
  std::vector<UvVertex> all;
  for (auto [x0, size] : {std::pair{0.0f, 16.0f}, {16.0f, 8.0f}, {24.0f, 4.0f}}) {
    const auto s = square(x0, size);
    all.insert(all.end(), s.begin(), s.end());
  }
  drawTextured(h, t, draw, all);
  const auto px = h.readRgba8(t);
  EXPECT_EQ(pixel(px, 32, 5, 5)[0], 255);   // 16x16: level 0
  EXPECT_EQ(pixel(px, 32, 19, 3)[1], 255);  // 8x8: level 1
  EXPECT_EQ(pixel(px, 32, 25, 1)[2], 255);  // 4x4: level 2
}

// TextureFS without the lookup it names ahead, and with a wrong one (other
// coordinates): the rasterizer's texture prefetch must not change a pixel.
struct UnnamedTextureFS {
  template <class T>
  Vec4<T> operator()(const shaders::UvVaryings<T>& v, FragmentContext<T>& ctx) const { return ctx.texture(0, 0, v.uv); }
};
struct WrongTextureFS : shaders::TextureFS {
  bool firstTexture(const shaders::UvVaryings<QuadPair>& v, const ShaderResources& r, TextureLookup<QuadPair>& l) const {
    shaders::TextureFS::firstTexture(v, r, l);
    l.uv.x = l.uv.x + QuadPair(0.125f);
    return true;
  }
};

// TextureFS that shows red where its pair came with the lookup sampled ahead.
struct PrefetchProbeFS : shaders::TextureFS {
  template <class T>
  Vec4<T> operator()(const shaders::UvVaryings<T>& v, FragmentContext<T>& ctx) const {
    const Vec4<T> c = ctx.texture(0, 0, v.uv);
    return ctx.prefetched() ? Vec4<T>(T(1), T(0), T(0), T(1)) : Vec4<T>(c.x, T(1), c.z, T(1));
  }
};

// The texture prefetch (a fragment stage's firstTexture: the rasterizer
// samples the named lookup for batches of pairs) gives bit for bit the
// image of the same stage without it, and a wrongly named lookup changes
// nothing either: a trilinear REPEAT texture, magnified on one square,
// minified through a whole range of levels on a perspective quad, and on
// small triangles whose pairs have quads without fragments.
TEST(Render, TexturePrefetchGivesTheSameImage) {
  Harness h;
  Device& d = h.device();
  constexpr uint32_t kSize = 32, kLevels = 6;
  Image tex;
  h.check(d.createImage({VK_FORMAT_R8G8B8A8_SRGB, {kSize, kSize}, kLevels, 1, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                        &tex),
          "createImage");
  std::mt19937 rng(41);
  std::uniform_int_distribution<int> byte(0, 255);
  for (uint32_t level = 0; level < kLevels; ++level) {
    const uint32_t n = kSize >> level;
    std::vector<std::byte> texels(size_t{n} * n * 4);
    for (std::byte& b : texels) b = std::byte(byte(rng));
    h.check(writeImage(d, tex, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, level, 0}, texels), "writeImage");
  }
  ImageView view;
  h.check(d.createImageView({tex, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_UNDEFINED, {VK_IMAGE_ASPECT_COLOR_BIT, 0, kLevels, 0, 1}}, &view), "view");
  Sampler smp;
  SamplerCreateInfo si;
  si.magFilter = si.minFilter = VK_FILTER_LINEAR;
  si.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  h.check(d.createSampler(si, &smp), "sampler");
  constexpr uint32_t kW = 128, kH = 96;
  std::vector<UvVertex> v;
  auto quad = [&](const UvVertex (&c)[4]) {
    for (int i : {0, 1, 2, 2, 1, 3}) v.push_back(c[i]);
  };
  // Magnified: 8 texels over 64 pixels.
  quad({{-1, -1, 0.5f, 1, 0, 0}, {0, -1, 0.5f, 1, 0.25f, 0}, {-1, 0.3f, 0.5f, 1, 0, 0.25f}, {0, 0.3f, 0.5f, 1, 0.25f, 0.25f}});
  // Perspective: w from 1 (near, bottom) to 8 (far, top), 6 repeats.
  const float far = 8.0f;
  quad({{0.1f * far, -1 * far, 0.5f * far, far, 0, 6}, {0.9f * far, -1 * far, 0.5f * far, far, 6, 6}, {0.0f, 1, 0.5f, 1, 0, 0},
        {1, 1, 0.5f, 1, 6, 0}});
  // Small triangles across the rest.
  std::uniform_real_distribution<float> pos(-1.0f, 0.0f), off(-0.08f, 0.08f), uv(-2.0f, 2.0f);
  for (int i = 0; i < 60; ++i) {
    const float x = pos(rng), y = 0.35f + 0.6f * (pos(rng) + 1.0f), u = uv(rng), w = uv(rng);
    v.push_back({x, y, 0.5f, 1, u, w});
    v.push_back({x + off(rng), y + off(rng), 0.5f, 1, u + 0.3f, w});
    v.push_back({x + off(rng), y + off(rng), 0.5f, 1, u, w + 0.3f});
  }
  auto render = [&]<class FS>() {
    auto t = h.target(kW, kH);
    drawTextured(h, t, texturedDraw<FS>(h, t, view, smp), v);
    return h.readRgba8(t);
  };
  // The batches do run: most of the big quads' pixels come with their
  // lookups sampled ahead.
  const auto probe = render.template operator()<PrefetchProbeFS>();
  size_t prefetched = 0;
  for (size_t i = 0; i < probe.size(); i += 4) prefetched += probe[i] == 255 && probe[i + 1] == 0;
  EXPECT_GT(prefetched, size_t{kW} * kH / 4);
  const auto named = render.template operator()<shaders::TextureFS>();
  const auto unnamed = render.template operator()<UnnamedTextureFS>();
  const auto wrong = render.template operator()<WrongTextureFS>();
  ASSERT_EQ(named.size(), size_t{kW} * kH * 4);
  EXPECT_TRUE(named == unnamed) << "the prefetched lookups changed the image";
  EXPECT_TRUE(wrong == unnamed) << "a wrongly named lookup changed the image";
  std::set<uint32_t> values;  // the texture shows: many distinct pixels
  for (size_t i = 0; i < named.size(); i += 4) values.insert(uint32_t(named[i]) | uint32_t(named[i + 1]) << 8 | uint32_t(named[i + 2]) << 16);
  EXPECT_GT(values.size(), 2000u);
}

// The sampler reads a float copy of RGBA8 images sampled by colour samplers
// (DecodedTexels); every command that writes the image
// must be seen by the next draw that samples it: a copy from a buffer, a
// clear, and rendering into the image.
TEST(Render, SamplingSeesEveryWriteToTheImage) {
  Harness h;
  Device& d = h.device();
  Image tex;
  h.check(d.createImage({VK_FORMAT_R8G8B8A8_SRGB, {8, 8}, 1, 1,
                         VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT},
                        &tex),
          "createImage");
  ImageView view;
  h.check(d.createImageView({tex}, &view), "view");
  Sampler smp;
  SamplerCreateInfo si;
  si.magFilter = si.minFilter = VK_FILTER_LINEAR;  // a colour sampler: the path with the decoded copy
  h.check(d.createSampler(si, &smp), "sampler");
  auto t = h.target(16, 16);
  const TexturedDraw draw = texturedDraw(h, t, view, smp);
  std::vector<UvVertex> square;
  for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 0.0f}, {1.0f, 0.0f}, {0.0f, 1.0f}, {1.0f, 1.0f}}) {
    const ColorVertex c = pixelVertex(x * 16, y * 16, 16, 16);
    square.push_back({c.x, c.y, c.z, c.w, x, y});
  }
  auto oneShot = [&](const std::function<void(CommandBuffer&)>& record) {
    CommandPool pool;
    CommandBuffer cb;
    h.check(d.createCommandPool({}, &pool), "pool");
    h.check(d.allocateCommandBuffers({pool, 1}, &cb), "command buffer");
    h.check(cb.begin(true), "begin");
    record(cb);
    h.check(cb.end(), "end");
    h.check(d.getQueue().submit(cb), "submit");
    h.check(d.waitIdle(), "waitIdle");
    h.check(d.destroyCommandPool(pool), "destroyCommandPool");
  };
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  auto toShaderRead = [&](VkImageLayout from) {
    oneShot([&](CommandBuffer& cb) {
      const ImageMemoryBarrier b{tex, from, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, range};
      h.check(cb.pipelineBarrier({&b, 1}), "barrier");
    });
  };
  // The texture drawn over the target; the centre pixel's bytes (the
  // texture is uniform, so every bilinear footprint gives its colour).
  auto sampled = [&] {
    drawTextured(h, t, draw, square);
    const auto px = h.readRgba8(t);
    return std::array<int, 4>{pixel(px, 16, 8, 8)[0], pixel(px, 16, 8, 8)[1], pixel(px, 16, 8, 8)[2], pixel(px, 16, 8, 8)[3]};
  };
  // What the target holds for a texture of sRGB bytes `b`: the linear
  // values in a UNORM target.
  auto expected = [](std::array<uint8_t, 3> b) {
    std::array<int, 4> e{};
    for (int c = 0; c < 3; ++c) e[c] = int(std::lround(srgb8DecodeTable()[b[c]] * 255.0f));
    e[3] = 255;
    return e;
  };
  auto near = [](std::array<int, 4> got, std::array<int, 4> want, const char* step) {
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(got[c], want[c], 1) << step << ", channel " << c;
  };
  auto upload = [&](std::array<uint8_t, 3> b, VkImageLayout from) {
    std::vector<std::byte> texels(8 * 8 * 4);
    for (size_t i = 0; i < texels.size(); ++i) texels[i] = std::byte(i % 4 == 3 ? 255 : b[i % 4]);
    h.check(writeImage(d, tex, from, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, texels), "writeImage");
  };

  upload({200, 40, 90}, VK_IMAGE_LAYOUT_UNDEFINED);
  near(sampled(), expected({200, 40, 90}), "first upload");
  upload({60, 220, 10}, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL);
  near(sampled(), expected({60, 220, 10}), "second upload (a buffer-to-image copy)");

  oneShot([&](CommandBuffer& cb) {
    const ImageMemoryBarrier b{tex, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, range};
    h.check(cb.pipelineBarrier({&b, 1}), "barrier");
    VkClearColorValue c{};
    c.float32[0] = 1.0f;
    c.float32[3] = 1.0f;
    h.check(cb.clearColorImage(tex, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, c, range), "clearColorImage");
  });
  toShaderRead(VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL);
  near(sampled(), expected({255, 0, 0}), "clearColorImage");

  Harness::Target asTarget;
  asTarget.width = asTarget.height = 8;
  asTarget.colorFormats = {VK_FORMAT_R8G8B8A8_SRGB};
  asTarget.color = {tex};
  asTarget.colorViews = {view};
  Harness::Clear green;
  green.color = {0.0f, 1.0f, 0.0f, 1.0f};
  h.render(asTarget, [](CommandBuffer&) {}, green);  // rendering into the texture: its load op clears it
  toShaderRead(VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL);
  near(sampled(), expected({0, 255, 0}), "rendering into the image");
}

// A scene of many overlapping random triangles with depth and alpha blending.
std::vector<uint8_t> renderRandomScene(uint32_t workers) {
  Harness h(workers);
  auto t = h.target(200, 150, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> pos(-1.3f, 1.3f), col(0.0f, 1.0f), z(0.0f, 1.0f);
  std::vector<ColorVertex> v;
  for (int i = 0; i < 3000; ++i) {
    const float cx = pos(rng), cy = pos(rng), zz = z(rng);
    const std::array<float, 4> c{col(rng), col(rng), col(rng), 0.5f};
    for (int k = 0; k < 3; ++k) {
      v.push_back({cx + pos(rng) * 0.2f, cy + pos(rng) * 0.2f, zz, 1.0f, c[0], c[1], c[2], c[3]});
    }
  }
  GraphicsPipelineCreateInfo info = h.pipelineInfo(t);
  info.depthStencil.depthTestEnable = info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  VkPipelineColorBlendAttachmentState a{};
  a.blendEnable = VK_TRUE;
  a.srcColorBlendFactor = a.srcAlphaBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
  a.dstColorBlendFactor = a.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  a.colorWriteMask = 0xf;
  info.colorBlendAttachments = {a};
  drawColored(h, t, v, info);
  return h.readRgba8(t);
}

TEST(Render, ImagesAreBitIdenticalForAnyWorkerCount) {
  const auto reference = renderRandomScene(0);
  EXPECT_GT(countCovered(reference), 20000u);
  for (uint32_t workers : {1u, 2u, 7u}) {
    const auto image = renderRandomScene(workers);
    EXPECT_TRUE(image == reference) << workers << " workers differ from the synchronous render";
  }
}

// A grid mesh of more triangles than one front-end batch (65,536), drawn
// indexed in three orders and as the same triangles de-indexed: the vertex
// stage runs batch by batch on an indexed list (each batch's slots up to its
// highest one), so every order must still see every record, whichever batch
// first uses it, for any worker count. The last order sends the lowest and
// the highest vertex in the first triangle (everything is shaded at once)
// and one vertex only in the last triangle.
std::vector<uint8_t> renderGrid(uint32_t workers, const std::vector<ColorVertex>& vertices, const std::vector<uint32_t>* indices) {
  Harness h(workers);
  auto t = h.target(200, 150, {VK_FORMAT_R8G8B8A8_UNORM}, VK_FORMAT_D32_SFLOAT);
  GraphicsPipelineCreateInfo info = withColorVertexInput(h.pipelineInfo(t));
  info.depthStencil.depthTestEnable = info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  Pipeline p = h.pipeline<ClipSpaceColorVS<>, ColorFS>(info);
  Buffer vb = h.buffer(vertices);
  Buffer ib = indices != nullptr ? h.buffer(*indices, VK_BUFFER_USAGE_INDEX_BUFFER_BIT) : Buffer{};
  h.render(t, [&](CommandBuffer& cb) {
    h.check(cb.bindPipeline(p), "bindPipeline");
    VkDeviceSize off = 0;
    h.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "bindVertexBuffers");
    if (indices != nullptr) {
      h.check(cb.bindIndexBuffer(ib, 0, VK_INDEX_TYPE_UINT32), "bindIndexBuffer");
      h.check(cb.drawIndexed(static_cast<uint32_t>(indices->size())), "drawIndexed");
    } else {
      h.check(cb.draw(static_cast<uint32_t>(vertices.size())), "draw");
    }
  });
  return h.readRgba8(t);
}

TEST(Render, LargeIndexedDrawsMatchTheirTrianglesDrawnOneByOne) {
  constexpr uint32_t kCols = 241, kRows = 161;  // 2 x 240 x 160 = 76,800 triangles
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-0.004f, 0.004f), unit(0.0f, 1.0f);
  std::vector<ColorVertex> grid;
  for (uint32_t r = 0; r < kRows; ++r) {
    for (uint32_t c = 0; c < kCols; ++c) {
      const float x = -1.05f + 2.1f * float(c) / float(kCols - 1) + jitter(rng), y = -1.05f + 2.1f * float(r) / float(kRows - 1) + jitter(rng);
      grid.push_back({x, y, unit(rng), 1.0f, unit(rng), unit(rng), unit(rng), 1.0f});
    }
  }
  std::vector<std::array<uint32_t, 3>> triangles;
  for (uint32_t r = 0; r + 1 < kRows; ++r) {
    for (uint32_t c = 0; c + 1 < kCols; ++c) {
      const uint32_t a = r * kCols + c, b = a + 1, d = a + kCols, e = d + 1;
      triangles.push_back({a, b, d});
      triangles.push_back({b, e, d});
    }
  }
  const uint32_t last = static_cast<uint32_t>(grid.size());
  grid.push_back({0.2f, 0.2f, 0.0f, 1.0f, 1.0f, 0.0f, 1.0f, 1.0f});  // only the last triangle of the third order uses it
  auto flatten = [](const std::vector<std::array<uint32_t, 3>>& tris) {
    std::vector<uint32_t> out;
    for (const auto& tri : tris) out.insert(out.end(), tri.begin(), tri.end());
    return out;
  };
  std::vector<std::vector<uint32_t>> orders;
  orders.push_back(flatten(triangles));  // local: the batches' slots advance
  std::vector<std::array<uint32_t, 3>> reversed(triangles.rbegin(), triangles.rend());
  orders.push_back(flatten(reversed));  // the first batch reaches the highest slots
  std::vector<std::array<uint32_t, 3>> mixed = triangles;
  std::shuffle(mixed.begin() + 1, mixed.end(), rng);
  mixed.front() = {0, last - 1, last / 2};
  mixed.push_back({last, last - 2, last - 3});
  orders.push_back(flatten(mixed));
  for (size_t o = 0; o < orders.size(); ++o) {
    ASSERT_GT(orders[o].size() / 3, 65536u);
    std::vector<ColorVertex> expanded;
    for (uint32_t i : orders[o]) expanded.push_back(grid[i]);
    const std::vector<uint8_t> reference = renderGrid(0, expanded, nullptr);
    EXPECT_GT(countCovered(reference), 200u * 150u * 9 / 10) << "order " << o;
    for (uint32_t workers : {0u, 2u}) {
      EXPECT_TRUE(renderGrid(workers, grid, &orders[o]) == reference) << "order " << o << ", " << workers << " workers";
    }
  }
}

}  // namespace
}  // namespace softvk::test
