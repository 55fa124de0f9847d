// Every blend factor × op against the double reference.
#include <gtest/gtest.h>

#include <random>

#include "softvk/conformance/blend_reference.hpp"
#include "softvk/pipeline/blend.hpp"
#include "softvk/pipeline/draw.hpp"
#include "softvk/pipeline/fast_paths.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/output_merger.hpp"

#include <cmath>
#include <cstring>
#include <limits>
#include <vector>

namespace softvk {
namespace {

constexpr VkBlendFactor kFactors[] = {
    VK_BLEND_FACTOR_ZERO, VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_SRC_COLOR, VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR,
    VK_BLEND_FACTOR_DST_COLOR, VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR, VK_BLEND_FACTOR_SRC_ALPHA,
    VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA, VK_BLEND_FACTOR_DST_ALPHA, VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA,
    VK_BLEND_FACTOR_CONSTANT_COLOR, VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR, VK_BLEND_FACTOR_CONSTANT_ALPHA,
    VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA, VK_BLEND_FACTOR_SRC_ALPHA_SATURATE};
constexpr VkBlendOp kOps[] = {VK_BLEND_OP_ADD, VK_BLEND_OP_SUBTRACT, VK_BLEND_OP_REVERSE_SUBTRACT, VK_BLEND_OP_MIN,
                              VK_BLEND_OP_MAX};

class BlendTest : public ::testing::TestWithParam<VkBlendOp> {};

TEST_P(BlendTest, EveryFactorPairMatchesTheDoubleReference) {
  const VkBlendOp op = GetParam();
  std::mt19937 rng(static_cast<unsigned>(op) + 1);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (VkBlendFactor sf : kFactors) {
    for (VkBlendFactor df : kFactors) {
      for (int trial = 0; trial < 20; ++trial) {
        const Vec4<float> s{u(rng), u(rng), u(rng), u(rng)}, d{u(rng), u(rng), u(rng), u(rng)};
        const std::array<float, 4> k{u(rng), u(rng), u(rng), u(rng)};
        VkPipelineColorBlendAttachmentState st{};
        st.blendEnable = VK_TRUE;
        st.srcColorBlendFactor = sf;
        st.dstColorBlendFactor = df;
        st.colorBlendOp = op;
        // Alpha uses the same factors where they are defined for alpha.
        st.srcAlphaBlendFactor = sf;
        st.dstAlphaBlendFactor = df;
        st.alphaBlendOp = op;
        const Vec4<float> got = blend(st, s, d, k, true);
        const reference::Color want = reference::blend(sf, df, op, sf, df, op, {s.x, s.y, s.z, s.w}, {d.x, d.y, d.z, d.w},
                                                       {k[0], k[1], k[2], k[3]});
        for (int c = 0; c < 4; ++c) {
          // float evaluation of a two-product expression: a few ulps of 1.
          EXPECT_NEAR(got[c], want[static_cast<size_t>(c)], 4e-7) << "factors " << sf << "/" << df << " op " << op;
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllOps, BlendTest, ::testing::ValuesIn(kOps),
                         [](const ::testing::TestParamInfo<VkBlendOp>& p) { return "op" + std::to_string(p.param); });

TEST(Blend, UnormInputsAreClampedFloatInputsAreNot) {
  VkPipelineColorBlendAttachmentState st{};
  st.blendEnable = VK_TRUE;
  st.srcColorBlendFactor = st.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  st.dstColorBlendFactor = st.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  const Vec4<float> s{2.0f, -1.0f, 0.5f, 1.0f}, d{0.25f, 0.25f, 0.25f, 0.25f};
  const Vec4<float> clamped = blend(st, s, d, {}, true);
  EXPECT_EQ(clamped.x, 1.25f);
  EXPECT_EQ(clamped.y, 0.25f);
  const Vec4<float> unclamped = blend(st, s, d, {}, false);
  EXPECT_EQ(unclamped.x, 2.25f);
  EXPECT_EQ(unclamped.y, -0.75f);
  EXPECT_TRUE(usesBlendConstants(VK_BLEND_FACTOR_CONSTANT_ALPHA));
  EXPECT_FALSE(usesBlendConstants(VK_BLEND_FACTOR_SRC_ALPHA));
}

// The output merger's fast path (8-bit UNORM, all channels written) against
// the lane-by-lane reference: every factor pair and op, blend off, random
// colours (out of range and NaN included), random destination bytes and
// coverage masks, RGBA and BGRA: the bytes written must be identical.
TEST(OutputMerger, FastPathIsBitIdenticalToTheReference) {
  std::mt19937 rng(99);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  std::uniform_int_distribution<int> byte(0, 255), mask(1, 15);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ColorBlendState blendState;
  blendState.attachmentCount = 1;
  DynamicValues dyn;
  uint64_t compared = 0;
  for (VkFormat format : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM}) {
    for (int caseIndex = 0; caseIndex < 15 * 15 * 5 + 1; ++caseIndex) {
      VkPipelineColorBlendAttachmentState& st = blendState.attachments[0];
      st = {};
      st.colorWriteMask = 0xf;
      if (caseIndex < 15 * 15 * 5) {
        st.blendEnable = VK_TRUE;
        st.srcColorBlendFactor = kFactors[caseIndex % 15];
        st.dstColorBlendFactor = kFactors[(caseIndex / 15) % 15];
        st.srcAlphaBlendFactor = kFactors[(caseIndex / 15) % 15];
        st.dstAlphaBlendFactor = kFactors[caseIndex % 15];
        st.colorBlendOp = kOps[caseIndex / 225];
        st.alphaBlendOp = kOps[(caseIndex / 225 + 1) % 5];
      }
      blendState.blendConstants = {u(rng), u(rng), u(rng), u(rng)};
      for (int trial = 0; trial < 4; ++trial) {
        std::vector<std::byte> a(4 * 4 * 4), b;
        for (std::byte& x : a) x = std::byte(byte(rng));
        b = a;
        Vec4<Quad> c;
        for (int ch = 0; ch < 4; ++ch) {
          for (int l = 0; l < 4; ++l) c[ch][l] = (trial == 3 && l == ch) ? nan : u(rng);
        }
        const uint32_t m = uint32_t(mask(rng));
        OutputMergerOps ops;
        ops.blend = &blendState;
        ops.dynamic = &dyn;
        ops.colorCount = 1;
        ops.color[0] = {a.data(), 16, format, 4};
        writeQuad(ops, 1, 1, m, &c);
        ops.color[0].data = b.data();
        writeQuadReference(ops, 1, 1, m, &c);
        ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "case " << caseIndex << " trial " << trial << " format " << format;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 2u * (15 * 15 * 5 + 1) * 4);
}

// The "over" blends have their own fast path (factors written out, not
// chosen per quad): against the reference with every coverage mask, both
// alpha source factors, NaN and out-of-range colours, both formats.
TEST(OutputMerger, OverBlendFastPathIsBitIdenticalToTheReference) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  std::uniform_int_distribution<int> byte(0, 255);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ColorBlendState blendState;
  blendState.attachmentCount = 1;
  DynamicValues dyn;
  for (VkFormat format : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM}) {
    for (VkBlendFactor alphaSource : {VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_SRC_ALPHA}) {
      VkPipelineColorBlendAttachmentState& st = blendState.attachments[0];
      st = {};
      st.colorWriteMask = 0xf;
      st.blendEnable = VK_TRUE;
      st.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
      st.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      st.srcAlphaBlendFactor = alphaSource;
      st.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
      for (int trial = 0; trial < 2000; ++trial) {
        std::vector<std::byte> a(4 * 4 * 4), b;
        for (std::byte& x : a) x = std::byte(byte(rng));
        b = a;
        Vec4<Quad> c;
        for (int ch = 0; ch < 4; ++ch) {
          for (int l = 0; l < 4; ++l) c[ch][l] = (trial % 50 == 0 && l == ch) ? nan : u(rng);
        }
        const uint32_t m = uint32_t(trial % 15 + 1);
        OutputMergerOps ops;
        ops.blend = &blendState;
        ops.dynamic = &dyn;
        ops.colorCount = 1;
        ops.color[0] = {a.data(), 16, format, 4};
#if defined(__AVX2__)
        ASSERT_EQ(outputFastPath(ops), format == VK_FORMAT_R8G8B8A8_UNORM ? OutputFastPath::Rgba8Over : OutputFastPath::Bgra8Over);
#endif
        writeQuad(ops, 1, 1, m, &c);
        ops.color[0].data = b.data();
        writeQuadReference(ops, 1, 1, m, &c);
        ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "trial " << trial << " format " << format;
      }
    }
  }
}

// Two horizontally adjacent quads written at once (the pair form of the fast
// paths) against the reference on each quad: general blends, "over" and no
// blending, every 8-lane coverage mask including one empty half, NaN and
// out-of-range colours, both formats. The pair sits at x = 1 in rows 1-2 of
// a 6×4 target, so a pixel it must not touch is on every side.
TEST(OutputMerger, PairFastPathIsBitIdenticalToTheReferenceOnEachQuad) {
  std::mt19937 rng(41);
  std::uniform_real_distribution<float> u(-0.2f, 1.2f);
  std::uniform_int_distribution<int> byte(0, 255);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  ColorBlendState blendState;
  blendState.attachmentCount = 1;
  DynamicValues dyn;
  uint64_t compared = 0;
  for (VkFormat format : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM}) {
    for (int caseIndex = 0; caseIndex < 15 * 15 + 2; ++caseIndex) {
      VkPipelineColorBlendAttachmentState& st = blendState.attachments[0];
      st = {};
      st.colorWriteMask = 0xf;
      if (caseIndex < 15 * 15 + 1) {
        st.blendEnable = VK_TRUE;
        st.srcColorBlendFactor = kFactors[caseIndex % 15];
        st.dstColorBlendFactor = kFactors[(caseIndex / 15) % 15];
        st.srcAlphaBlendFactor = kFactors[(caseIndex / 15) % 15];
        st.dstAlphaBlendFactor = kFactors[caseIndex % 15];
        st.colorBlendOp = kOps[caseIndex % 5];
        st.alphaBlendOp = kOps[(caseIndex + 2) % 5];
      }
      if (caseIndex == 15 * 15) {  // the "over" path
        st.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
        st.dstColorBlendFactor = st.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
        st.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
        st.colorBlendOp = st.alphaBlendOp = VK_BLEND_OP_ADD;
      }
      blendState.blendConstants = {u(rng), u(rng), u(rng), u(rng)};
      for (uint32_t m = 1; m < 256; m += caseIndex >= 15 * 15 ? 1 : 37) {
        std::vector<std::byte> a(6 * 4 * 4), b;
        for (std::byte& x : a) x = std::byte(byte(rng));
        b = a;
        Vec4<QuadPair> c;
        for (int ch = 0; ch < 4; ++ch) {
          for (int l = 0; l < 8; ++l) c[ch][l] = (m % 7 == 0 && l == 2 * ch) ? nan : u(rng);
        }
        OutputMergerOps ops;
        ops.blend = &blendState;
        ops.dynamic = &dyn;
        ops.colorCount = 1;
        ops.color[0] = {a.data(), 24, format, 4};
        writePairWith(outputFastPath(ops), ops, 1, 1, m, c);
        ops.color[0].data = b.data();
        for (int h = 0; h < 2; ++h) {
          const Vec4<Quad> q = quadOf(c, h);
          writeQuadReference(ops, 1 + 2 * h, 1, (m >> (4 * h)) & 0xf, &q);
        }
        ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "case " << caseIndex << " mask " << m << " format " << format;
        ++compared;
      }
    }
  }
  EXPECT_EQ(compared, 2u * (225 * 7 + 2 * 255));
}

#if defined(__AVX2__)
// The fast paths read bytes as v · (1/255) in float corrected by one FMA on
// the residual; that must be the quotient v / 255.0f for every byte, on
// quads and on pairs.
TEST(OutputMerger, Unorm8ToFloatIsTheQuotientForEveryByte) {
  for (int v = 0; v < 256; v += 8) {
    alignas(32) float quad[4], pair[8];
    _mm_store_ps(quad, unorm8ToFloat(_mm_setr_epi32(v, v + 1, v + 2, v + 3)));
    _mm256_store_ps(pair, unorm8ToFloat(_mm256_setr_epi32(v, v + 1, v + 2, v + 3, v + 4, v + 5, v + 6, v + 7)));
    for (int l = 0; l < 8; ++l) {
      if (l < 4) {
        ASSERT_EQ(quad[l], static_cast<float>(v + l) / 255.0f) << v + l;
      }
      ASSERT_EQ(pair[l], static_cast<float>(v + l) / 255.0f) << v + l;
    }
  }
}

// toUnorm8Wide as the AVX-512 fragment entry runs it.
[[gnu::target("arch=x86-64-v4")]] __m256i toUnorm8WideOnV4(__m256 v) { return toUnorm8Wide(v); }

// The fast paths' conversion to bytes must equal floatToUnorm(v, 8) on
// quads and on pairs (and toUnorm8Wide, as x86-64-v4 code, where the CPU
// has it): every float within
// 64 ulps of each halfway point (k + 0.5)/255, of each k/255, and random,
// NaN, negative and > 1 values.
TEST(OutputMerger, ToUnorm8EqualsFloatToUnormNearEveryHalfway) {
  std::vector<float> values = {std::numeric_limits<float>::quiet_NaN(), -0.0f, 0.0f, 1.0f, -1.0f, 2.0f, 1e-40f,
                               std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity()};
  for (int k = 0; k <= 255; ++k) {
    for (const double centre : {(k + 0.5) / 255.0, k / 255.0}) {
      float v = static_cast<float>(centre);
      for (int i = 0; i < 64; ++i) v = std::nextafter(v, 0.0f);
      for (int i = 0; i < 129; ++i, v = std::nextafter(v, 2.0f)) values.push_back(v);
    }
  }
  std::mt19937 rng(17);
  std::uniform_real_distribution<float> u(-0.1f, 1.1f);
  for (int i = 0; i < 20000; ++i) values.push_back(u(rng));
  while (values.size() % 8 != 0) values.push_back(0.5f);
  const bool wideToo = cpuHasX86_64V4();  // toUnorm8Wide runs only on such CPUs
  for (size_t i = 0; i < values.size(); i += 8) {
    alignas(32) int32_t quad[4], pair[8], wide[8];
    _mm_store_si128(reinterpret_cast<__m128i*>(quad), toUnorm8(_mm_loadu_ps(&values[i])));
    _mm256_store_si256(reinterpret_cast<__m256i*>(pair), toUnorm8(_mm256_loadu_ps(&values[i])));
    if (wideToo) _mm256_store_si256(reinterpret_cast<__m256i*>(wide), toUnorm8WideOnV4(_mm256_loadu_ps(&values[i])));
    for (size_t l = 0; l < 8; ++l) {
      const uint32_t want = floatToUnorm(values[i + l], 8);
      if (l < 4) {
        ASSERT_EQ(static_cast<uint32_t>(quad[l]), want) << values[i + l];
      }
      ASSERT_EQ(static_cast<uint32_t>(pair[l]), want) << values[i + l];
      if (wideToo) {
        ASSERT_EQ(static_cast<uint32_t>(wide[l]), want) << "x86-64-v4 form, " << values[i + l];
      }
    }
  }
}
#endif

}  // namespace
}  // namespace softvk
