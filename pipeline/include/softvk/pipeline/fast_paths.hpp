// Fast paths of the per-quad back end, inline so the fragment entry point
// (program.hpp) keeps a quad's values in registers from shader to memory.
// Each is chosen once per fragment job and is bit-identical to the general
// path it stands in for (depthStencilQuadReference, writeQuadReference);
// tests/pipeline compares them on random inputs.
//   - depth and stencil tests both off: every covered lane passes;
//   - D32_SFLOAT depth, test on, no stencil, an ordering compare op (the
//     quad on one register in AVX2 builds, masked loads and stores for a
//     partly covered one);
//   - one 8-bit UNORM RGBA/BGRA colour attachment, all channels written,
//     blended or not, with the "over" blend and blending off specialized
//     (AVX2 builds; SOFTVK_ARCH=x86-64-v3 is the default).
#pragma once

#include <algorithm>
#include <array>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "softvk/pipeline/depth_stencil.hpp"
#include "softvk/pipeline/output_merger.hpp"

namespace softvk {

#if defined(__AVX2__)
// A quad's four 32-bit texels (lanes TL, TR, BL, BR) from two rows, touching
// only the lanes in `mask`: masked loads and stores never access the other
// lanes' memory (which may lie past the image at its right or bottom edge).
inline __m128i quadLaneMask(uint32_t mask) {
  const __m128i bits = _mm_setr_epi32(1, 2, 4, 8);
  return _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(static_cast<int32_t>(mask)), bits), bits);
}
inline __m128i loadQuad32(const std::byte* row0, const std::byte* row1, __m128i lanes) {
  const __m128i top = _mm_maskload_epi32(reinterpret_cast<const int*>(row0), _mm_unpacklo_epi64(lanes, _mm_setzero_si128()));
  const __m128i bottom = _mm_maskload_epi32(reinterpret_cast<const int*>(row1), _mm_unpackhi_epi64(lanes, _mm_setzero_si128()));
  return _mm_unpacklo_epi64(top, bottom);
}
inline void storeQuad32(std::byte* row0, std::byte* row1, __m128i lanes, __m128i value) {
  _mm_maskstore_epi32(reinterpret_cast<int*>(row0), _mm_unpacklo_epi64(lanes, _mm_setzero_si128()), value);
  _mm_maskstore_epi32(reinterpret_cast<int*>(row1), _mm_unpackhi_epi64(lanes, _mm_setzero_si128()), _mm_unpackhi_epi64(value, value));
}
#endif

// ------------------------------------------------------------------ depth --

// Off: neither the depth nor the stencil test is enabled, so every covered
// lane passes and nothing is written.
enum class DepthFastPath : uint8_t { None, Off, Less, LessOrEqual, Greater, GreaterOrEqual };

inline DepthFastPath depthFastPath(const DepthStencilOps& ops) {
  const DepthStencilTarget& t = ops.target;
  if (!ops.state->depthTestEnable && !ops.state->stencilTestEnable) return DepthFastPath::Off;
  if (t.data == nullptr || t.format != VK_FORMAT_D32_SFLOAT || !t.depthAttached || !ops.state->depthTestEnable) {
    return DepthFastPath::None;
  }
  switch (ops.state->depthCompareOp) {
    case VK_COMPARE_OP_LESS: return DepthFastPath::Less;
    case VK_COMPARE_OP_LESS_OR_EQUAL: return DepthFastPath::LessOrEqual;
    case VK_COMPARE_OP_GREATER: return DepthFastPath::Greater;
    case VK_COMPARE_OP_GREATER_OR_EQUAL: return DepthFastPath::GreaterOrEqual;
    default: return DepthFastPath::None;
  }
}

