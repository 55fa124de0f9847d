// Texture sampling per the Vulkan spec's "Textures and Samplers" chapter.
#include "softvk/pipeline/mutation.hpp"
#include "softvk/pipeline/sampler.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "softvk/pipeline/depth_stencil.hpp"
#include "softvk/pipeline/fast_paths.hpp"
#include "softvk/pipeline/format.hpp"

namespace softvk {
namespace {

constexpr float kMaxSamplerLodBias = 16.0f;
constexpr float kCoordLimit = 1073741824.0f;  // 2^30 texels: beyond this every wrap is well defined anyway
constexpr uint32_t kMaxWrapSize = uint32_t{1} << 20;  // level sizes the vectorized wrap takes (twice it fits the remainder's int32)

// Unnormalized texel coordinate, made safe to convert to an integer.
float texelCoordinate(float normalized, uint32_t size) {
  const float u = normalized * static_cast<float>(size);
  if (std::isnan(u)) return 0.0f;
  return std::clamp(u, -kCoordLimit, kCoordLimit);
}

// a mod m in [0, m): a mask for powers of two, else one division.
int32_t positiveMod(int64_t a, int64_t m) {
  if ((m & (m - 1)) == 0) return static_cast<int32_t>(a & (m - 1));
  const int64_t r = a % m;
  return static_cast<int32_t>(r < 0 ? r + m : r);
}

// "Wrapping Operation". Returns -1 for a border texel.
int32_t wrap(int64_t i, uint32_t size, VkSamplerAddressMode mode) {
  const int64_t n = size;
  switch (mode) {
    case VK_SAMPLER_ADDRESS_MODE_REPEAT: return positiveMod(i, n);
    case VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT: {
      const int64_t t = positiveMod(i, 2 * n) - n;
      const int64_t mirror = t >= 0 ? t : -(1 + t);
      return static_cast<int32_t>((n - 1) - mirror);
    }
    case VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER: return (i < 0 || i >= n) ? -1 : static_cast<int32_t>(i);
    case VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE:
    default: return static_cast<int32_t>(std::clamp<int64_t>(i, 0, n - 1));
  }
}

Vec4<float> borderColor(VkBorderColor c) {
  switch (c) {
    case VK_BORDER_COLOR_FLOAT_OPAQUE_BLACK:
    case VK_BORDER_COLOR_INT_OPAQUE_BLACK: return {0, 0, 0, 1};
    case VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE:
    case VK_BORDER_COLOR_INT_OPAQUE_WHITE: return {1, 1, 1, 1};
    default: return {0, 0, 0, 0};
  }
}

Vec4<float> fetchTexel(const TextureView& view, const TextureLevel& level, uint32_t layer, int32_t i, int32_t j,
                       const SamplerState& smp) {
  if (i < 0 || j < 0) return borderColor(smp.borderColor);
  if (!view.depth && (view.format == VK_FORMAT_R8G8B8A8_SRGB || view.format == VK_FORMAT_R8G8B8A8_UNORM)) {
    // The common texture formats without the general switch (same values
    // as loadColor: unormToFloat, srgb8ToLinear).
    const auto* b = reinterpret_cast<const uint8_t*>(level.data + layer * level.layerPitch + static_cast<size_t>(j) * level.rowPitch +
                                                     static_cast<size_t>(i) * 4);
    const float a = unormToFloat(b[3], 8);
    if (view.format == VK_FORMAT_R8G8B8A8_UNORM) return {unormToFloat(b[0], 8), unormToFloat(b[1], 8), unormToFloat(b[2], 8), a};
    const float* decode = srgb8DecodeTable();
    return {decode[b[0]], decode[b[1]], decode[b[2]], a};
  }
  const FormatInfo& info = formatInfo(view.format);
  const std::byte* p = level.data + layer * level.layerPitch + static_cast<size_t>(j) * level.rowPitch +
                       static_cast<size_t>(i) * info.texelBytes;
  if (view.depth) return {loadDepth(view.format, p), 0.0f, 0.0f, 1.0f};
  return loadColor(view.format, p);
}

// Filter within one level. `compare`, when given, replaces each texel by the
// result of the depth comparison before filtering.
template <class TexelFn>
Vec4<float> filterLevel(const TextureLevel& level, VkFilter filter, const SamplerState& smp, float s, float t,
                        TexelFn texel) {
  if (filter == VK_FILTER_NEAREST) {
    const int64_t i = static_cast<int64_t>(std::floor(texelCoordinate(s, level.width)));
    const int64_t j = static_cast<int64_t>(std::floor(texelCoordinate(t, level.height)));
    return texel(wrap(i, level.width, smp.addressModeU), wrap(j, level.height, smp.addressModeV));
  }
  const float u = texelCoordinate(s, level.width) - 0.5f;
  const float v = texelCoordinate(t, level.height) - 0.5f;
  const float fu = std::floor(u), fv = std::floor(v);
  const float a = u - fu, b = v - fv;
  const int64_t i0 = static_cast<int64_t>(fu), j0 = static_cast<int64_t>(fv);
  const int32_t wi0 = wrap(i0, level.width, smp.addressModeU), wi1 = wrap(i0 + 1, level.width, smp.addressModeU);
  const int32_t wj0 = wrap(j0, level.height, smp.addressModeV), wj1 = wrap(j0 + 1, level.height, smp.addressModeV);
  const Vec4<float> t00 = texel(wi0, wj0), t10 = texel(wi1, wj0), t01 = texel(wi0, wj1), t11 = texel(wi1, wj1);
  Vec4<float> r;
  for (int c = 0; c < 4; ++c) {
    r[c] = (1.0f - a) * (1.0f - b) * t00[c] + a * (1.0f - b) * t10[c] + (1.0f - a) * b * t01[c] + a * b * t11[c];
  }
  return r;
}

[[gnu::always_inline]] inline LevelChoice chooseLevels(const TextureView& view, const SamplerState& smp, float lambdaBase) {
  float lambda = lambdaBase + std::clamp(smp.mipLodBias, -kMaxSamplerLodBias, kMaxSamplerLodBias);
  if (std::isnan(lambda)) lambda = 0.0f;
  lambda = std::clamp(lambda, smp.minLod, std::max(smp.minLod, smp.maxLod));
  LevelChoice c;
  c.filter = lambda <= 0.0f ? smp.magFilter : smp.minFilter;
  const float q = static_cast<float>(view.levelCount - 1);
  const float d = std::clamp(lambda, 0.0f, q);
  if (smp.mipmapMode == VK_SAMPLER_MIPMAP_MODE_NEAREST) {
    c.hi = c.lo = static_cast<uint32_t>(std::ceil(d + 0.5f) - 1.0f);  // the spec's preferred rounding
    c.delta = 0.0f;
  } else {
    c.hi = static_cast<uint32_t>(std::floor(d));
    c.lo = std::min(c.hi + 1, view.levelCount - 1);
    c.delta = d - std::floor(d);
  }
  return c;
}

// One sample with the levels already chosen.
template <class TexelAt>
Vec4<float> sampleChosen(const TextureView& view, const LevelChoice& c, const SamplerState& smp, float s, float t, TexelAt texelAt) {
  auto one = [&](uint32_t level) {
    const TextureLevel& lv = view.levels[level];
    return filterLevel(lv, c.filter, smp, s, t, [&](int32_t i, int32_t j) { return texelAt(lv, i, j); });
  };
  const Vec4<float> hi = one(c.hi);
  if (c.delta == 0.0f || c.lo == c.hi) return hi;
  const Vec4<float> lo = one(c.lo);
  return hi * (1.0f - c.delta) + lo * c.delta;
}

template <class TexelAt>
Vec4<float> sampleLevels(const TextureView& view, const SamplerState& smp, float s, float t, float lambda,
                         TexelAt texelAt) {
  if (view.levelCount == 0 || view.layerCount == 0) return {};
  return sampleChosen(view, chooseLevels(view, smp, lambda), smp, s, t, texelAt);
}

uint32_t chooseLayer(const TextureView& view, float layer) {
  if (std::isnan(layer)) return 0;
  const float r = std::nearbyint(std::clamp(layer, 0.0f, static_cast<float>(view.layerCount - 1)));
  return static_cast<uint32_t>(r);
}

}  // namespace

Vec4<float> sampleLod(const TextureView& view, const SamplerState& smp, float s, float t, float layer, float lambda) {
  if (view.layerCount == 0) return {};
  const uint32_t l = chooseLayer(view, layer);
  return sampleLevels(view, smp, s, t, lambda, [&](const TextureLevel& lv, int32_t i, int32_t j) {
    return fetchTexel(view, lv, l, i, j, smp);
  });
}

float sampleCompareLod(const TextureView& view, const SamplerState& smp, float s, float t, float dref, float lambda) {
  if (view.layerCount == 0) return 0.0f;
  if (formatInfo(view.format).numeric == NumericType::Unorm) dref = std::clamp(dref, 0.0f, 1.0f);
  const Vec4<float> r = sampleLevels(view, smp, s, t, lambda, [&](const TextureLevel& lv, int32_t i, int32_t j) {
    const float d = fetchTexel(view, lv, 0, i, j, smp).x;
    const float pass = (!smp.compareEnable || compare(smp.compareOp, dref, d)) ? 1.0f : 0.0f;
    return Vec4<float>{pass, pass, pass, pass};
  });
  return r.x;
}

bool DecodedTexels::applies(const TextureView& view) {
  const FormatInfo& info = formatInfo(view.format);
  if (view.depth || info.klass != FormatClass::Color || !info.sampleable || info.numeric == NumericType::Uint) return false;
  if (view.levelCount == 0 || view.layerCount == 0 || view.levelCount > kMaxMipLevels) return false;
  size_t texels = 0;
  for (uint32_t l = 0; l < view.levelCount; ++l) {
    const TextureLevel& lv = view.levels[l];
    if (lv.width == 0 || lv.height == 0 || lv.width > kMaxWrapSize || lv.height > kMaxWrapSize) return false;
    if (lv.data == nullptr) return false;
    texels += size_t{lv.width} * lv.height;
    if (texels > kMaxTexels) return false;
  }
  return true;
}

// The vectorized path (quadFastPathApplies) takes every colour sampler:
// NEAREST and LINEAR, every core address mode.
bool DecodedTexels::servesSampler(const SamplerState& smp) { return !smp.compareEnable; }

void DecodedTexels::decode(TextureView& view) {
  for (TextureLevel& lv : view.levels) {
    lv.decoded = nullptr;
    lv.lanes = nullptr;
  }
  if (!applies(view)) {
    texels_ = {};
    lanes_ = {};
    return;
  }
  lanes_.resize(view.levelCount);
  size_t total = 0;
  for (uint32_t l = 0; l < view.levelCount; ++l) total += size_t{view.levels[l].width} * view.levels[l].height * 4;
  texels_.resize(total);
  const SamplerState anySampler;  // in-range texels: no border colour is read
  // 8-bit RGBA and BGRA: each channel through a table of the 256 values
  // fetchTexel gives (unormToFloat, the sRGB decode), not per texel through
  // it; other formats through fetchTexel.
  const FormatInfo& info = formatInfo(view.format);
  const bool bytes = info.texelBytes == 4 && info.components == 4 && info.componentBits == 8;
  std::array<float, 256> unorm8{};
  for (uint32_t v = 0; v < 256; ++v) unorm8[v] = unormToFloat(v, 8);
  const float* colourTable = info.numeric == NumericType::Srgb ? srgb8DecodeTable() : unorm8.data();
  const int red = info.bgra ? 2 : 0, blue = info.bgra ? 0 : 2;
  float* out = texels_.data();
  for (uint32_t l = 0; l < view.levelCount; ++l) {
    TextureLevel& lv = view.levels[l];
    lv.decoded = out;
    LevelLanes& lanes = lanes_[l];
    for (int k = 0; k < 8; ++k) {
      lanes.width[k] = static_cast<float>(lv.width);
      lanes.height[k] = static_cast<float>(lv.height);
      lanes.maskU[k] = static_cast<int32_t>(lv.width - 1);
      lanes.maskV[k] = static_cast<int32_t>(lv.height - 1);
      lanes.pitch[k] = static_cast<int32_t>(lv.width * 4);  // applies(): width ≤ 2^20
      lanes.lastColumn[k] = static_cast<int32_t>(lv.width - 1) * 4;
    }
    lv.lanes = &lanes;
    for (uint32_t j = 0; j < lv.height; ++j) {
      if (bytes) {
        const auto* row = reinterpret_cast<const uint8_t*>(lv.data + static_cast<size_t>(j) * lv.rowPitch);
        for (uint32_t i = 0; i < lv.width; ++i, out += 4, row += 4) {
          out[0] = colourTable[row[red]];
          out[1] = colourTable[row[1]];
          out[2] = colourTable[row[blue]];
          out[3] = unorm8[row[3]];
        }
        continue;
      }
      for (uint32_t i = 0; i < lv.width; ++i, out += 4) {
        const Vec4<float> c = fetchTexel(view, lv, 0, static_cast<int32_t>(i), static_cast<int32_t>(j), anySampler);
        out[0] = c.x;
        out[1] = c.y;
        out[2] = c.z;
        out[3] = c.w;
      }
    }
  }
}

float fastLog2(float x) {
  // x = 2^e · m, m in [1, 2): e + (m - 1), from the bits (no libm call).
  int32_t shift = 0;
  if (x < std::numeric_limits<float>::min()) {  // subnormal: scaled by 2^24, exactly
    x *= 16777216.0f;
    shift = 24;
  }
  const auto bits = std::bit_cast<uint32_t>(x);
  const float m = std::bit_cast<float>((bits & 0x007fffffu) | 0x3f800000u);
  return static_cast<float>(static_cast<int32_t>(bits >> 23) - 127 - shift) + (m - 1.0f);
}

#if defined(__AVX2__)
namespace {

// The vectorized colour path of sampleQuadLod and samplePairLod: views with
// a decoded copy (every sampleable colour format) and 8-bit RGBA (UNORM or
// sRGB) views without one, levels of any size, NEAREST or LINEAR filtering,
// every core address mode. The lanes go through the same operations in the same
// order as filterLevel and sampleChosen (texelCoordinate, floor, wrap with
// positiveMod's remainder, unormToFloat's quotient (unorm8ToFloat), the sRGB
// table, the border colour, the bilinear sum left to right, the mip mix), so
// the result is bit-identical to the per-lane path;
// Sampler.QuadFastPathEqualsLaneSampling checks it.
bool axisServed(VkSamplerAddressMode m) {
  return m == VK_SAMPLER_ADDRESS_MODE_REPEAT || m == VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT || m == VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE ||
         m == VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
}

// Whether the vectorized path serves level l of `view` through `smp`, for a
// NEAREST or LINEAR filter.
bool levelServed(const TextureView& view, const SamplerState& smp, uint32_t l) {
  if (view.depth || !axisServed(smp.addressModeU) || !axisServed(smp.addressModeV)) return false;
  // A decoded copy exists only where DecodedTexels::applies: a colour
  // format, levels within kMaxWrapSize, at most 2^22 texels in all.
  if (view.levels[0].decoded != nullptr) return true;
  if (view.format != VK_FORMAT_R8G8B8A8_UNORM && view.format != VK_FORMAT_R8G8B8A8_SRGB) return false;
  const TextureLevel& lv = view.levels[l];
  if (lv.width == 0 || lv.height == 0 || lv.width > kMaxWrapSize || lv.height > kMaxWrapSize) return false;
  return lv.rowPitch * lv.height <= size_t{INT32_MAX};  // 32-bit offsets
}

bool filterServed(VkFilter f) { return f == VK_FILTER_LINEAR || f == VK_FILTER_NEAREST; }

[[gnu::always_inline]] inline bool quadFastPathApplies(const TextureView& view, const SamplerState& smp, const LevelChoice& c) {
  return filterServed(c.filter) && levelServed(view, smp, c.hi) && levelServed(view, smp, c.lo);
}

template <class Rows>
[[gnu::always_inline]] inline typename Rows::F texelCoordinateLanes(typename Rows::F normalized, typename Rows::F size) {
  typename Rows::F u = normalized * size;
  u = asFloat(vand(asInt(u), asInt(vcmp<_CMP_ORD_Q>(u, u))));  // NaN -> +0
  return vmin(vmax(u, Rows::splat(-kCoordLimit)), Rows::splat(kCoordLimit));
}
template <class Rows>
[[gnu::always_inline]] inline typename Rows::F texelCoordinateLanes(typename Rows::F normalized, uint32_t size) {
  return texelCoordinateLanes<Rows>(normalized, Rows::splat(static_cast<float>(size)));
}

[[gnu::always_inline]] inline __m256i loadLanes(const int32_t (&lanes)[8]) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(lanes)); }

