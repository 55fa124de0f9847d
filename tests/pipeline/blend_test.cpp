// Every blend factor × op against the double reference.
#include <gtest/gtest.h>

#include <random>

#include "softvk/conformance/blend_reference.hpp"
#include "softvk/pipeline/blend.hpp"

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

}  // namespace
}  // namespace softvk