template <DepthFastPath kOp>
inline uint32_t depthQuadD32(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z) {
  const DepthStencilTarget& t = ops.target;
  const bool write = ops.state->depthWriteEnable;
#if defined(__AVX2__)
  {  // the quad on one register: the same clamps and compares, lane for lane
    std::byte* row0 = t.data + static_cast<size_t>(y) * t.rowPitch + static_cast<size_t>(x) * 4;
    std::byte* row1 = row0 + t.rowPitch;
    const bool whole = mask == 0xf;  // else only the covered lanes' texels are touched (masked loads and stores)
    const __m128i lanes = quadLaneMask(mask);
    __m128 zq = _mm_loadu_ps(z);
    auto clamp = [](__m128 v, __m128 lo, __m128 hi) {  // std::clamp(v, lo, hi): v < lo ? lo : hi < v ? hi : v
      v = _mm_blendv_ps(v, lo, _mm_cmp_ps(v, lo, _CMP_LT_OQ));
      return _mm_blendv_ps(v, hi, _mm_cmp_ps(hi, v, _CMP_LT_OQ));
    };
    zq = clamp(zq, _mm_setzero_ps(), _mm_set1_ps(1.0f));
    if (ops.depthClamp) {
      zq = clamp(zq, _mm_set1_ps(std::min(ops.viewportMinDepth, ops.viewportMaxDepth)),
                 _mm_set1_ps(std::max(ops.viewportMinDepth, ops.viewportMaxDepth)));
    }
    const __m128 stored = _mm_castsi128_ps(
        whole ? _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row0)), _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row1)))
              : loadQuad32(row0, row1, lanes));
    __m128 ok;
    if constexpr (kOp == DepthFastPath::Less) ok = _mm_cmp_ps(zq, stored, _CMP_LT_OQ);
    else if constexpr (kOp == DepthFastPath::LessOrEqual) ok = _mm_cmp_ps(zq, stored, _CMP_LE_OQ);
    else if constexpr (kOp == DepthFastPath::Greater) ok = _mm_cmp_ps(zq, stored, _CMP_GT_OQ);
    else ok = _mm_cmp_ps(zq, stored, _CMP_GE_OQ);
    const __m128i passLanes = _mm_and_si128(_mm_castps_si128(ok), lanes);
    const uint32_t pass = static_cast<uint32_t>(_mm_movemask_ps(_mm_castsi128_ps(passLanes)));
    if (write && pass != 0) {
      if (whole) {
        const __m128i merged = _mm_castps_si128(_mm_blendv_ps(stored, zq, ok));
        _mm_storel_epi64(reinterpret_cast<__m128i*>(row0), merged);
        _mm_storel_epi64(reinterpret_cast<__m128i*>(row1), _mm_unpackhi_epi64(merged, merged));
      } else {
        storeQuad32(row0, row1, passLanes, _mm_castps_si128(zq));
      }
    }
    return pass;
  }
#endif
  uint32_t pass = 0;
  for (uint32_t lane = 0; lane < 4; ++lane) {
    if (!(mask & (1u << lane))) continue;
    std::byte* texel = t.data + static_cast<size_t>(y + static_cast<int32_t>(lane >> 1)) * t.rowPitch +
                       static_cast<size_t>(x + static_cast<int32_t>(lane & 1u)) * 4;
    const float zq = fragmentDepth(ops, z[lane]);
    float stored;
    std::memcpy(&stored, texel, 4);
    bool ok;
    if constexpr (kOp == DepthFastPath::Less) ok = zq < stored;
    else if constexpr (kOp == DepthFastPath::LessOrEqual) ok = zq <= stored;
    else if constexpr (kOp == DepthFastPath::Greater) ok = zq > stored;
    else ok = zq >= stored;
    if (ok) {
      pass |= 1u << lane;
      if (write) std::memcpy(texel, &zq, 4);
    }
  }
  return pass;
}

// depthStencilQuad with the fast path already chosen.
inline uint32_t depthTestQuad(DepthFastPath path, const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z,
                              bool frontFacing) {
  switch (path) {
    case DepthFastPath::Off: return mask;
    case DepthFastPath::Less: return depthQuadD32<DepthFastPath::Less>(ops, x, y, mask, z);
    case DepthFastPath::LessOrEqual: return depthQuadD32<DepthFastPath::LessOrEqual>(ops, x, y, mask, z);
    case DepthFastPath::Greater: return depthQuadD32<DepthFastPath::Greater>(ops, x, y, mask, z);
    case DepthFastPath::GreaterOrEqual: return depthQuadD32<DepthFastPath::GreaterOrEqual>(ops, x, y, mask, z);
    case DepthFastPath::None: break;
  }
  return depthStencilQuadReference(ops, x, y, mask, z, frontFacing);
}