// A level's width and height as pair lanes: LevelLanes when it has them.
[[gnu::always_inline]] inline __m256 widthLanes(const TextureLevel& lv) {
  return lv.lanes != nullptr ? _mm256_load_ps(lv.lanes->width) : _mm256_set1_ps(static_cast<float>(lv.width));
}
[[gnu::always_inline]] inline __m256 heightLanes(const TextureLevel& lv) {
  return lv.lanes != nullptr ? _mm256_load_ps(lv.lanes->height) : _mm256_set1_ps(static_cast<float>(lv.height));
}

// Eight texels (two rows of a quad's footprint) decoded at once: the sRGB
// table looked up with 8-lane gathers, UNORM bytes through unorm8ToFloat.
struct Rgba8x2 {
  __m256 c[4];
};

[[gnu::always_inline]] inline Rgba8x2 decode8(__m256i texels, const float* srgbTable) {
  Rgba8x2 r;
  const __m256i lowByte = _mm256_set1_epi32(0xff);
  for (int ch = 0; ch < 4; ++ch) {
    const __m256i b = _mm256_and_si256(_mm256_srli_epi32(texels, 8 * ch), lowByte);
    if (srgbTable != nullptr && ch < 3) {
      r.c[ch] = _mm256_i32gather_ps(srgbTable, b, 4);
    } else {
      r.c[ch] = unorm8ToFloat(b);
    }
  }
  return r;
}

