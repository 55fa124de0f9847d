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
// The depth and colour paths also take two horizontally adjacent quads at
// once on 256-bit registers (depthTestPair, writePairWith), which the
// fragment entry uses for the pairs of quads it shades side by side in a row.
#pragma once

#include <algorithm>
#include <array>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#if !defined(__FMA__)
#error "softvk's AVX2 paths also use FMA: build for x86-64-v3 or later (SOFTVK_ARCH)"
#endif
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

// The same operations on a quad (__m128, lanes TL, TR, BL, BR) or on two
// horizontally adjacent quads (__m256: the left quad's four lanes, then the
// right one's, whose top-left pixel is at x + 2). Float +, -, * are the
// vector extensions' (addps, subps, mulps); min/max keep SSE's operand order.
inline __m128 vmin(__m128 a, __m128 b) { return _mm_min_ps(a, b); }
inline __m256 vmin(__m256 a, __m256 b) { return _mm256_min_ps(a, b); }
inline __m128 vmax(__m128 a, __m128 b) { return _mm_max_ps(a, b); }
inline __m256 vmax(__m256 a, __m256 b) { return _mm256_max_ps(a, b); }
template <int kPredicate> __m128 vcmp(__m128 a, __m128 b) { return _mm_cmp_ps(a, b, kPredicate); }
template <int kPredicate> __m256 vcmp(__m256 a, __m256 b) { return _mm256_cmp_ps(a, b, kPredicate); }
inline __m128 vblend(__m128 a, __m128 b, __m128 m) { return _mm_blendv_ps(a, b, m); }
inline __m256 vblend(__m256 a, __m256 b, __m256 m) { return _mm256_blendv_ps(a, b, m); }
inline uint32_t laneBits(__m128 m) { return static_cast<uint32_t>(_mm_movemask_ps(m)); }
inline uint32_t laneBits(__m256 m) { return static_cast<uint32_t>(_mm256_movemask_ps(m)); }
inline __m128i asInt(__m128 a) { return _mm_castps_si128(a); }
inline __m256i asInt(__m256 a) { return _mm256_castps_si256(a); }
inline __m128 asFloat(__m128i a) { return _mm_castsi128_ps(a); }
inline __m256 asFloat(__m256i a) { return _mm256_castsi256_ps(a); }
inline __m128i vand(__m128i a, __m128i b) { return _mm_and_si128(a, b); }
inline __m256i vand(__m256i a, __m256i b) { return _mm256_and_si256(a, b); }
inline __m128i vor(__m128i a, __m128i b) { return _mm_or_si128(a, b); }
inline __m256i vor(__m256i a, __m256i b) { return _mm256_or_si256(a, b); }
inline __m128i shiftLeft(__m128i a, int n) { return _mm_slli_epi32(a, n); }
inline __m256i shiftLeft(__m256i a, int n) { return _mm256_slli_epi32(a, n); }
inline __m128i shiftRight(__m128i a, int n) { return _mm_srli_epi32(a, n); }
inline __m256i shiftRight(__m256i a, int n) { return _mm256_srli_epi32(a, n); }
inline __m128 floorOf(__m128 x) { return _mm_floor_ps(x); }
inline __m256 floorOf(__m256 x) { return _mm256_floor_ps(x); }
inline __m128i truncated(__m128 x) { return _mm_cvttps_epi32(x); }
inline __m256i truncated(__m256 x) { return _mm256_cvttps_epi32(x); }
inline __m128i imin(__m128i a, __m128i b) { return _mm_min_epi32(a, b); }
inline __m256i imin(__m256i a, __m256i b) { return _mm256_min_epi32(a, b); }
inline __m128i imax(__m128i a, __m128i b) { return _mm_max_epi32(a, b); }
inline __m256i imax(__m256i a, __m256i b) { return _mm256_max_epi32(a, b); }
inline __m128i iadd(__m128i a, __m128i b) { return _mm_add_epi32(a, b); }
inline __m256i iadd(__m256i a, __m256i b) { return _mm256_add_epi32(a, b); }
inline __m128i imul(__m128i a, __m128i b) { return _mm_mullo_epi32(a, b); }
inline __m256i imul(__m256i a, __m256i b) { return _mm256_mullo_epi32(a, b); }
inline __m128 gatherFloats(const float* base, __m128i offsets) { return _mm_i32gather_ps(base, offsets, 1); }
inline __m256 gatherFloats(const float* base, __m256i offsets) { return _mm256_i32gather_ps(base, offsets, 1); }