// ----------------------------------------------------------------- colour --

// Rgba8/Bgra8: one 8-bit UNORM attachment, blended with any factors and ops
// (chosen per quad) or not blended; the *Over paths are the usual "over"
// blend (colour SRC_ALPHA, ONE_MINUS_SRC_ALPHA, ADD; alpha ONE or SRC_ALPHA,
// ONE_MINUS_SRC_ALPHA, ADD) written out, and *Opaque is blending off.
enum class OutputFastPath : uint8_t { None, Rgba8, Bgra8, Rgba8Opaque, Bgra8Opaque, Rgba8Over, Bgra8Over };

inline bool isOverBlend(const VkPipelineColorBlendAttachmentState& a) {
  return a.srcColorBlendFactor == VK_BLEND_FACTOR_SRC_ALPHA && a.dstColorBlendFactor == VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA &&
         a.colorBlendOp == VK_BLEND_OP_ADD &&
         (a.srcAlphaBlendFactor == VK_BLEND_FACTOR_ONE || a.srcAlphaBlendFactor == VK_BLEND_FACTOR_SRC_ALPHA) &&
         a.dstAlphaBlendFactor == VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA && a.alphaBlendOp == VK_BLEND_OP_ADD;
}

inline OutputFastPath outputFastPath(const OutputMergerOps& ops) {
#if defined(__AVX2__)
  if (ops.colorCount != 1 || ops.color[0].data == nullptr || ops.blend->attachments[0].colorWriteMask != 0xf) {
    return OutputFastPath::None;
  }
  const VkPipelineColorBlendAttachmentState& a = ops.blend->attachments[0];
  const int kind = !a.blendEnable ? 1 : isOverBlend(a) ? 2 : 0;
  if (ops.color[0].format == VK_FORMAT_R8G8B8A8_UNORM) {
    return kind == 1 ? OutputFastPath::Rgba8Opaque : kind == 2 ? OutputFastPath::Rgba8Over : OutputFastPath::Rgba8;
  }
  if (ops.color[0].format == VK_FORMAT_B8G8R8A8_UNORM) {
    return kind == 1 ? OutputFastPath::Bgra8Opaque : kind == 2 ? OutputFastPath::Bgra8Over : OutputFastPath::Bgra8;
  }
#else
  (void)ops;
#endif
  return OutputFastPath::None;
}

#if defined(__AVX2__)
// One 128-bit register per channel holds the quad's four lanes; the blend
// factors are chosen once per quad. The arithmetic is the reference's
// (writeColor → blend → storeColor) operation for operation, with min/max
// operands ordered to match std::min/std::max, so the bytes are identical
// (tests/pipeline/blend_test.cpp: every factor pair and op, NaN included).
struct Channels {
  __m128 c[4];
};

inline __m128 saturate4(__m128 x) {  // clamp(x, 0, 1), NaN -> 0 (maxps returns the second operand on NaN)
  return _mm_min_ps(_mm_max_ps(x, _mm_setzero_ps()), _mm_set1_ps(1.0f));
}
inline __m128 stdMin(__m128 a, __m128 b) { return _mm_min_ps(b, a); }  // std::min(a, b) = b < a ? b : a
inline __m128 stdMax(__m128 a, __m128 b) { return _mm_max_ps(b, a); }  // std::max(a, b) = a < b ? b : a

inline __m128 factor(VkBlendFactor f, int c, const Channels& s, const Channels& d, const std::array<float, 4>& k) {
  const __m128 one = _mm_set1_ps(1.0f);
  switch (f) {
    case VK_BLEND_FACTOR_ZERO: return _mm_setzero_ps();
    case VK_BLEND_FACTOR_ONE: return one;
    case VK_BLEND_FACTOR_SRC_COLOR: return s.c[c];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR: return _mm_sub_ps(one, s.c[c]);
    case VK_BLEND_FACTOR_DST_COLOR: return d.c[c];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR: return _mm_sub_ps(one, d.c[c]);
    case VK_BLEND_FACTOR_SRC_ALPHA: return s.c[3];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA: return _mm_sub_ps(one, s.c[3]);
    case VK_BLEND_FACTOR_DST_ALPHA: return d.c[3];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA: return _mm_sub_ps(one, d.c[3]);
    case VK_BLEND_FACTOR_CONSTANT_COLOR: return _mm_set1_ps(k[static_cast<size_t>(c)]);
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR: return _mm_set1_ps(1.0f - k[static_cast<size_t>(c)]);
    case VK_BLEND_FACTOR_CONSTANT_ALPHA: return _mm_set1_ps(k[3]);
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA: return _mm_set1_ps(1.0f - k[3]);
    case VK_BLEND_FACTOR_SRC_ALPHA_SATURATE: return c == 3 ? one : stdMin(s.c[3], _mm_sub_ps(one, d.c[3]));
    default: return _mm_setzero_ps();
  }
}

