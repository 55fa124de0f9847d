// Blending in double, straight from the spec's factor and op tables: the
// double reference executor's blend (reference.cpp) and the oracle the icd
// tests check pipeline/blend.cpp against. It shares no code with the
// pipeline.
#pragma once

#include <algorithm>
#include <array>

#include <vulkan/vulkan_core.h>

namespace softvk::reference {

using Color = std::array<double, 4>;

inline double factor(VkBlendFactor f, int c, const Color& s, const Color& d, const Color& k) {
  switch (f) {
    case VK_BLEND_FACTOR_ZERO: return 0;
    case VK_BLEND_FACTOR_ONE: return 1;
    case VK_BLEND_FACTOR_SRC_COLOR: return s[c];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR: return 1 - s[c];
    case VK_BLEND_FACTOR_DST_COLOR: return d[c];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR: return 1 - d[c];
    case VK_BLEND_FACTOR_SRC_ALPHA: return s[3];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA: return 1 - s[3];
    case VK_BLEND_FACTOR_DST_ALPHA: return d[3];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA: return 1 - d[3];
    case VK_BLEND_FACTOR_CONSTANT_COLOR: return k[c];
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR: return 1 - k[c];
    case VK_BLEND_FACTOR_CONSTANT_ALPHA: return k[3];
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA: return 1 - k[3];
    case VK_BLEND_FACTOR_SRC_ALPHA_SATURATE: return c == 3 ? 1 : std::min(s[3], 1 - d[3]);
    default: return 0;
  }
}

inline double op(VkBlendOp o, double s, double sf, double d, double df) {
  switch (o) {
    case VK_BLEND_OP_ADD: return s * sf + d * df;
    case VK_BLEND_OP_SUBTRACT: return s * sf - d * df;
    case VK_BLEND_OP_REVERSE_SUBTRACT: return d * df - s * sf;
    case VK_BLEND_OP_MIN: return std::min(s, d);
    case VK_BLEND_OP_MAX: return std::max(s, d);
    default: return s;
  }
}

inline Color blend(VkBlendFactor srcF, VkBlendFactor dstF, VkBlendOp o, VkBlendFactor srcA, VkBlendFactor dstA,
                   VkBlendOp oa, const Color& s, const Color& d, const Color& k) {
  Color r;
  for (int c = 0; c < 3; ++c) r[c] = op(o, s[c], factor(srcF, c, s, d, k), d[c], factor(dstF, c, s, d, k));
  r[3] = op(oa, s[3], factor(srcA, 3, s, d, k), d[3], factor(dstA, 3, s, d, k));
  return r;
}

}  // namespace softvk::reference
