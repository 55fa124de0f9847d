#include "softvk/pipeline/output_merger.hpp"

#include "softvk/pipeline/blend.hpp"
#include "softvk/pipeline/format.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace softvk {

void writeColor(const OutputMergerOps& ops, uint32_t index, int32_t x, int32_t y, const Vec4<float>& src) {
  const ColorTarget& t = ops.color[index];
  if (t.data == nullptr) return;
  const VkPipelineColorBlendAttachmentState& st = ops.blend->attachments[index];
  const VkColorComponentFlags writeMask = st.colorWriteMask;
  if (writeMask == 0) return;
  std::byte* texel = t.data + static_cast<size_t>(y) * t.rowPitch + static_cast<size_t>(x) * t.texelBytes;
  const bool needDst = st.blendEnable || writeMask != 0xf;
  Vec4<float> out = src;
  if (needDst) {
    const Vec4<float> dst = loadColor(t.format, texel);
    if (st.blendEnable) {
      const auto& constants = ops.dynamicBlendConstants ? ops.dynamic->blendConstants : ops.blend->blendConstants;
      const bool clampInputs = formatInfo(t.format).numeric != NumericType::Sfloat;
      out = blend(st, src, dst, constants, clampInputs);
    }
    for (int c = 0; c < 4; ++c) {
      if (!(writeMask & (1u << c))) out[c] = dst[c];
    }
  }
  storeColor(t.format, texel, out);
}

namespace {

// ---------------------------------------------------------------------------
// Fast path: 8-bit UNORM RGBA/BGRA attachments with every channel written,
// blended or not. The whole quad is processed channel by channel on Quad
// lanes, with the blend factors chosen once per quad; the arithmetic is the
// reference's (writeColor, blend, storeColor) operation for operation, so
// the results are bit-identical (tests/pipeline/blend_test.cpp compares the
// two on random inputs for every factor and op).

const std::array<float, 256>& unorm8ToFloat() {
  static const std::array<float, 256> table = [] {
    std::array<float, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) t[i] = unormToFloat(i, 8);
    return t;
  }();
  return table;
}

inline Quad saturateQuad(const Quad& q) {
  Quad r;
  for (int l = 0; l < 4; ++l) r[l] = clamp(q[l], 0.0f, 1.0f);
  return r;
}

inline Quad factorQuad(VkBlendFactor f, int c, const Vec4<Quad>& s, const Vec4<Quad>& d, const std::array<float, 4>& k) {
  switch (f) {
    case VK_BLEND_FACTOR_ZERO: return Quad(0.0f);
    case VK_BLEND_FACTOR_ONE: return Quad(1.0f);
    case VK_BLEND_FACTOR_SRC_COLOR: return s[c];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR: return Quad(1.0f) - s[c];
    case VK_BLEND_FACTOR_DST_COLOR: return d[c];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR: return Quad(1.0f) - d[c];
    case VK_BLEND_FACTOR_SRC_ALPHA: return s.w;
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA: return Quad(1.0f) - s.w;
    case VK_BLEND_FACTOR_DST_ALPHA: return d.w;
    case VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA: return Quad(1.0f) - d.w;
    case VK_BLEND_FACTOR_CONSTANT_COLOR: return Quad(k[static_cast<size_t>(c)]);
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR: return Quad(1.0f - k[static_cast<size_t>(c)]);
    case VK_BLEND_FACTOR_CONSTANT_ALPHA: return Quad(k[3]);
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA: return Quad(1.0f - k[3]);
    case VK_BLEND_FACTOR_SRC_ALPHA_SATURATE: {
      if (c == 3) return Quad(1.0f);
      Quad r;
      for (int l = 0; l < 4; ++l) r[l] = std::min(s.w[l], 1.0f - d.w[l]);
      return r;
    }
    default: return Quad(0.0f);
  }
}

inline Quad opQuad(VkBlendOp op, const Quad& s, const Quad& sf, const Quad& d, const Quad& df) {
  Quad r;
  switch (op) {
    case VK_BLEND_OP_ADD: return s * sf + d * df;
    case VK_BLEND_OP_SUBTRACT: return s * sf - d * df;
    case VK_BLEND_OP_REVERSE_SUBTRACT: return d * df - s * sf;
    case VK_BLEND_OP_MIN:
      for (int l = 0; l < 4; ++l) r[l] = std::min(s[l], d[l]);
      return r;
    case VK_BLEND_OP_MAX:
      for (int l = 0; l < 4; ++l) r[l] = std::max(s[l], d[l]);
      return r;
    default: return s;
  }
}