// A 4x8 transpose: lane p's RGBA in the low half of rgba[p] and lane
// p + 4's in its high half, into channels.
[[gnu::always_inline]] inline Rgba8x2 channelsOfLanePairs(const __m256 (&rgba)[4]) {
  const __m256d a = _mm256_castps_pd(_mm256_unpacklo_ps(rgba[0], rgba[1])), b = _mm256_castps_pd(_mm256_unpackhi_ps(rgba[0], rgba[1]));
  const __m256d c = _mm256_castps_pd(_mm256_unpacklo_ps(rgba[2], rgba[3])), d = _mm256_castps_pd(_mm256_unpackhi_ps(rgba[2], rgba[3]));
  Rgba8x2 r;
  r.c[0] = _mm256_castpd_ps(_mm256_unpacklo_pd(a, c));
  r.c[1] = _mm256_castpd_ps(_mm256_unpackhi_pd(a, c));
  r.c[2] = _mm256_castpd_ps(_mm256_unpacklo_pd(b, d));
  r.c[3] = _mm256_castpd_ps(_mm256_unpackhi_pd(b, d));
  return r;
}

// Eight texels from a level's DecodedTexels at float offsets (4 per texel,
// offsetPitch per row): one 128-bit load per texel, then a 4x8 transpose
// into channels.
[[gnu::always_inline]] inline Rgba8x2 loadDecoded8(const float* decoded, __m256i offsets) {
  alignas(32) uint32_t o[8];  // unsigned: the offsets index without a sign extension
  _mm256_store_si256(reinterpret_cast<__m256i*>(o), offsets);
  __m256 rgba[4];
  for (int p = 0; p < 4; ++p) {
    rgba[p] = _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(decoded + o[p])), _mm_loadu_ps(decoded + o[p + 4]), 1);
  }
  return channelsOfLanePairs(rgba);
}

// Eight texels of level `lv` at offsets of offsetPitch per row and 4 per
// texel: from its decoded copy when it has one, else gathered from its
// RGBA8 bytes and decoded.
[[gnu::always_inline]] inline Rgba8x2 texels8(const TextureLevel& lv, const float* srgbTable, __m256i offsets) {
  if (lv.decoded != nullptr) return loadDecoded8(lv.decoded, offsets);
  return decode8(_mm256_i32gather_epi32(reinterpret_cast<const int*>(lv.data), offsets, 1), srgbTable);
}

// positiveMod on eight lanes (|a| ≤ 2^30 + 1, 1 ≤ m ≤ 2 kMaxWrapSize): the
// mask for a power of two, else q = floor(a · (1/m)) in double. The
// product is within 2^-22 of a/m, and a/m is an integer or at least
// 1/m ≥ 2^-21 away from one, so q is a/m's floor except where a/m is an
// integer the product falls just below (q one low, a - q·m = m: 49, for
// one, has such multiples).
[[gnu::always_inline]] inline __m256i positiveMod8(__m256i a, uint32_t m) {
  const __m256i mv = _mm256_set1_epi32(static_cast<int32_t>(m));
  if ((m & (m - 1)) == 0) return _mm256_and_si256(a, _mm256_sub_epi32(mv, _mm256_set1_epi32(1)));
  const __m256d inverse = _mm256_set1_pd(1.0 / static_cast<double>(m));
  auto quotient = [&](__m128i half) { return _mm256_cvttpd_epi32(_mm256_floor_pd(_mm256_mul_pd(_mm256_cvtepi32_pd(half), inverse))); };
  const __m256i q = _mm256_set_m128i(quotient(_mm256_extracti128_si256(a, 1)), quotient(_mm256_castsi256_si128(a)));
  const __m256i r = _mm256_sub_epi32(a, _mm256_mullo_epi32(q, mv));  // in [0, m]
  return _mm256_sub_epi32(r, _mm256_andnot_si256(_mm256_cmpgt_epi32(mv, r), mv));
}

// wrap() on eight texel indices (|i| ≤ 2^30 + 1, so 32 bits hold every
// step): -1 for a border texel.
[[gnu::always_inline]] inline __m256i wrap8(__m256i i, uint32_t size, VkSamplerAddressMode mode) {
  const __m256i n = _mm256_set1_epi32(static_cast<int32_t>(size)), last = _mm256_set1_epi32(static_cast<int32_t>(size) - 1);
  switch (mode) {
    case VK_SAMPLER_ADDRESS_MODE_REPEAT: return positiveMod8(i, size);
    case VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT: {
      const __m256i t = _mm256_sub_epi32(positiveMod8(i, 2 * size), n);
      const __m256i mirror = _mm256_xor_si256(t, _mm256_srai_epi32(t, 31));  // t ≥ 0 ? t : -(1 + t)
      return _mm256_sub_epi32(last, mirror);
    }
    case VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER: {
      const __m256i inside = _mm256_andnot_si256(_mm256_cmpgt_epi32(_mm256_setzero_si256(), i), _mm256_cmpgt_epi32(n, i));
      return _mm256_or_si256(_mm256_and_si256(inside, i), _mm256_andnot_si256(inside, _mm256_set1_epi32(-1)));
    }
    case VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE:
    default: return _mm256_min_epi32(_mm256_max_epi32(i, _mm256_setzero_si256()), last);
  }
}

