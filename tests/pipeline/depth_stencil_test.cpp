// Depth compares, stencil ops and the quad test's order of operations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "softvk/pipeline/depth_stencil.hpp"
#include "softvk/pipeline/fast_paths.hpp"
#include "softvk/pipeline/format.hpp"

namespace softvk {
namespace {

TEST(DepthStencil, EveryCompareOp) {
  struct Case {
    VkCompareOp op;
    bool less, equal, greater;
  };
  const Case cases[] = {{VK_COMPARE_OP_NEVER, false, false, false},        {VK_COMPARE_OP_LESS, true, false, false},
                        {VK_COMPARE_OP_EQUAL, false, true, false},         {VK_COMPARE_OP_LESS_OR_EQUAL, true, true, false},
                        {VK_COMPARE_OP_GREATER, false, false, true},       {VK_COMPARE_OP_NOT_EQUAL, true, false, true},
                        {VK_COMPARE_OP_GREATER_OR_EQUAL, false, true, true}, {VK_COMPARE_OP_ALWAYS, true, true, true}};
  for (const Case& c : cases) {
    EXPECT_EQ(compare(c.op, 0.25f, 0.5f), c.less) << c.op;
    EXPECT_EQ(compare(c.op, 0.5f, 0.5f), c.equal) << c.op;
    EXPECT_EQ(compare(c.op, 0.75f, 0.5f), c.greater) << c.op;
  }
  EXPECT_FALSE(compare(VK_COMPARE_OP_LESS, std::nanf(""), 1.0f));
}

TEST(DepthStencil, EveryStencilOp) {
  for (int s = 0; s < 256; ++s) {
    const auto v = static_cast<uint8_t>(s);
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_KEEP, v, 7), v);
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_ZERO, v, 7), 0);
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_REPLACE, v, 7), 7);
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_INCREMENT_AND_CLAMP, v, 7), std::min(255, s + 1));
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_DECREMENT_AND_CLAMP, v, 7), std::max(0, s - 1));
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_INVERT, v, 7), static_cast<uint8_t>(~v));
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_INCREMENT_AND_WRAP, v, 7), static_cast<uint8_t>(s + 1));
    EXPECT_EQ(applyStencilOp(VK_STENCIL_OP_DECREMENT_AND_WRAP, v, 7), static_cast<uint8_t>(s - 1));
  }
  EXPECT_TRUE(compareStencil(VK_COMPARE_OP_EQUAL, 0x13, 0x33, 0x0f));  // masked compare
  EXPECT_FALSE(compareStencil(VK_COMPARE_OP_EQUAL, 0x13, 0x33, 0xff));
}

struct Surface {
  std::vector<std::byte> texels = std::vector<std::byte>(2 * 2 * 4);
  DepthStencilState state;
  DynamicValues dyn;
  DepthStencilOps ops() {
    DepthStencilOps o;
    o.state = &state;
    o.dynamic = &dyn;
    o.target = {texels.data(), 8, VK_FORMAT_D24_UNORM_S8_UINT, 4};
    return o;
  }
};

TEST(DepthStencil, QuadTestAppliesStencilThenDepthThenOps) {
  Surface s;
  for (int i = 0; i < 4; ++i) storeDepth(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + i * 4, 0.5f);
  storeStencil(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + 12, 9);  // lane 3 fails the stencil test
  s.state.depthTestEnable = s.state.depthWriteEnable = s.state.stencilTestEnable = true;
  s.state.depthCompareOp = VK_COMPARE_OP_LESS;
  s.state.front = {VK_STENCIL_OP_ZERO /*fail*/, VK_STENCIL_OP_INCREMENT_AND_CLAMP /*pass*/,
                   VK_STENCIL_OP_REPLACE /*depth fail*/, VK_COMPARE_OP_EQUAL, 0xff, 0xff, 0};
  s.dyn.stencilReference[0] = 0;
  const float z[4] = {0.25f, 0.75f, 0.25f, 0.25f};  // lane 1 fails the depth test
  const uint32_t pass = depthStencilQuad(s.ops(), 0, 0, 0xf, z, true);
  EXPECT_EQ(pass, 0b0101u);
  EXPECT_EQ(loadStencil(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + 0), 1);   // pass -> increment
  EXPECT_EQ(loadStencil(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + 4), 0);   // depth fail -> replace(0)
  EXPECT_EQ(loadStencil(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + 12), 0);  // stencil fail -> zero
  EXPECT_FLOAT_EQ(loadDepth(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + 0), quantizeDepth(VK_FORMAT_D24_UNORM_S8_UINT, 0.25f));
  EXPECT_FLOAT_EQ(loadDepth(VK_FORMAT_D24_UNORM_S8_UINT, s.texels.data() + 4), quantizeDepth(VK_FORMAT_D24_UNORM_S8_UINT, 0.5f));
  // Uncovered lanes are neither tested nor written.
  EXPECT_EQ(depthStencilQuad(s.ops(), 0, 0, 0, z, true), 0u);
}