// Where the lanes are in memory: rows y and y + 1 of a 32-bit-per-texel
// target. Unless `whole`, only the lanes set in `lanes` are read or written.
struct QuadRows {
  using F = __m128;
  using I = __m128i;
  struct Channels {
    F c[4];
  };
  static constexpr uint32_t kWhole = 0xf;
  static F splat(float s) { return _mm_set1_ps(s); }
  static I splatInt(int32_t s) { return _mm_set1_epi32(s); }
  static I lanes(uint32_t mask) { return quadLaneMask(mask); }
  static F loadDepths(const float* z) { return _mm_loadu_ps(z); }
  static I load(const std::byte* row0, const std::byte* row1, bool whole, I lanes) {
    if (!whole) return loadQuad32(row0, row1, lanes);
    return _mm_unpacklo_epi64(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(row0)), _mm_loadl_epi64(reinterpret_cast<const __m128i*>(row1)));
  }
  static void store(std::byte* row0, std::byte* row1, bool whole, I lanes, I v) {
    if (!whole) return storeQuad32(row0, row1, lanes, v);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(row0), v);
    _mm_storel_epi64(reinterpret_cast<__m128i*>(row1), _mm_unpackhi_epi64(v, v));
  }
};

struct PairRows {
  using F = __m256;
  using I = __m256i;
  struct Channels {
    F c[4];
  };
  static constexpr uint32_t kWhole = 0xff;
  static F splat(float s) { return _mm256_set1_ps(s); }
  static I splatInt(int32_t s) { return _mm256_set1_epi32(s); }
  static I lanes(uint32_t mask) {
    const __m256i bits = _mm256_setr_epi32(1, 2, 4, 8, 16, 32, 64, 128);
    return _mm256_cmpeq_epi32(_mm256_and_si256(_mm256_set1_epi32(static_cast<int32_t>(mask)), bits), bits);
  }
  static F loadDepths(const float* z) { return _mm256_loadu_ps(z); }
  // A row holds the left quad's two lanes, then the right one's.
  static I fromRows(__m128i row0, __m128i row1) {
    return _mm256_set_m128i(_mm_unpackhi_epi64(row0, row1), _mm_unpacklo_epi64(row0, row1));
  }
  static __m128i row(I v, int r) {
    const __m128i left = _mm256_castsi256_si128(v), right = _mm256_extracti128_si256(v, 1);
    return r == 0 ? _mm_unpacklo_epi64(left, right) : _mm_unpackhi_epi64(left, right);
  }
  static I load(const std::byte* row0, const std::byte* row1, bool whole, I lanes) {
    if (!whole) {
      return fromRows(_mm_maskload_epi32(reinterpret_cast<const int*>(row0), row(lanes, 0)),
                      _mm_maskload_epi32(reinterpret_cast<const int*>(row1), row(lanes, 1)));
    }
    return fromRows(_mm_loadu_si128(reinterpret_cast<const __m128i*>(row0)), _mm_loadu_si128(reinterpret_cast<const __m128i*>(row1)));
  }
  static void store(std::byte* row0, std::byte* row1, bool whole, I lanes, I v) {
    if (!whole) {
      _mm_maskstore_epi32(reinterpret_cast<int*>(row0), row(lanes, 0), row(v, 0));
      _mm_maskstore_epi32(reinterpret_cast<int*>(row1), row(lanes, 1), row(v, 1));
      return;
    }
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row0), row(v, 0));
    _mm_storeu_si128(reinterpret_cast<__m128i*>(row1), row(v, 1));
  }
};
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