inline __m128 blendOp(VkBlendOp op, __m128 s, __m128 sf, __m128 d, __m128 df) {
  switch (op) {
    case VK_BLEND_OP_ADD: return _mm_add_ps(_mm_mul_ps(s, sf), _mm_mul_ps(d, df));
    case VK_BLEND_OP_SUBTRACT: return _mm_sub_ps(_mm_mul_ps(s, sf), _mm_mul_ps(d, df));
    case VK_BLEND_OP_REVERSE_SUBTRACT: return _mm_sub_ps(_mm_mul_ps(d, df), _mm_mul_ps(s, sf));
    case VK_BLEND_OP_MIN: return stdMin(s, d);
    case VK_BLEND_OP_MAX: return stdMax(s, d);
    default: return s;
  }
}

// floatToUnorm(v, 8) on four lanes: saturate, then the exact product v·255
// (in double) rounded to nearest even by the conversion itself (the
// default rounding mode, which all of softvk's float arithmetic assumes).
inline __m128i toUnorm8(__m128 v) {
  return _mm256_cvtpd_epi32(_mm256_mul_pd(_mm256_cvtps_pd(saturate4(v)), _mm256_set1_pd(255.0)));
}

// unormToFloat(v, 8) = v / 255.0f on four lanes: v · (1/255) in double
// rounded to float is the correctly rounded quotient for every v in
// [0, 255] (tests/pipeline/blend_test.cpp checks all 256), and cheaper than
// the division.
inline __m128 unorm8ToFloat(__m128i v) {
  return _mm256_cvtpd_ps(_mm256_mul_pd(_mm256_cvtepi32_pd(v), _mm256_set1_pd(1.0 / 255.0)));
}

enum class BlendKind : uint8_t { Opaque, Over, General };