// The distance between rows in the offsets texels8 takes: floats in the
// decoded copy (packed, four per texel), else the RGBA8 level's bytes.
[[gnu::always_inline]] inline int32_t offsetPitch(const TextureLevel& lv) {
  return static_cast<int32_t>(lv.decoded != nullptr ? size_t{lv.width} * 4 : lv.rowPitch);
}

// The texels at columns x, rows y (wrapped indices), with the border colour
// where either is -1 (only CLAMP_TO_BORDER yields -1).
[[gnu::always_inline]] inline Rgba8x2 texelsAt(const TextureLevel& lv, const SamplerState& smp, const float* srgbTable, __m256i x,
                                               __m256i y) {
  const __m256i offsets = _mm256_add_epi32(_mm256_mullo_epi32(y, _mm256_set1_epi32(offsetPitch(lv))), _mm256_slli_epi32(x, 2));
  if (smp.addressModeU != VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER && smp.addressModeV != VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER) {
    return texels8(lv, srgbTable, offsets);
  }
  const __m256i border = _mm256_cmpeq_epi32(_mm256_or_si256(x, y), _mm256_set1_epi32(-1));  // x, y ≥ -1: either is -1
  Rgba8x2 r = texels8(lv, srgbTable, _mm256_andnot_si256(border, offsets));                 // a border lane reads texel 0
  const Vec4<float> b = borderColor(smp.borderColor);
  for (int ch = 0; ch < 4; ++ch) r.c[ch] = _mm256_blendv_ps(r.c[ch], _mm256_set1_ps(b[ch]), _mm256_castsi256_ps(border));
  return r;
}

// The bilinear footprint of filterLevel: the weights (a, b) and the
// top-left texel (i0, j0), before wrapping.
template <class Rows>
struct Footprint {
  typename Rows::F a, b;
  typename Rows::I i0, j0;
};

template <class Rows>
[[gnu::always_inline]] inline Footprint<Rows> footprint(const TextureLevel& lv, typename Rows::F s, typename Rows::F t) {
  const typename Rows::F half = Rows::splat(0.5f);
  typename Rows::F u, v;
  if constexpr (std::is_same_v<Rows, PairRows>) {
    u = texelCoordinateLanes<Rows>(s, widthLanes(lv)) - half;
    v = texelCoordinateLanes<Rows>(t, heightLanes(lv)) - half;
  } else {
    u = texelCoordinateLanes<Rows>(s, lv.width) - half;
    v = texelCoordinateLanes<Rows>(t, lv.height) - half;
  }
  const typename Rows::F fu = floorOf(u), fv = floorOf(v);
  return {u - fu, v - fv, truncated(fu), truncated(fv)};
}

// filterLevel's sum, left to right: (1-a)(1-b)·t00 + a(1-b)·t10 + (1-a)b·t01 + ab·t11.
template <class Rows, class F>
[[gnu::always_inline]] inline F bilinearSum(const Footprint<Rows>& f, F t00, F t10, F t01, F t11) {
  const F one = Rows::splat(1.0f);
  const F oma = one - f.a, omb = one - f.b;
  F sum = (oma * omb) * t00 + (f.a * omb) * t10;
  sum = sum + (oma * f.b) * t01;
  return sum + (f.a * f.b) * t11;
}

// From a decoded copy, when every lane's two columns are adjacent inside
// the level and no texel is a border one, a lane's two texels of a row come
// from one 256-bit load, and the weighted sum runs on the lanes' RGBA
// vectors, two lanes (p and p + 4, one from each quad) per register, before
// one transpose into channels. Same products, same sums in the same order.
// On K pairs at once, their steps interleaved (each pair's operations the
// same, in the same order): a pair's filter is one long chain of dependent
// steps (offsets, their reload as scalars, the texel loads, the weighted
// sum, the transpose) of about 200 instructions, so the core's out-of-order
// window holds little more than one pair's; interleaved, K chains advance
// together.
template <int K>
[[gnu::always_inline]] inline void bilinear8AdjacentInterleaved(const float* decoded, const Footprint<PairRows> (&f)[K],
                                                                const __m256i (&topOffsets)[K], const __m256i (&bottomOffsets)[K],
                                                                Rgba8x2 (&out)[K]) {
  const __m256 one = _mm256_set1_ps(1.0f);
  __m256 w[K][4];  // w00, w10, w01, w11
  alignas(32) uint32_t top[K][8], bottom[K][8];  // unsigned: the offsets index without a sign extension
#pragma GCC unroll 4
  for (int k = 0; k < K; ++k) {
    const __m256 oma = one - f[k].a, omb = one - f[k].b;
    w[k][0] = oma * omb;
    w[k][1] = f[k].a * omb;
    w[k][2] = oma * f[k].b;
    w[k][3] = f[k].a * f[k].b;
    _mm256_store_si256(reinterpret_cast<__m256i*>(top[k]), topOffsets[k]);
    _mm256_store_si256(reinterpret_cast<__m256i*>(bottom[k]), bottomOffsets[k]);
  }
  // Read back as scalar loads, not as extracts from the registers (which
  // then spill under the register pressure here).
  asm("" : "+m"(top), "+m"(bottom));
  __m256 rgba[K][4];  // lane p's RGBA in the low half, lane p + 4's in the high half
  auto lanePair = [&]<int p>() __attribute__((always_inline)) {
#pragma GCC unroll 4
    for (int k = 0; k < K; ++k) {
      const __m256 r0p = _mm256_loadu_ps(decoded + top[k][p]), r0q = _mm256_loadu_ps(decoded + top[k][p + 4]);
      const __m256 r1p = _mm256_loadu_ps(decoded + bottom[k][p]), r1q = _mm256_loadu_ps(decoded + bottom[k][p + 4]);
      constexpr int kLane = p * 0x55;  // lane p of each half, in all four places
      const __m256 t00 = _mm256_permute2f128_ps(r0p, r0q, 0x20), t10 = _mm256_permute2f128_ps(r0p, r0q, 0x31);
      const __m256 t01 = _mm256_permute2f128_ps(r1p, r1q, 0x20), t11 = _mm256_permute2f128_ps(r1p, r1q, 0x31);
      __m256 sum = _mm256_permute_ps(w[k][0], kLane) * t00 + _mm256_permute_ps(w[k][1], kLane) * t10;
      sum = sum + _mm256_permute_ps(w[k][2], kLane) * t01;
      rgba[k][p] = sum + _mm256_permute_ps(w[k][3], kLane) * t11;
    }
  };
  lanePair.template operator()<0>();
  lanePair.template operator()<1>();
  lanePair.template operator()<2>();
  lanePair.template operator()<3>();
#pragma GCC unroll 4
  for (int k = 0; k < K; ++k) out[k] = channelsOfLanePairs(rgba[k]);
}
[[gnu::always_inline]] inline Rgba8x2 bilinear8Adjacent(const float* decoded, const Footprint<PairRows>& f, __m256i topOffsets,
                                                        __m256i bottomOffsets) {
  const Footprint<PairRows> fs[1] = {f};
  const __m256i tops[1] = {topOffsets}, bottoms[1] = {bottomOffsets};
  Rgba8x2 r[1];
  bilinear8AdjacentInterleaved<1>(decoded, fs, tops, bottoms, r);
  return r[0];
}