#if defined(__AVX2__)
// The lanes of Rows on registers: the same clamps and compares as the
// per-lane loop below, lane for lane.
template <DepthFastPath kOp, class Rows>
inline uint32_t depthLanesD32(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z) {
  using F = typename Rows::F;
  const DepthStencilTarget& t = ops.target;
  std::byte* row0 = texelAddress<4>(t, x, y);
  std::byte* row1 = row0 + t.rowPitch;
  const bool whole = mask == Rows::kWhole;
  const auto lanes = Rows::lanes(mask);
  auto clamp = [](F v, F lo, F hi) {  // std::clamp(v, lo, hi): v < lo ? lo : hi < v ? hi : v
    v = vblend(v, lo, vcmp<_CMP_LT_OQ>(v, lo));
    return vblend(v, hi, vcmp<_CMP_LT_OQ>(hi, v));
  };
  F zq = clamp(Rows::loadDepths(z), Rows::splat(0.0f), Rows::splat(1.0f));
  if (ops.depthClamp) {
    zq = clamp(zq, Rows::splat(std::min(ops.viewportMinDepth, ops.viewportMaxDepth)), Rows::splat(std::max(ops.viewportMinDepth, ops.viewportMaxDepth)));
  }
  const F stored = asFloat(Rows::load(row0, row1, whole, lanes));
  F ok;
  if constexpr (kOp == DepthFastPath::Less) ok = vcmp<_CMP_LT_OQ>(zq, stored);
  else if constexpr (kOp == DepthFastPath::LessOrEqual) ok = vcmp<_CMP_LE_OQ>(zq, stored);
  else if constexpr (kOp == DepthFastPath::Greater) ok = vcmp<_CMP_GT_OQ>(zq, stored);
  else ok = vcmp<_CMP_GE_OQ>(zq, stored);
  const auto passLanes = vand(asInt(ok), lanes);
  const uint32_t pass = laneBits(asFloat(passLanes));
  if (ops.state->depthWriteEnable && pass != 0) {
    // Whole: every texel rewritten, the failing lanes with what they held;
    // else the passing lanes only.
    Rows::store(row0, row1, whole, passLanes, asInt(whole ? vblend(stored, zq, ok) : zq));
  }
  return pass;
}
#endif

