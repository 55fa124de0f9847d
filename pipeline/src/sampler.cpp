// Texture sampling per the Vulkan spec's "Textures and Samplers" chapter.
#include "softvk/pipeline/sampler.hpp"

#include <algorithm>
#include <cmath>

#include "softvk/pipeline/depth_stencil.hpp"
#include "softvk/pipeline/format.hpp"

namespace softvk {
namespace {

constexpr float kMaxSamplerLodBias = 16.0f;
constexpr float kCoordLimit = 1073741824.0f;  // 2^30 texels: beyond this every wrap is well defined anyway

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

struct LevelChoice {
  VkFilter filter;
  uint32_t hi, lo;
  float delta;  // weight of `lo`
};

LevelChoice chooseLevels(const TextureView& view, const SamplerState& smp, float lambdaBase) {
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

float fastLog2(float x) {
  int e;
  const float f = std::frexp(x, &e);  // x = f·2^e, f in [0.5, 1): mantissa 2f in [1, 2)
  return static_cast<float>(e - 1) + (2.0f * f - 1.0f);
}

[[gnu::flatten]] Vec4<Quad> sampleQuadLod(const TextureView& view, const SamplerState& smp, const Quad& s, const Quad& t, float lambda) {
  Vec4<Quad> r{Quad(0.0f), Quad(0.0f), Quad(0.0f), Quad(0.0f)};
  if (view.levelCount == 0 || view.layerCount == 0) return r;
  // As sampleLod on each lane (layer 0), with the level choice made once.
  const LevelChoice c = chooseLevels(view, smp, lambda);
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

float quadLod(const TextureView& view, const Quad& s, const Quad& t, LodPrecision precision) {
  if (view.levelCount == 0) return 0.0f;
  const float w = static_cast<float>(view.levels[0].width), h = static_cast<float>(view.levels[0].height);
  const float dsdx = (s[1] - s[0]) * w, dtdx = (t[1] - t[0]) * h;
  const float dsdy = (s[2] - s[0]) * w, dtdy = (t[2] - t[0]) * h;
  const float rho2 = std::max(dsdx * dsdx + dtdx * dtdx, dsdy * dsdy + dtdy * dtdy);
  if (std::isnan(rho2)) return 0.0f;
  if (precision == LodPrecision::FastLog2 && rho2 > 0.0f && std::isfinite(rho2)) return 0.5f * fastLog2(rho2);
  return 0.5f * std::log2(rho2);  // log2(ρmax); -inf for a constant coordinate (magnification)
}

}  // namespace softvk
