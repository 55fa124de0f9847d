#include "softvk/pipeline/depth_stencil.hpp"

#include <algorithm>
#include <cstring>

#include "softvk/pipeline/fast_paths.hpp"
#include "softvk/pipeline/format.hpp"

namespace softvk {

bool compare(VkCompareOp op, float ref, float stored) {
  switch (op) {
    case VK_COMPARE_OP_NEVER: return false;
    case VK_COMPARE_OP_LESS: return ref < stored;
    case VK_COMPARE_OP_EQUAL: return ref == stored;
    case VK_COMPARE_OP_LESS_OR_EQUAL: return ref <= stored;
    case VK_COMPARE_OP_GREATER: return ref > stored;
    case VK_COMPARE_OP_NOT_EQUAL: return ref != stored;
    case VK_COMPARE_OP_GREATER_OR_EQUAL: return ref >= stored;
    case VK_COMPARE_OP_ALWAYS: return true;
    default: return false;
  }
}

bool compareStencil(VkCompareOp op, uint32_t ref, uint32_t stored, uint32_t compareMask) {
  const float r = static_cast<float>(ref & compareMask), s = static_cast<float>(stored & compareMask);
  return compare(op, r, s);
}

uint8_t applyStencilOp(VkStencilOp op, uint8_t s, uint8_t ref) {
  switch (op) {
    case VK_STENCIL_OP_KEEP: return s;
    case VK_STENCIL_OP_ZERO: return 0;
    case VK_STENCIL_OP_REPLACE: return ref;
    case VK_STENCIL_OP_INCREMENT_AND_CLAMP: return s == 0xff ? s : static_cast<uint8_t>(s + 1);
    case VK_STENCIL_OP_DECREMENT_AND_CLAMP: return s == 0 ? s : static_cast<uint8_t>(s - 1);
    case VK_STENCIL_OP_INVERT: return static_cast<uint8_t>(~s);
    case VK_STENCIL_OP_INCREMENT_AND_WRAP: return static_cast<uint8_t>(s + 1);
    case VK_STENCIL_OP_DECREMENT_AND_WRAP: return static_cast<uint8_t>(s - 1);
    default: return s;
  }
}

uint32_t depthStencilQuad(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z,
                          bool frontFacing) {
  if (ops.target.data == nullptr) return mask;
  return depthTestQuad(depthFastPath(ops), ops, x, y, mask, z, frontFacing);
}

uint32_t depthStencilQuadReference(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z,
                                   bool frontFacing) {
  const DepthStencilTarget& t = ops.target;
  if (t.data == nullptr) return mask;
  const DepthStencilState& st = *ops.state;
  const FormatInfo& info = formatInfo(t.format);
  const bool depthTest = st.depthTestEnable && info.hasDepth && t.depthAttached;
  const bool stencilTest = st.stencilTestEnable && info.hasStencil && t.stencilAttached;
  if (!depthTest && !stencilTest) return mask;
  const VkStencilOpState& so = frontFacing ? st.front : st.back;
  const int face = frontFacing ? 0 : 1;
  const DynamicValues& dyn = *ops.dynamic;
  const uint8_t ref = static_cast<uint8_t>(dyn.stencilReference[face]);
  uint32_t pass = 0;
  for (uint32_t lane = 0; lane < 4; ++lane) {
    if (!(mask & (1u << lane))) continue;
    std::byte* texel = texelAddress(t, x + static_cast<int32_t>(lane & 1u), y + static_cast<int32_t>(lane >> 1));
    bool stencilPass = true;
    uint8_t stencil = 0;
    if (stencilTest) {
      stencil = loadStencil(t.format, texel);
      stencilPass = compareStencil(so.compareOp, ref, stencil, dyn.stencilCompareMask[face]);
    }
    bool depthPass = true;
    float zq = 0.0f;
    if (depthTest && stencilPass) {
      zq = quantizeDepth(t.format, fragmentDepth(ops, z[lane]));
      depthPass = compare(st.depthCompareOp, zq, loadDepth(t.format, texel));
    }
    if (stencilTest) {
      const VkStencilOp op = !stencilPass ? so.failOp : !depthPass ? so.depthFailOp : so.passOp;
      const uint8_t updated = applyStencilOp(op, stencil, ref);
      const uint8_t wm = static_cast<uint8_t>(dyn.stencilWriteMask[face]);
      const uint8_t written = static_cast<uint8_t>((stencil & ~wm) | (updated & wm));
      if (written != stencil) storeStencil(t.format, texel, written);
    }
    if (stencilPass && depthPass) {
      pass |= 1u << lane;
      if (depthTest && st.depthWriteEnable) storeDepth(t.format, texel, zq);
    }
  }
  return pass;
}

}  // namespace softvk