// The byte offsets of the footprint's columns (x0, x1) and rows (y0, y1)
// under REPEAT on power-of-two sizes (the mask positiveMod uses).
struct RepeatOffsets {
  __m256i x0, x1, y0, y1;
};
[[gnu::always_inline]] inline RepeatOffsets repeatOffsets(const TextureLevel& lv, const Footprint<PairRows>& f) {
  const LevelLanes* l = lv.lanes;
  const __m256i maskU = l != nullptr ? loadLanes(l->maskU) : _mm256_set1_epi32(static_cast<int32_t>(lv.width - 1));
  const __m256i maskV = l != nullptr ? loadLanes(l->maskV) : _mm256_set1_epi32(static_cast<int32_t>(lv.height - 1));
  const __m256i pitch = l != nullptr ? loadLanes(l->pitch) : _mm256_set1_epi32(offsetPitch(lv));
  const __m256i one = _mm256_set1_epi32(1);
  return {_mm256_slli_epi32(_mm256_and_si256(f.i0, maskU), 2), _mm256_slli_epi32(_mm256_and_si256(_mm256_add_epi32(f.i0, one), maskU), 2),
          _mm256_mullo_epi32(_mm256_and_si256(f.j0, maskV), pitch), _mm256_mullo_epi32(_mm256_and_si256(_mm256_add_epi32(f.j0, one), maskV), pitch)};
}

// The bilinear filter under REPEAT on both axes (the common case, kept
// apart from the general one: byte offsets straight from the masks).
[[gnu::always_inline]] inline Rgba8x2 bilinear8Repeat(const TextureLevel& lv, const float* srgbTable, __m256 s, __m256 t) {
  const Footprint<PairRows> f = footprint<PairRows>(lv, s, t);
  const RepeatOffsets o = repeatOffsets(lv, f);
  if (lv.decoded != nullptr) {
    const __m256i last = lv.lanes != nullptr ? loadLanes(lv.lanes->lastColumn) : _mm256_set1_epi32(static_cast<int32_t>(lv.width - 1) * 4);
    const __m256i lastColumn = _mm256_cmpeq_epi32(o.x0, last);
    if (_mm256_testz_si256(lastColumn, lastColumn)) return bilinear8Adjacent(lv.decoded, f, iadd(o.y0, o.x0), iadd(o.y1, o.x0));
  }
  const Rgba8x2 t00 = texels8(lv, srgbTable, iadd(o.y0, o.x0)), t10 = texels8(lv, srgbTable, iadd(o.y0, o.x1));
  const Rgba8x2 t01 = texels8(lv, srgbTable, iadd(o.y1, o.x0)), t11 = texels8(lv, srgbTable, iadd(o.y1, o.x1));
  Rgba8x2 r;
  for (int ch = 0; ch < 4; ++ch) r.c[ch] = bilinearSum(f, t00.c[ch], t10.c[ch], t01.c[ch], t11.c[ch]);
  return r;
}

// bilinear8Repeat on K pairs of a level with a decoded copy, interleaved,
// when no lane's columns wrap (its adjacent case); false, with nothing
// written, when one does.
template <int K>
[[gnu::always_inline]] inline bool bilinear8RepeatBatch(const TextureLevel& lv, const QuadPair* s, const QuadPair* t, Rgba8x2 (&out)[K]) {
  Footprint<PairRows> f[K];
  __m256i top[K], bottom[K];
  const __m256i last = lv.lanes != nullptr ? loadLanes(lv.lanes->lastColumn) : _mm256_set1_epi32(static_cast<int32_t>(lv.width - 1) * 4);
  __m256i wraps = _mm256_setzero_si256();
#pragma GCC unroll 4
  for (int k = 0; k < K; ++k) {
    f[k] = footprint<PairRows>(lv, __m256(s[k].v), __m256(t[k].v));
    const RepeatOffsets o = repeatOffsets(lv, f[k]);
    wraps = _mm256_or_si256(wraps, _mm256_cmpeq_epi32(o.x0, last));
    top[k] = iadd(o.y0, o.x0);
    bottom[k] = iadd(o.y1, o.x0);
  }
  if (!_mm256_testz_si256(wraps, wraps)) return false;
  bilinear8AdjacentInterleaved<K>(lv.decoded, f, top, bottom, out);
  return true;
}

// One level's filter on the eight lanes of a pair. kRepeat: LINEAR with
// REPEAT on both axes, power-of-two level sizes.
template <bool kRepeat>
[[gnu::always_inline]] inline Rgba8x2 filter8(const TextureLevel& lv, VkFilter filter, const SamplerState& smp, const float* srgbTable,
                                              __m256 s, __m256 t) {
  if constexpr (kRepeat) {
    return bilinear8Repeat(lv, srgbTable, s, t);
  } else {
    if (filter == VK_FILTER_NEAREST) {
      const __m256i i = truncated(floorOf(texelCoordinateLanes<PairRows>(s, lv.width)));
      const __m256i j = truncated(floorOf(texelCoordinateLanes<PairRows>(t, lv.height)));
      return texelsAt(lv, smp, srgbTable, wrap8(i, lv.width, smp.addressModeU), wrap8(j, lv.height, smp.addressModeV));
    }
    const Footprint<PairRows> f = footprint<PairRows>(lv, s, t);
    const __m256i one = _mm256_set1_epi32(1);
    const __m256i x0 = wrap8(f.i0, lv.width, smp.addressModeU), x1 = wrap8(_mm256_add_epi32(f.i0, one), lv.width, smp.addressModeU);
    const __m256i y0 = wrap8(f.j0, lv.height, smp.addressModeV), y1 = wrap8(_mm256_add_epi32(f.j0, one), lv.height, smp.addressModeV);
    if (lv.decoded != nullptr) {
      // Adjacent columns (x1 = x0 + 1, so x0 < width - 1), x0 and both rows
      // inside the level (-1 only for border texels).
      const __m256i adjacent = _mm256_cmpeq_epi32(x1, _mm256_add_epi32(x0, one));
      const __m256i border = _mm256_cmpeq_epi32(_mm256_or_si256(x0, _mm256_or_si256(y0, y1)), _mm256_set1_epi32(-1));
      if (_mm256_testc_si256(_mm256_andnot_si256(border, adjacent), _mm256_set1_epi32(-1))) {
        const __m256i pitch = _mm256_set1_epi32(offsetPitch(lv)), column = _mm256_slli_epi32(x0, 2);
        return bilinear8Adjacent(lv.decoded, f, iadd(imul(y0, pitch), column), iadd(imul(y1, pitch), column));
      }
    }
    const Rgba8x2 t00 = texelsAt(lv, smp, srgbTable, x0, y0), t10 = texelsAt(lv, smp, srgbTable, x1, y0);
    const Rgba8x2 t01 = texelsAt(lv, smp, srgbTable, x0, y1), t11 = texelsAt(lv, smp, srgbTable, x1, y1);
    Rgba8x2 r;
    for (int ch = 0; ch < 4; ++ch) r.c[ch] = bilinearSum(f, t00.c[ch], t10.c[ch], t01.c[ch], t11.c[ch]);
    return r;
  }
}