template <bool kBgra, BlendKind kKind>
inline void writeQuadUnorm8(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>& src) {
  const ColorTarget& t = ops.color[0];
  const VkPipelineColorBlendAttachmentState& st = ops.blend->attachments[0];
  std::byte* row0 = t.data + static_cast<size_t>(y) * t.rowPitch + static_cast<size_t>(x) * 4;
  auto texel = [&](int l) { return row0 + static_cast<size_t>(l >> 1) * t.rowPitch + static_cast<size_t>(l & 1) * 4; };
  constexpr int kShift[4] = {kBgra ? 16 : 0, 8, kBgra ? 0 : 16, 24};  // bit position of channel c in a pixel word
  Channels s{{__m128(src.x.v), __m128(src.y.v), __m128(src.z.v), __m128(src.w.v)}};
  Channels out = s;
  if (kKind != BlendKind::Opaque && st.blendEnable) {
    __m128i pixels;
    if (mask == 0xf) {
      pixels = _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(texel(0))),
                                  _mm_loadl_epi64(reinterpret_cast<const __m128i*>(texel(2))));
    } else {
      pixels = loadQuad32(texel(0), texel(2), quadLaneMask(mask));
    }
    Channels d;
    const __m128i byteMask = _mm_set1_epi32(0xff);
    d.c[0] = unorm8ToFloat(_mm_and_si128(_mm_srli_epi32(pixels, kShift[0]), byteMask));
    d.c[1] = unorm8ToFloat(_mm_and_si128(_mm_srli_epi32(pixels, kShift[1]), byteMask));
    d.c[2] = unorm8ToFloat(_mm_and_si128(_mm_srli_epi32(pixels, kShift[2]), byteMask));
    d.c[3] = unorm8ToFloat(_mm_srli_epi32(pixels, 24));
    for (__m128& v : s.c) v = saturate4(v);
    if constexpr (kKind == BlendKind::Over) {
      // blendOp(ADD, s, SRC_ALPHA, d, ONE_MINUS_SRC_ALPHA) and, for alpha,
      // the source factor ONE (s·1 = s exactly) or SRC_ALPHA.
      const __m128 one = _mm_set1_ps(1.0f);
      const __m128 invA = _mm_sub_ps(one, s.c[3]);
      for (int c = 0; c < 3; ++c) out.c[c] = _mm_add_ps(_mm_mul_ps(s.c[c], s.c[3]), _mm_mul_ps(d.c[c], invA));
      const __m128 srcAlpha = st.srcAlphaBlendFactor == VK_BLEND_FACTOR_ONE ? s.c[3] : _mm_mul_ps(s.c[3], s.c[3]);
      out.c[3] = _mm_add_ps(srcAlpha, _mm_mul_ps(d.c[3], invA));
    } else {
      std::array<float, 4> k = ops.dynamicBlendConstants ? ops.dynamic->blendConstants : ops.blend->blendConstants;
      for (float& v : k) v = std::clamp(v, 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c) {
        out.c[c] = blendOp(st.colorBlendOp, s.c[c], factor(st.srcColorBlendFactor, c, s, d, k), d.c[c],
                           factor(st.dstColorBlendFactor, c, s, d, k));
      }
      out.c[3] = blendOp(st.alphaBlendOp, s.c[3], factor(st.srcAlphaBlendFactor, 3, s, d, k), d.c[3],
                         factor(st.dstAlphaBlendFactor, 3, s, d, k));
    }
  }
  __m128i words = _mm_slli_epi32(toUnorm8(out.c[0]), kShift[0]);
  words = _mm_or_si128(words, _mm_slli_epi32(toUnorm8(out.c[1]), kShift[1]));
  words = _mm_or_si128(words, _mm_slli_epi32(toUnorm8(out.c[2]), kShift[2]));
  words = _mm_or_si128(words, _mm_slli_epi32(toUnorm8(out.c[3]), kShift[3]));
  if (mask == 0xf) {
    _mm_storel_epi64(reinterpret_cast<__m128i*>(texel(0)), words);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(texel(2)), _mm_unpackhi_epi64(words, words));
    return;
  }
  storeQuad32(texel(0), texel(2), quadLaneMask(mask), words);
}
#endif  // __AVX2__

// True when the output merger writes nothing for any fragment: no colour
// attachment with memory and a non-zero write mask (depth-only passes,
// depth pre-passes). Fragment shading can then be skipped: a softvk fragment
// stage has no effect beyond its outputs and discard.
inline bool writesNoColor(const OutputMergerOps& ops) {
  for (uint32_t i = 0; i < ops.colorCount; ++i) {
    if (ops.color[i].data != nullptr && ops.blend->attachments[i].colorWriteMask != 0) return false;
  }
  return true;
}

// writeQuad with the fast path already chosen.
inline void writeQuadWith(OutputFastPath path, const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors) {
#if defined(__AVX2__)
  switch (path) {
    case OutputFastPath::Rgba8: return writeQuadUnorm8<false, BlendKind::General>(ops, x, y, mask, colors[0]);
    case OutputFastPath::Bgra8: return writeQuadUnorm8<true, BlendKind::General>(ops, x, y, mask, colors[0]);
    case OutputFastPath::Rgba8Opaque: return writeQuadUnorm8<false, BlendKind::Opaque>(ops, x, y, mask, colors[0]);
    case OutputFastPath::Bgra8Opaque: return writeQuadUnorm8<true, BlendKind::Opaque>(ops, x, y, mask, colors[0]);
    case OutputFastPath::Rgba8Over: return writeQuadUnorm8<false, BlendKind::Over>(ops, x, y, mask, colors[0]);
    case OutputFastPath::Bgra8Over: return writeQuadUnorm8<true, BlendKind::Over>(ops, x, y, mask, colors[0]);
    case OutputFastPath::None: break;
  }
#else
  (void)path;
#endif
  writeQuadReference(ops, x, y, mask, colors);
}

}  // namespace softvk