bool fastUnorm8(const ColorTarget& t, const VkPipelineColorBlendAttachmentState& st) {
  return (t.format == VK_FORMAT_R8G8B8A8_UNORM || t.format == VK_FORMAT_B8G8R8A8_UNORM) && st.colorWriteMask == 0xf;
}

[[gnu::flatten]] void writeQuadUnorm8(const OutputMergerOps& ops, uint32_t index, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>& src) {
  const ColorTarget& t = ops.color[index];
  const VkPipelineColorBlendAttachmentState& st = ops.blend->attachments[index];
  const bool bgra = t.format == VK_FORMAT_B8G8R8A8_UNORM;
  auto texel = [&](int l) {
    return t.data + static_cast<size_t>(y + (l >> 1)) * t.rowPitch + static_cast<size_t>(x + (l & 1)) * 4;
  };
  Vec4<Quad> out = src;
  if (st.blendEnable) {
    const float* table = unorm8ToFloat().data();
    Vec4<Quad> d{Quad(0.0f), Quad(0.0f), Quad(0.0f), Quad(0.0f)};
    for (int l = 0; l < 4; ++l) {
      if (!(mask & (1u << l))) continue;
      uint8_t b[4];
      std::memcpy(b, texel(l), 4);
      d.x[l] = table[b[bgra ? 2 : 0]];
      d.y[l] = table[b[1]];
      d.z[l] = table[b[bgra ? 0 : 2]];
      d.w[l] = table[b[3]];
    }
    const Vec4<Quad> s{saturateQuad(src.x), saturateQuad(src.y), saturateQuad(src.z), saturateQuad(src.w)};
    std::array<float, 4> k = ops.dynamicBlendConstants ? ops.dynamic->blendConstants : ops.blend->blendConstants;
    for (float& v : k) v = std::clamp(v, 0.0f, 1.0f);
    for (int c = 0; c < 3; ++c) {
      out[c] = opQuad(st.colorBlendOp, s[c], factorQuad(st.srcColorBlendFactor, c, s, d, k), d[c],
                      factorQuad(st.dstColorBlendFactor, c, s, d, k));
    }
    out.w = opQuad(st.alphaBlendOp, s.w, factorQuad(st.srcAlphaBlendFactor, 3, s, d, k), d.w,
                   factorQuad(st.dstAlphaBlendFactor, 3, s, d, k));
  }
  // Convert all 16 values at once (toUnorm8, written branch-free so it
  // vectorizes): texel bytes per lane, in memory order.
  if (bgra) std::swap(out.x, out.z);
  alignas(16) uint8_t bytes[4][4];
  for (int c = 0; c < 4; ++c) {
    for (int l = 0; l < 4; ++l) {
      const float v = out[c][l];
      const float f = v > 0.0f ? (v < 1.0f ? v : 1.0f) : 0.0f;  // NaN -> 0
      bytes[l][c] = static_cast<uint8_t>(std::nearbyint(static_cast<double>(f) * 255.0));
    }
  }
  if (mask == 0xf) {
    std::memcpy(texel(0), bytes[0], 8);
    std::memcpy(texel(2), bytes[2], 8);
    return;
  }
  for (int l = 0; l < 4; ++l) {
    if (mask & (1u << l)) std::memcpy(texel(l), bytes[l], 4);
  }
}

}  // namespace

void writeQuad(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors) {
  if (ops.colorCount == 1 && ops.color[0].data != nullptr && fastUnorm8(ops.color[0], ops.blend->attachments[0])) {
    writeQuadUnorm8(ops, 0, x, y, mask, colors[0]);
    return;
  }
  writeQuadReference(ops, x, y, mask, colors);
}

void writeQuadReference(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors) {
  for (uint32_t i = 0; i < ops.colorCount; ++i) {
    for (uint32_t lane = 0; lane < 4; ++lane) {
      if (!(mask & (1u << lane))) continue;
      const int l = static_cast<int>(lane);
      writeColor(ops, i, x + static_cast<int32_t>(lane & 1u), y + static_cast<int32_t>(lane >> 1),
                 {colors[i].x[l], colors[i].y[l], colors[i].z[l], colors[i].w[l]});
    }
  }
}

}  // namespace softvk