// Whether either quad of a pair mixes in level lo.
[[gnu::always_inline]] inline bool mixesLevels(const LevelChoice& c0, const LevelChoice& c1) {
  return (c0.delta != 0.0f && c0.lo != c0.hi) || (c1.delta != 0.0f && c1.lo != c1.hi);
}
// sampleChosen's mip mix on a pair: quad h's level-hi value weighted by
// 1 - delta_h plus its level-lo value by delta_h; a quad without a mix keeps
// its level-hi value untouched.
[[gnu::always_inline]] inline void mixLevels(Rgba8x2& hi, const Rgba8x2& lo, const LevelChoice& c0, const LevelChoice& c1) {
  const bool mix0 = c0.delta != 0.0f && c0.lo != c0.hi, mix1 = c1.delta != 0.0f && c1.lo != c1.hi;
  const __m256 wHi = _mm256_set_m128(_mm_set1_ps(1.0f - c1.delta), _mm_set1_ps(1.0f - c0.delta));
  const __m256 wLo = _mm256_set_m128(_mm_set1_ps(c1.delta), _mm_set1_ps(c0.delta));
  const __m256 keep = _mm256_castsi256_ps(_mm256_set_m128i(_mm_set1_epi32(mix1 ? 0 : -1), _mm_set1_epi32(mix0 ? 0 : -1)));
#pragma GCC unroll 4
  for (int ch = 0; ch < 4; ++ch) hi.c[ch] = _mm256_blendv_ps(hi.c[ch] * wHi + lo.c[ch] * wLo, hi.c[ch], keep);
}
[[gnu::always_inline]] inline Vec4<QuadPair> pairValue(const Rgba8x2& c) {
  Vec4<QuadPair> r;
  r.x.v = c.c[0];
  r.y.v = c.c[1];
  r.z.v = c.c[2];
  r.w.v = c.c[3];
  return r;
}

// Both quads of a pair on 8 lanes, when their level choices name the same
// levels and filter (each keeps its own mip weight).
template <bool kRepeat>
[[gnu::always_inline]] inline Vec4<QuadPair> samplePairFast(const TextureView& view, const SamplerState& smp, const LevelChoice& c0,
                                                            const LevelChoice& c1, const QuadPair& s, const QuadPair& t) {
  // Only texels8 without a decoded copy reads the table (a copy, when
  // there is one, covers every level of the view).
  const float* srgbTable = view.levels[0].decoded == nullptr && view.format == VK_FORMAT_R8G8B8A8_SRGB ? srgb8DecodeTable() : nullptr;
  const __m256 s8 = __m256(s.v), t8 = __m256(t.v);
  Rgba8x2 hi = filter8<kRepeat>(view.levels[c0.hi], c0.filter, smp, srgbTable, s8, t8);
  if (mixesLevels(c0, c1)) mixLevels(hi, filter8<kRepeat>(view.levels[c0.lo], c0.filter, smp, srgbTable, s8, t8), c0, c1);
  return pairValue(hi);
}

// samplePairFast for every case but LINEAR with REPEAT on both axes on
// power-of-two levels, kept out of samplePairLod so that the common case
// stays compact there.
[[gnu::noinline]] Vec4<QuadPair> samplePairFastAnyAddress(const TextureView& view, const SamplerState& smp, const LevelChoice& c0,
                                                         const LevelChoice& c1, const QuadPair& s, const QuadPair& t) {
  return samplePairFast<false>(view, smp, c0, c1, s, t);
}

// One quad through the pair path (its lanes twice: the same operations per
// lane, so the same values as a quad of its own).
Vec4<Quad> sampleQuadFast(const TextureView& view, const SamplerState& smp, const LevelChoice& c, const Quad& s, const Quad& t) {
  const Vec4<QuadPair> p = samplePairFastAnyAddress(view, smp, c, c, pairOf(s, s), pairOf(t, t));
  return quadOf(p, 0);
}

// The fast path of sampleCompareQuad: D32 depth, CLAMP_TO_EDGE on both
// axes, one level; NEAREST or LINEAR (PCF). The same operations as
// sampleCompareLod's per-lane path (the compare ops keep C++'s NaN
// semantics: ordered, except != which is unordered), bit-identical;
// Sampler.CompareQuadEqualsLaneSampling checks it.
bool compareFastPathApplies(const TextureView& view, const SamplerState& smp, const LevelChoice& c) {
  if (!view.depth || view.format != VK_FORMAT_D32_SFLOAT) return false;
  if (smp.addressModeU != VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE || smp.addressModeV != VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE) return false;
  if (c.filter != VK_FILTER_NEAREST && c.filter != VK_FILTER_LINEAR) return false;
  if (c.delta != 0.0f && c.lo != c.hi) return false;
  const TextureLevel& lv = view.levels[c.hi];
  return lv.width != 0 && lv.height != 0 && lv.rowPitch * lv.height <= size_t{INT32_MAX};
}

template <class F>
F comparePass(const SamplerState& smp, F dref, F d, F one) {
  if (!smp.compareEnable) return one;
  F m;
  switch (smp.compareOp) {
    case VK_COMPARE_OP_LESS: m = vcmp<_CMP_LT_OQ>(dref, d); break;
    case VK_COMPARE_OP_EQUAL: m = vcmp<_CMP_EQ_OQ>(dref, d); break;
    case VK_COMPARE_OP_LESS_OR_EQUAL: m = vcmp<_CMP_LE_OQ>(dref, d); break;
    case VK_COMPARE_OP_GREATER: m = vcmp<_CMP_GT_OQ>(dref, d); break;
    case VK_COMPARE_OP_NOT_EQUAL: m = vcmp<_CMP_NEQ_UQ>(dref, d); break;
    case VK_COMPARE_OP_GREATER_OR_EQUAL: m = vcmp<_CMP_GE_OQ>(dref, d); break;
    case VK_COMPARE_OP_ALWAYS: return one;
    default: return one - one;  // +0 in every lane
  }
  return asFloat(vand(asInt(m), asInt(one)));
}

template <class Rows>
typename Rows::F sampleCompareFast(const TextureLevel& lv, VkFilter filter, const SamplerState& smp, typename Rows::F s,
                                   typename Rows::F t, typename Rows::F dref) {
  using I = typename Rows::I;
  const auto* base = reinterpret_cast<const float*>(lv.data);
  const I zero = Rows::splatInt(0);
  const I maxI = Rows::splatInt(static_cast<int32_t>(lv.width - 1)), maxJ = Rows::splatInt(static_cast<int32_t>(lv.height - 1));
  const I pitch = Rows::splatInt(static_cast<int32_t>(lv.rowPitch));
  const typename Rows::F one = Rows::splat(1.0f);
  auto at = [&](I i, I j) {  // CLAMP_TO_EDGE, then the texel's pass value
    i = imax(imin(i, maxI), zero);
    j = imax(imin(j, maxJ), zero);
    const I offset = iadd(imul(j, pitch), shiftLeft(i, 2));
    return comparePass(smp, dref, gatherFloats(base, offset), one);
  };
  if (filter == VK_FILTER_NEAREST) {
    return at(truncated(floorOf(texelCoordinateLanes<Rows>(s, lv.width))), truncated(floorOf(texelCoordinateLanes<Rows>(t, lv.height))));
  }
  const Footprint<Rows> f = footprint<Rows>(lv, s, t);
  const I i1 = iadd(f.i0, Rows::splatInt(1)), j1 = iadd(f.j0, Rows::splatInt(1));
  return bilinearSum(f, at(f.i0, f.j0), at(i1, f.j0), at(f.i0, j1), at(i1, j1));
}

}  // namespace
#endif

Quad sampleCompareQuad(const TextureView& view, const SamplerState& smp, const Quad& s, const Quad& t, const Quad& dref) {
  Quad r;
#if defined(__AVX2__)
  if (view.layerCount != 0 && view.levelCount != 0) {
    const LevelChoice c = chooseLevels(view, smp, 0.0f);
    if (compareFastPathApplies(view, smp, c)) {
      r.v = sampleCompareFast<QuadRows>(view.levels[c.hi], c.filter, smp, __m128(s.v), __m128(t.v), __m128(dref.v));
      return r;
    }
  }
#endif
  for (int l = 0; l < 4; ++l) r[l] = sampleCompareLod(view, smp, s[l], t[l], dref[l], 0.0f);
  return r;
}

