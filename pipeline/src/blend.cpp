#include "softvk/pipeline/blend.hpp"

#include <algorithm>

namespace softvk {

float blendFactor(VkBlendFactor f, int c, const Vec4<float>& s, const Vec4<float>& d, const std::array<float, 4>& k) {
  switch (f) {
    case VK_BLEND_FACTOR_ZERO: return 0.0f;
    case VK_BLEND_FACTOR_ONE: return 1.0f;
    case VK_BLEND_FACTOR_SRC_COLOR: return s[c];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR: return 1.0f - s[c];
    case VK_BLEND_FACTOR_DST_COLOR: return d[c];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR: return 1.0f - d[c];
    case VK_BLEND_FACTOR_SRC_ALPHA: return s.w;
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA: return 1.0f - s.w;
    case VK_BLEND_FACTOR_DST_ALPHA: return d.w;
    case VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA: return 1.0f - d.w;
    case VK_BLEND_FACTOR_CONSTANT_COLOR: return k[static_cast<size_t>(c)];
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR: return 1.0f - k[static_cast<size_t>(c)];
    case VK_BLEND_FACTOR_CONSTANT_ALPHA: return k[3];
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA: return 1.0f - k[3];
    case VK_BLEND_FACTOR_SRC_ALPHA_SATURATE: return c == 3 ? 1.0f : std::min(s.w, 1.0f - d.w);
    default: return 0.0f;
  }
}

float blendOp(VkBlendOp op, float s, float sf, float d, float df) {
  switch (op) {
    case VK_BLEND_OP_ADD: return s * sf + d * df;
    case VK_BLEND_OP_SUBTRACT: return s * sf - d * df;
    case VK_BLEND_OP_REVERSE_SUBTRACT: return d * df - s * sf;
    case VK_BLEND_OP_MIN: return std::min(s, d);  // factors are not applied
    case VK_BLEND_OP_MAX: return std::max(s, d);
    default: return s;
  }
}

Vec4<float> blend(const VkPipelineColorBlendAttachmentState& st, Vec4<float> s, Vec4<float> d,
                  std::array<float, 4> k, bool clampInputs) {
  if (clampInputs) {
    s = saturate(s);
    d = saturate(d);
    for (float& x : k) x = std::clamp(x, 0.0f, 1.0f);
  }
  Vec4<float> r;
  for (int c = 0; c < 3; ++c) {
    r[c] = blendOp(st.colorBlendOp, s[c], blendFactor(st.srcColorBlendFactor, c, s, d, k), d[c],
                   blendFactor(st.dstColorBlendFactor, c, s, d, k));
  }
  r.w = blendOp(st.alphaBlendOp, s.w, blendFactor(st.srcAlphaBlendFactor, 3, s, d, k), d.w,
                blendFactor(st.dstAlphaBlendFactor, 3, s, d, k));
  return r;
}

bool usesBlendConstants(VkBlendFactor f) {
  return f == VK_BLEND_FACTOR_CONSTANT_COLOR || f == VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR ||
         f == VK_BLEND_FACTOR_CONSTANT_ALPHA || f == VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA;
}

}  // namespace softvk