template <DepthFastPath kOp>
inline uint32_t depthQuadD32(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z) {
#if defined(__AVX2__)
  return depthLanesD32<kOp, QuadRows>(ops, x, y, mask, z);
#else
  const DepthStencilTarget& t = ops.target;
  const bool write = ops.state->depthWriteEnable;
  uint32_t pass = 0;
  for (uint32_t lane = 0; lane < 4; ++lane) {
    if (!(mask & (1u << lane))) continue;
    std::byte* texel = texelAddress<4>(t, x + static_cast<int32_t>(lane & 1u), y + static_cast<int32_t>(lane >> 1));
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
#endif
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

// The same on two horizontally adjacent quads (the second's top-left pixel at
// x + 2): `mask` and the result hold the left quad's lanes in bits 0-3 and the
// right one's in bits 4-7, `z` their eight depths in that order. They are
// distinct pixels, so testing them together gives what two quad tests give.
inline uint32_t depthTestPair(DepthFastPath path, const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z,
                              bool frontFacing) {
#if defined(__AVX2__)
  switch (path) {
    case DepthFastPath::Off: return mask;
    case DepthFastPath::Less: return depthLanesD32<DepthFastPath::Less, PairRows>(ops, x, y, mask, z);
    case DepthFastPath::LessOrEqual: return depthLanesD32<DepthFastPath::LessOrEqual, PairRows>(ops, x, y, mask, z);
    case DepthFastPath::Greater: return depthLanesD32<DepthFastPath::Greater, PairRows>(ops, x, y, mask, z);
    case DepthFastPath::GreaterOrEqual: return depthLanesD32<DepthFastPath::GreaterOrEqual, PairRows>(ops, x, y, mask, z);
    case DepthFastPath::None: break;
  }
#endif
  const uint32_t left = (mask & 0xf) != 0 ? depthTestQuad(path, ops, x, y, mask & 0xf, z, frontFacing) : 0;
  const uint32_t right = (mask >> 4) != 0 ? depthTestQuad(path, ops, x + 2, y, mask >> 4, z + 4, frontFacing) : 0;
  return left | right << 4;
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
// One register per channel holds the lanes (QuadRows or PairRows); the
// blend factors are chosen once per quad or pair. The arithmetic is the
// reference's (writeColor → blend → storeColor) operation for operation,
// with min/max operands ordered to match std::min/std::max, so the bytes are
// identical (tests/pipeline/blend_test.cpp: every factor pair and op, NaN
// included).
// clamp(x, 0, 1), NaN -> 0 (maxps returns the second operand on NaN)
inline __m128 clamp01(__m128 x) { return vmin(vmax(x, _mm_setzero_ps()), _mm_set1_ps(1.0f)); }
inline __m256 clamp01(__m256 x) { return vmin(vmax(x, _mm256_setzero_ps()), _mm256_set1_ps(1.0f)); }
// std::min(a, b) = b < a ? b : a; std::max(a, b) = a < b ? b : a
inline __m128 stdMin(__m128 a, __m128 b) { return vmin(b, a); }
inline __m256 stdMin(__m256 a, __m256 b) { return vmin(b, a); }
inline __m128 stdMax(__m128 a, __m128 b) { return vmax(b, a); }
inline __m256 stdMax(__m256 a, __m256 b) { return vmax(b, a); }

template <class Rows>
inline typename Rows::F factor(VkBlendFactor f, int c, const typename Rows::Channels& s, const typename Rows::Channels& d,
                               const std::array<float, 4>& k) {
  const typename Rows::F one = Rows::splat(1.0f);
  switch (f) {
    case VK_BLEND_FACTOR_ZERO: return Rows::splat(0.0f);
    case VK_BLEND_FACTOR_ONE: return one;
    case VK_BLEND_FACTOR_SRC_COLOR: return s.c[c];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR: return one - s.c[c];
    case VK_BLEND_FACTOR_DST_COLOR: return d.c[c];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR: return one - d.c[c];
    case VK_BLEND_FACTOR_SRC_ALPHA: return s.c[3];
    case VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA: return one - s.c[3];
    case VK_BLEND_FACTOR_DST_ALPHA: return d.c[3];
    case VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA: return one - d.c[3];
    case VK_BLEND_FACTOR_CONSTANT_COLOR: return Rows::splat(k[static_cast<size_t>(c)]);
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR: return Rows::splat(1.0f - k[static_cast<size_t>(c)]);
    case VK_BLEND_FACTOR_CONSTANT_ALPHA: return Rows::splat(k[3]);
    case VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA: return Rows::splat(1.0f - k[3]);
    case VK_BLEND_FACTOR_SRC_ALPHA_SATURATE: return c == 3 ? one : stdMin(s.c[3], one - d.c[3]);
    default: return Rows::splat(0.0f);
  }
}

template <class Rows>
inline typename Rows::F blendOp(VkBlendOp op, typename Rows::F s, typename Rows::F sf, typename Rows::F d, typename Rows::F df) {
  switch (op) {
    case VK_BLEND_OP_ADD: return s * sf + d * df;
    case VK_BLEND_OP_SUBTRACT: return s * sf - d * df;
    case VK_BLEND_OP_REVERSE_SUBTRACT: return d * df - s * sf;
    case VK_BLEND_OP_MIN: return stdMin(s, d);
    case VK_BLEND_OP_MAX: return stdMax(s, d);
    default: return s;
  }
}

// floatToUnorm(v, 8): saturate, then the exact product v·255 (in double)
// rounded to nearest even by the conversion itself (the default rounding
// mode, which all of softvk's float arithmetic assumes).
inline __m128i toUnorm8(__m128 v) {
  return _mm256_cvtpd_epi32(_mm256_mul_pd(_mm256_cvtps_pd(clamp01(v)), _mm256_set1_pd(255.0)));
}
inline __m256i toUnorm8(__m256 v) {
  return _mm256_set_m128i(toUnorm8(_mm256_extractf128_ps(v, 1)), toUnorm8(_mm256_castps256_ps128(v)));
}
// The same values on eight lanes with 512-bit conversions, for code
// compiled for x86-64-v4 only: the AVX-512 fragment entry's flatten inlines
// it there (kWide); anywhere else it must not be called.
[[gnu::target("arch=x86-64-v4")]] inline __m256i toUnorm8Wide(__m256 v) {
  // The zero-masking forms with every lane selected: the plain ones start
  // from an undefined register, which GCC 12 reports as uninitialized.
  return _mm512_maskz_cvtpd_epi32(0xff, _mm512_mul_pd(_mm512_maskz_cvtps_pd(0xff, clamp01(v)), _mm512_set1_pd(255.0)));
}

// unormToFloat(v, 8) = v / 255.0f: q = v·(1/255) in float, then one
// correction by the exact residual v − 255q (an FMA): the correctly rounded
// quotient for every v in [0, 255] (tests/pipeline/blend_test.cpp checks all
// 256; q alone is wrong for 126 of them), and cheaper than the division.
inline __m128 unorm8ToFloat(__m128i v) {
  const __m128 f = _mm_cvtepi32_ps(v), r = _mm_set1_ps(1.0f / 255.0f), q = f * r;
  return _mm_fmadd_ps(_mm_fnmadd_ps(q, _mm_set1_ps(255.0f), f), r, q);
}
inline __m256 unorm8ToFloat(__m256i v) {
  const __m256 f = _mm256_cvtepi32_ps(v), r = _mm256_set1_ps(1.0f / 255.0f), q = f * r;
  return _mm256_fmadd_ps(_mm256_fnmadd_ps(q, _mm256_set1_ps(255.0f), f), r, q);
}

enum class BlendKind : uint8_t { Opaque, Over, General };

template <bool kBgra, BlendKind kKind, class Rows, bool kWide = false>
inline void writeUnorm8(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const typename Rows::Channels& src) {
  using F = typename Rows::F;
  using I = typename Rows::I;
  const ColorTarget& t = ops.color[0];
  const VkPipelineColorBlendAttachmentState& st = ops.blend->attachments[0];
  std::byte* row0 = texelAddress<4>(t, x, y);
  std::byte* row1 = row0 + t.rowPitch;
  const bool whole = mask == Rows::kWhole;
  const I lanes = whole ? I{} : Rows::lanes(mask);
  constexpr int kShift[4] = {kBgra ? 16 : 0, 8, kBgra ? 0 : 16, 24};  // bit position of channel c in a pixel word
  typename Rows::Channels s = src;
  typename Rows::Channels out = s;
  if (kKind != BlendKind::Opaque && st.blendEnable) {
    const I pixels = Rows::load(row0, row1, whole, lanes);
    typename Rows::Channels d;
    const I byteMask = Rows::splatInt(0xff);
    d.c[0] = unorm8ToFloat(vand(shiftRight(pixels, kShift[0]), byteMask));
    d.c[1] = unorm8ToFloat(vand(shiftRight(pixels, kShift[1]), byteMask));
    d.c[2] = unorm8ToFloat(vand(shiftRight(pixels, kShift[2]), byteMask));
    d.c[3] = unorm8ToFloat(shiftRight(pixels, 24));
    for (F& v : s.c) v = clamp01(v);
    if constexpr (kKind == BlendKind::Over) {
      // blendOp(ADD, s, SRC_ALPHA, d, ONE_MINUS_SRC_ALPHA) and, for alpha,
      // the source factor ONE (s·1 = s exactly) or SRC_ALPHA.
      const F invA = Rows::splat(1.0f) - s.c[3];
      for (int c = 0; c < 3; ++c) out.c[c] = s.c[c] * s.c[3] + d.c[c] * invA;
      const F srcAlpha = st.srcAlphaBlendFactor == VK_BLEND_FACTOR_ONE ? s.c[3] : s.c[3] * s.c[3];
      out.c[3] = srcAlpha + d.c[3] * invA;
    } else {
      std::array<float, 4> k = ops.dynamicBlendConstants ? ops.dynamic->blendConstants : ops.blend->blendConstants;
      for (float& v : k) v = std::clamp(v, 0.0f, 1.0f);
      for (int c = 0; c < 3; ++c) {
        out.c[c] = blendOp<Rows>(st.colorBlendOp, s.c[c], factor<Rows>(st.srcColorBlendFactor, c, s, d, k), d.c[c],
                                 factor<Rows>(st.dstColorBlendFactor, c, s, d, k));
      }
      out.c[3] = blendOp<Rows>(st.alphaBlendOp, s.c[3], factor<Rows>(st.srcAlphaBlendFactor, 3, s, d, k), d.c[3],
                               factor<Rows>(st.dstAlphaBlendFactor, 3, s, d, k));
    }
  }
  auto bytes = [](F v) {
    if constexpr (kWide && sizeof(F) == 32) return toUnorm8Wide(v);
    else return toUnorm8(v);
  };
  I words = shiftLeft(bytes(out.c[0]), kShift[0]);
  words = vor(words, shiftLeft(bytes(out.c[1]), kShift[1]));
  words = vor(words, shiftLeft(bytes(out.c[2]), kShift[2]));
  words = vor(words, shiftLeft(bytes(out.c[3]), kShift[3]));
  Rows::store(row0, row1, whole, lanes, words);
}

inline QuadRows::Channels channelsOf(const Vec4<Quad>& c) { return {{__m128(c.x.v), __m128(c.y.v), __m128(c.z.v), __m128(c.w.v)}}; }
inline PairRows::Channels channelsOf(const Vec4<QuadPair>& c) { return {{__m256(c.x.v), __m256(c.y.v), __m256(c.z.v), __m256(c.w.v)}}; }

// The fast paths on Rows' lanes; false for OutputFastPath::None.
template <class Rows, class Color, bool kWide = false>
inline bool writeFast(OutputFastPath path, const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Color& color) {
  switch (path) {
    case OutputFastPath::Rgba8: writeUnorm8<false, BlendKind::General, Rows, kWide>(ops, x, y, mask, channelsOf(color)); return true;
    case OutputFastPath::Bgra8: writeUnorm8<true, BlendKind::General, Rows, kWide>(ops, x, y, mask, channelsOf(color)); return true;
    case OutputFastPath::Rgba8Opaque: writeUnorm8<false, BlendKind::Opaque, Rows, kWide>(ops, x, y, mask, channelsOf(color)); return true;
    case OutputFastPath::Bgra8Opaque: writeUnorm8<true, BlendKind::Opaque, Rows, kWide>(ops, x, y, mask, channelsOf(color)); return true;
    case OutputFastPath::Rgba8Over: writeUnorm8<false, BlendKind::Over, Rows, kWide>(ops, x, y, mask, channelsOf(color)); return true;
    case OutputFastPath::Bgra8Over: writeUnorm8<true, BlendKind::Over, Rows, kWide>(ops, x, y, mask, channelsOf(color)); return true;
    case OutputFastPath::None: break;
  }
  return false;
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
  if (writeFast<QuadRows>(path, ops, x, y, mask, colors[0])) return;
#else
  (void)path;
#endif
  writeQuadReference(ops, x, y, mask, colors);
}

// The same for one colour attachment on two horizontally adjacent quads (the
// second's top-left pixel at x + 2; `mask` as depthTestPair's): distinct
// pixels, so writing them together gives what two quad writes give.
// kWide: the caller is compiled for x86-64-v4 (toUnorm8Wide).
template <bool kWide = false>
inline void writePairWith(OutputFastPath path, const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<QuadPair>& color) {
#if defined(__AVX2__)
  if (writeFast<PairRows, Vec4<QuadPair>, kWide>(path, ops, x, y, mask, color)) return;
#endif
  for (int h = 0; h < 2; ++h) {
    const uint32_t m = (mask >> (4 * h)) & 0xf;
    const Vec4<Quad> c = quadOf(color, h);
    if (m != 0) writeQuadWith(path, ops, x + 2 * h, y, m, &c);
  }
}

}  // namespace softvk