QuadPair sampleComparePair(const TextureView& view, const SamplerState& smp, const QuadPair& s, const QuadPair& t, const QuadPair& dref) {
#if defined(__AVX2__)
  if (view.layerCount != 0 && view.levelCount != 0) {
    const LevelChoice c = chooseLevels(view, smp, 0.0f);  // λ = 0 for both quads: one choice
    if (compareFastPathApplies(view, smp, c)) {
      QuadPair r;
      r.v = sampleCompareFast<PairRows>(view.levels[c.hi], c.filter, smp, __m256(s.v), __m256(t.v), __m256(dref.v));
      return r;
    }
  }
#endif
  return pairOf(sampleCompareQuad(view, smp, quadOf(s, 0), quadOf(t, 0), quadOf(dref, 0)),
                sampleCompareQuad(view, smp, quadOf(s, 1), quadOf(t, 1), quadOf(dref, 1)));
}

[[gnu::flatten]] Vec4<Quad> sampleQuadLod(const TextureView& view, const SamplerState& smp, const Quad& s, const Quad& t, float lambda) {
  Vec4<Quad> r{Quad(0.0f), Quad(0.0f), Quad(0.0f), Quad(0.0f)};
  if (view.levelCount == 0 || view.layerCount == 0) return r;
  // As sampleLod on each lane (layer 0), with the level choice made once.
  const LevelChoice c = chooseLevels(view, smp, lambda);
#if defined(__AVX2__)
  if (quadFastPathApplies(view, smp, c)) return sampleQuadFast(view, smp, c, s, t);
#endif
  auto texelAt = [&](const TextureLevel& lv, int32_t i, int32_t j) { return fetchTexel(view, lv, 0, i, j, smp); };
  for (int l = 0; l < 4; ++l) {
    const Vec4<float> v = sampleChosen(view, c, smp, s[l], t[l], texelAt);
    r.x[l] = v.x;
    r.y[l] = v.y;
    r.z[l] = v.z;
    r.w[l] = v.w;
  }
  return r;
}

namespace {

// samplePairLod's body with the plan of (view, smp), inlined into
// samplePairImplicit too (no call, no copy of the result through memory
// between the two).
[[gnu::always_inline]] inline Vec4<QuadPair> samplePairPlanned(const TextureView& view, const SamplerState& smp, const SamplePlan& plan,
                                                               const QuadPair& s, const QuadPair& t, float lambda0, float lambda1) {
  if (plan.empty) return {QuadPair(0.0f), QuadPair(0.0f), QuadPair(0.0f), QuadPair(0.0f)};
#if defined(__AVX2__)
  // quadFastPathApplies and the REPEAT case of samplePairFast from the
  // plan's level masks.
  auto served = [&](const LevelChoice& c) __attribute__((always_inline)) {
    return filterServed(c.filter) && ((plan.fastLevels >> c.hi) & (plan.fastLevels >> c.lo) & 1u) != 0;
  };
  auto fast = [&](const LevelChoice& c0, const LevelChoice& c1) __attribute__((always_inline)) {
    const bool repeat = c0.filter == VK_FILTER_LINEAR && ((plan.repeatLevels >> c0.hi) & (plan.repeatLevels >> c0.lo) & 1u) != 0;
    return repeat ? samplePairFast<true>(view, smp, c0, c1, s, t) : samplePairFastAnyAddress(view, smp, c0, c1, s, t);
  };
  // Equal λs (every magnified pair: both 0 plus the bias) make equal
  // choices (+0 and -0 included: the same levels and filter, and a zero
  // weight either way), so the second is not made again, and λ = ±0 takes
  // the plan's. Each branch inlines the fast path: one choice passed twice
  // stays in registers, where a copy of it selected by λ would go through
  // the stack (stored field by field, loaded whole: a store-forwarding
  // stall).
  if (lambda1 == lambda0) {
    if (lambda0 == 0.0f) {
      if (served(plan.atZero)) return fast(plan.atZero, plan.atZero);
    } else {
      const LevelChoice c0 = chooseLevels(view, smp, lambda0);
      if (served(c0)) return fast(c0, c0);
    }
  } else {
    const LevelChoice c0 = chooseLevels(view, smp, lambda0), c1 = chooseLevels(view, smp, lambda1);
    if (c0.filter == c1.filter && c0.hi == c1.hi && c0.lo == c1.lo && served(c0)) return fast(c0, c1);
  }
#endif
  return pairOf(sampleQuadLod(view, smp, quadOf(s, 0), quadOf(t, 0), lambda0), sampleQuadLod(view, smp, quadOf(s, 1), quadOf(t, 1), lambda1));
}

// ρmax² of a quad, scaled to level 0's texels (NaN passes through).
float quadRho2(const TextureView& view, const Quad& s, const Quad& t) {
  const float w = static_cast<float>(view.levels[0].width), h = static_cast<float>(view.levels[0].height);
  const float dsdx = (s[1] - s[0]) * w, dtdx = (t[1] - t[0]) * h;
  const float dsdy = (s[2] - s[0]) * w, dtdy = (t[2] - t[0]) * h;
  return std::max(dsdx * dsdx + dtdx * dtdx, dsdy * dsdy + dtdy * dtdy);
}

// quadRho2 of both quads of a pair at once, lane by lane the same
// operations (differences to lane 0 of each quad in lanes 1 and 2, scaled,
// squared and summed; std::max(a, b) is maxps(b, a), NaN included): quad
// h's value in rho2[h].
void pairRho2(const TextureView& view, const QuadPair& s, const QuadPair& t, float (&rho2)[2]) {
#if defined(__AVX2__)
  const __m256 sv = __m256(s.v), tv = __m256(t.v);
  const __m256 ds = (sv - _mm256_permute_ps(sv, 0x00)) * widthLanes(view.levels[0]);
  const __m256 dt = (tv - _mm256_permute_ps(tv, 0x00)) * heightLanes(view.levels[0]);
  const __m256 sum = ds * ds + dt * dt;  // lane 1 of a quad: along x, lane 2: along y
  const __m256 m = _mm256_max_ps(_mm256_permute_ps(sum, 0xaa), sum);  // lane 1: std::max(x, y)
  rho2[0] = _mm256_cvtss_f32(_mm256_permute_ps(m, 0x55));
  rho2[1] = _mm_cvtss_f32(_mm_permute_ps(_mm256_extractf128_ps(m, 1), 0x55));
#else
  for (int h = 0; h < 2; ++h) rho2[h] = quadRho2(view, quadOf(s, h), quadOf(t, h));
#endif
}

float lodOfRho2(float rho2, LodPrecision precision) {
  if (std::isnan(rho2)) return 0.0f;
  if (precision == LodPrecision::FastLog2 && rho2 > 0.0f && std::isfinite(rho2)) return 0.5f * fastLog2(rho2);
  const float planted = mutation::on(mutation::Mutant::LodBiasUp) ? 0.1f : mutation::on(mutation::Mutant::LodBiasDown) ? -0.1f : 0.0f;
  return 0.5f * std::log2(rho2) + planted;  // log2(ρmax); -inf for a constant coordinate (magnification)
}

// samplePairImplicit's λ for a quad of ρmax² rho2. A quad with ρ² ≤ 1 has
// λ ≤ 0 in both precisions (both logarithms are monotone and 0 at 1). When
// neither bias can raise λ (noRaise), every λ ≤ 0 gets the level choice
// λ = 0 gets (chooseLevels: the magnification filter, d = clamp(λ, 0, q) =
// 0, or minLod when that is above 0), so such a quad skips the logarithm;
// the samples are the same bit for bit.
float implicitLambda(float rho2, bool noRaise, LodPrecision precision, float bias) {
  return (noRaise && rho2 <= 1.0f ? 0.0f : lodOfRho2(rho2, precision)) + bias;
}

#if defined(__AVX2__)
// Whether the batch path serves choice c: LINEAR on levels that are both
// REPEAT on power-of-two sizes and served (samplePairFast<true>), from the
// decoded copy.
bool batchServes(const TextureView& view, const SamplePlan& plan, const LevelChoice& c) {
  return c.filter == VK_FILTER_LINEAR && view.levels[c.hi].decoded != nullptr &&
         ((plan.fastLevels >> c.hi) & (plan.fastLevels >> c.lo) & (plan.repeatLevels >> c.hi) & (plan.repeatLevels >> c.lo) & 1u) != 0;
}
#endif

}  // namespace