TEST(DepthStencil, FragmentDepthIsClamped) {
  DepthStencilState st;
  DynamicValues dyn;
  DepthStencilOps o;
  o.state = &st;
  o.dynamic = &dyn;
  EXPECT_EQ(fragmentDepth(o, -0.5f), 0.0f);
  EXPECT_EQ(fragmentDepth(o, 1.5f), 1.0f);
  o.depthClamp = true;
  o.viewportMinDepth = 0.25f;
  o.viewportMaxDepth = 0.75f;
  EXPECT_EQ(fragmentDepth(o, 0.1f), 0.25f);
  EXPECT_EQ(fragmentDepth(o, 0.9f), 0.75f);
}

// The D32_SFLOAT fast path against the reference: every compare op, depth
// writes on and off, depth clamp, random stored and incoming depths (out of
// [0,1] and NaN included) and coverage masks; lanes passed and depths stored
// must be identical.
TEST(DepthStencil, D32FastPathIsBitIdenticalToTheReference) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-0.25f, 1.25f);
  std::uniform_int_distribution<int> mask(0, 15);
  for (int op = VK_COMPARE_OP_NEVER; op <= VK_COMPARE_OP_ALWAYS; ++op) {
    for (int variant = 0; variant < 8; ++variant) {
      for (int trial = 0; trial < 200; ++trial) {
        std::vector<std::byte> a(16), b;
        for (int i = 0; i < 4; ++i) {
          const float v = std::clamp(u(rng), 0.0f, 1.0f);
          std::memcpy(a.data() + i * 4, &v, 4);
        }
        b = a;
        float z[4];
        for (float& v : z) v = u(rng);
        if (trial % 17 == 0) z[trial % 4] = std::numeric_limits<float>::quiet_NaN();
        DepthStencilState st;
        st.depthTestEnable = variant < 4;  // 4..7: the test off (the Off path)
        st.depthWriteEnable = (variant & 1) != 0;
        st.depthCompareOp = VkCompareOp(op);
        DynamicValues dyn;
        DepthStencilOps o;
        o.state = &st;
        o.dynamic = &dyn;
        o.depthClamp = (variant & 2) != 0;
        o.viewportMinDepth = 0.2f;
        o.viewportMaxDepth = 0.8f;
        o.target = {a.data(), 8, VK_FORMAT_D32_SFLOAT, 4, true, false};
        const uint32_t m = uint32_t(mask(rng));
        const uint32_t fast = depthStencilQuad(o, 0, 0, m, z, true);
        o.target.data = b.data();
        const uint32_t reference = depthStencilQuadReference(o, 0, 0, m, z, true);
        ASSERT_EQ(fast, reference) << "op " << op << " variant " << variant << " trial " << trial;
        ASSERT_EQ(std::memcmp(a.data(), b.data(), 16), 0) << "op " << op << " variant " << variant << " trial " << trial;
      }
    }
  }
}

// Two horizontally adjacent quads tested at once (depthTestPair) against the
// reference on each quad: every compare op, writes on and off, depth clamp,
// every 8-lane mask, NaN and out-of-range depths. The pair sits at x = 1 in
// rows 1-2 of a 6×4 D32 target, so untouched texels surround it.
TEST(DepthStencil, PairTestIsBitIdenticalToTheReferenceOnEachQuad) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> u(-0.25f, 1.25f);
  for (int op = VK_COMPARE_OP_NEVER; op <= VK_COMPARE_OP_ALWAYS; ++op) {
    for (int variant = 0; variant < 8; ++variant) {
      for (uint32_t m = 0; m < 256; ++m) {
        std::vector<std::byte> a(6 * 4 * 4), b;
        for (size_t i = 0; i < a.size() / 4; ++i) {
          const float v = std::clamp(u(rng), 0.0f, 1.0f);
          std::memcpy(a.data() + i * 4, &v, 4);
        }
        b = a;
        float z[8];
        for (float& v : z) v = u(rng);
        if (m % 13 == 0) z[m % 8] = std::numeric_limits<float>::quiet_NaN();
        DepthStencilState st;
        st.depthTestEnable = variant < 6;
        st.depthWriteEnable = (variant & 1) != 0;
        st.depthCompareOp = VkCompareOp(op);
        DynamicValues dyn;
        DepthStencilOps o;
        o.state = &st;
        o.dynamic = &dyn;
        o.depthClamp = (variant & 2) != 0;
        o.viewportMinDepth = 0.2f;
        o.viewportMaxDepth = 0.8f;
        o.target = {a.data(), 24, VK_FORMAT_D32_SFLOAT, 4, true, false};
        const uint32_t pair = depthTestPair(depthFastPath(o), o, 1, 1, m, z, true);
        o.target.data = b.data();
        const uint32_t left = depthStencilQuadReference(o, 1, 1, m & 0xf, z, true);
        const uint32_t right = depthStencilQuadReference(o, 3, 1, m >> 4, z + 4, true);
        ASSERT_EQ(pair, left | right << 4) << "op " << op << " variant " << variant << " mask " << m;
        ASSERT_EQ(std::memcmp(a.data(), b.data(), a.size()), 0) << "op " << op << " variant " << variant << " mask " << m;
      }
    }
  }
}

}  // namespace
}  // namespace softvk