SamplePlan planSampling(const TextureView& view, const SamplerState& smp) {
  SamplePlan p;
  p.ready = true;
  p.empty = view.levelCount == 0 || view.layerCount == 0;
  if (p.empty) return p;
  p.noRaise = std::clamp(smp.mipLodBias, -kMaxSamplerLodBias, kMaxSamplerLodBias) <= 0.0f;
  p.atZero = chooseLevels(view, smp, 0.0f);
#if defined(__AVX2__)
  const bool repeat = smp.addressModeU == VK_SAMPLER_ADDRESS_MODE_REPEAT && smp.addressModeV == VK_SAMPLER_ADDRESS_MODE_REPEAT;
  for (uint32_t l = 0; l < view.levelCount && l < kMaxMipLevels; ++l) {
    const uint32_t w = view.levels[l].width, h = view.levels[l].height;
    if (levelServed(view, smp, l)) p.fastLevels = static_cast<uint16_t>(p.fastLevels | 1u << l);
    if (repeat && (w & (w - 1)) == 0 && (h & (h - 1)) == 0) p.repeatLevels = static_cast<uint16_t>(p.repeatLevels | 1u << l);
  }
#endif
  return p;
}

Vec4<QuadPair> samplePairLod(const TextureView& view, const SamplerState& smp, const QuadPair& s, const QuadPair& t, float lambda0,
                             float lambda1) {
  return samplePairPlanned(view, smp, planSampling(view, smp), s, t, lambda0, lambda1);
}

float quadLod(const TextureView& view, const Quad& s, const Quad& t, LodPrecision precision) {
  if (view.levelCount == 0) return 0.0f;
  return lodOfRho2(quadRho2(view, s, t), precision);
}

Vec4<QuadPair> samplePairImplicit(const TextureView& view, const SamplerState& smp, const SamplePlan& plan, const QuadPair& s,
                                  const QuadPair& t, float bias) {
  if (!plan.ready) return samplePairImplicit(view, smp, planSampling(view, smp), s, t, bias);
  if (plan.empty) return {QuadPair(0.0f), QuadPair(0.0f), QuadPair(0.0f), QuadPair(0.0f)};
  const bool noRaise = bias <= 0.0f && plan.noRaise;
  float rho2[2];
  pairRho2(view, s, t, rho2);
  return samplePairPlanned(view, smp, plan, s, t, implicitLambda(rho2[0], noRaise, smp.lodPrecision, bias),
                           implicitLambda(rho2[1], noRaise, smp.lodPrecision, bias));
}

Vec4<QuadPair> samplePairImplicit(const TextureView& view, const SamplerState& smp, const QuadPair& s, const QuadPair& t, float bias) {
  return samplePairImplicit(view, smp, planSampling(view, smp), s, t, bias);
}

namespace {

// samplePairsImplicit's body, in both entry points below.
[[gnu::always_inline]] inline void samplePairsBody(const TextureView& view, const SamplerState& smp, const SamplePlan& plan, const QuadPair* s,
                                                   const QuadPair* t, float bias, uint32_t count, Vec4<QuadPair>* out) {
#if defined(__AVX2__)
  constexpr int K = kMaxPairsPerBatch;
  if (count == K && plan.ready && !plan.empty) {
    // The λ and level choices of samplePairImplicit and samplePairPlanned
    // (λ = 0 takes plan.atZero; a choice at -0 differs from it at most in
    // the sign of a zero weight, which mixes nothing either way).
    const bool noRaise = bias <= 0.0f && plan.noRaise;
    float rho2[K][2];
    bool magnified = noRaise && bias == 0.0f;
    for (int k = 0; k < K; ++k) {
      pairRho2(view, s[k], t[k], rho2[k]);
      magnified = magnified && rho2[k][0] <= 1.0f && rho2[k][1] <= 1.0f;
    }
    // Every quad magnified (the common case, kept apart): every λ is 0.
    if (magnified) {
      const LevelChoice& z = plan.atZero;
      Rgba8x2 values[K];
      if (batchServes(view, plan, z) && !mixesLevels(z, z) && bilinear8RepeatBatch<K>(view.levels[z.hi], s, t, values)) {
        for (int k = 0; k < K; ++k) out[k] = pairValue(values[k]);
        return;
      }
    }
    LevelChoice c[K][2];
    for (int k = 0; k < K; ++k) {
      for (int h = 0; h < 2; ++h) {
        const float lambda = implicitLambda(rho2[k][h], noRaise, smp.lodPrecision, bias);
        c[k][h] = lambda == 0.0f ? plan.atZero : chooseLevels(view, smp, lambda);
      }
    }
    // The batch path: every quad on the same two levels, LINEAR, REPEAT on
    // power-of-two levels with the decoded copy (samplePairFast<true>), no
    // lane's columns wrapping on either level (bilinear8Repeat's adjacent
    // case). Anything else goes pair by pair.
    const uint32_t hi = c[0][0].hi, lo = c[0][0].lo;
    bool batch = batchServes(view, plan, c[0][0]);
    bool mix = false;
    for (int k = 0; k < K && batch; ++k) {
      for (int h = 0; h < 2; ++h) batch = batch && c[k][h].filter == VK_FILTER_LINEAR && c[k][h].hi == hi && c[k][h].lo == lo;
      mix = mix || mixesLevels(c[k][0], c[k][1]);
    }
    Rgba8x2 hiValues[K], loValues[K];
    if (batch && bilinear8RepeatBatch<K>(view.levels[hi], s, t, hiValues) && (!mix || bilinear8RepeatBatch<K>(view.levels[lo], s, t, loValues))) {
      for (int k = 0; k < K; ++k) {
        if (mixesLevels(c[k][0], c[k][1])) mixLevels(hiValues[k], loValues[k], c[k][0], c[k][1]);
        out[k] = pairValue(hiValues[k]);
      }
      return;
    }
  }
#endif
  for (uint32_t k = 0; k < count; ++k) out[k] = samplePairImplicit(view, smp, plan, s[k], t[k], bias);
}

}  // namespace

void samplePairsImplicit(const TextureView& view, const SamplerState& smp, const SamplePlan& plan, const QuadPair* s, const QuadPair* t,
                         float bias, uint32_t count, Vec4<QuadPair>* out) {
  samplePairsBody(view, smp, plan, s, t, bias, count, out);
}

#if SOFTVK_SAMPLER_AVX512
// The helpers it inlines are generated for x86-64-v4 here: 32 vector
// registers hold a batch's four chains where 16 spilled.
[[gnu::target("arch=x86-64-v4")]] void samplePairsImplicitAvx512(const TextureView& view, const SamplerState& smp, const SamplePlan& plan,
                                                                 const QuadPair* s, const QuadPair* t, float bias, uint32_t count,
                                                                 Vec4<QuadPair>* out) {
  samplePairsBody(view, smp, plan, s, t, bias, count, out);
}
#endif

}  // namespace softvk
