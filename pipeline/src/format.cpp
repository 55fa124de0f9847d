// Format table and conversions. See format.hpp for the rules.
#include "softvk/pipeline/mutation.hpp"
#include "softvk/pipeline/format.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>

namespace softvk {
namespace {

using FC = FormatClass;
using NT = NumericType;

// clang-format off
constexpr std::array kFormats = {
  //          format                          name                 class            numeric   bytes comps bits  bgra   rend   samp   depth  stencil
  FormatInfo{VK_FORMAT_R8G8B8A8_UNORM,      "R8G8B8A8_UNORM",      FC::Color,       NT::Unorm,  4, 4, 8,  false, true,  true,  false, false},
  FormatInfo{VK_FORMAT_R8G8B8A8_SRGB,       "R8G8B8A8_SRGB",       FC::Color,       NT::Srgb,   4, 4, 8,  false, true,  true,  false, false},
  FormatInfo{VK_FORMAT_B8G8R8A8_UNORM,      "B8G8R8A8_UNORM",      FC::Color,       NT::Unorm,  4, 4, 8,  true,  true,  true,  false, false},
  FormatInfo{VK_FORMAT_B8G8R8A8_SRGB,       "B8G8R8A8_SRGB",       FC::Color,       NT::Srgb,   4, 4, 8,  true,  true,  true,  false, false},
  FormatInfo{VK_FORMAT_R32G32B32A32_SFLOAT, "R32G32B32A32_SFLOAT", FC::Color,       NT::Sfloat, 16, 4, 32, false, true,  true,  false, false},
  FormatInfo{VK_FORMAT_R16G16B16A16_SFLOAT, "R16G16B16A16_SFLOAT", FC::Color,       NT::Sfloat, 8, 4, 16, false, true,  true,  false, false},
  FormatInfo{VK_FORMAT_R32_SFLOAT,          "R32_SFLOAT",          FC::Color,       NT::Sfloat, 4, 1, 32, false, true,  true,  false, false},
  FormatInfo{VK_FORMAT_D32_SFLOAT,          "D32_SFLOAT",          FC::Depth,       NT::Sfloat, 4, 1, 32, false, true,  true,  true,  false},
  FormatInfo{VK_FORMAT_D16_UNORM,           "D16_UNORM",           FC::Depth,       NT::Unorm,  2, 1, 16, false, true,  true,  true,  false},
  FormatInfo{VK_FORMAT_D24_UNORM_S8_UINT,   "D24_UNORM_S8_UINT",   FC::DepthStencil, NT::Unorm, 4, 2, 24, false, true,  true,  true,  true},
  FormatInfo{VK_FORMAT_R32_SFLOAT,          "R32_SFLOAT",          FC::Vertex,      NT::Sfloat, 4, 1, 32, false, false, false, false, false},
  FormatInfo{VK_FORMAT_R32G32_SFLOAT,       "R32G32_SFLOAT",       FC::Vertex,      NT::Sfloat, 8, 2, 32, false, false, false, false, false},
  FormatInfo{VK_FORMAT_R32G32B32_SFLOAT,    "R32G32B32_SFLOAT",    FC::Vertex,      NT::Sfloat, 12, 3, 32, false, false, false, false, false},
  FormatInfo{VK_FORMAT_R32_UINT,            "R32_UINT",            FC::Vertex,      NT::Uint,   4, 1, 32, false, false, false, false, false},
};
// clang-format on

constexpr FormatInfo kUnsupported{};

// Linear-value thresholds: code k is chosen for x in [t[k-1], t[k]), where
// t[k] is the linear value whose sRGB encoding is exactly (k + 0.5)/255.
struct SrgbTables {
  std::array<float, 255> encodeThreshold{};
  std::array<float, 256> decode{};
  SrgbTables() {
    for (int k = 0; k < 255; ++k) {
      double s = (k + 0.5) / 255.0;
      double lin = s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4);
      // The smallest float at or above the real threshold belongs to code k+1.
      float t = static_cast<float>(lin);
      if (static_cast<double>(t) < lin) t = std::nextafter(t, 2.0f);
      encodeThreshold[k] = t;
    }
    for (int c = 0; c < 256; ++c) {
      double s = c / 255.0;
      decode[c] = static_cast<float>(s <= 0.04045 ? s / 12.92 : std::pow((s + 0.055) / 1.055, 2.4));
    }
  }
};
const SrgbTables& srgbTables() {
  static const SrgbTables tables;
  return tables;
}

template <class T> T readAs(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}
template <class T> void writeAs(std::byte* p, T v) { std::memcpy(p, &v, sizeof(T)); }

}  // namespace

namespace {
const FormatInfo& searchFormat(VkFormat format) {
  for (const FormatInfo& f : kFormats) {
    if (f.format == format && f.klass != FC::Vertex) return f;
  }
  for (const FormatInfo& f : kFormats) {
    if (f.format == format) return f;
  }
  return kUnsupported;
}
// Core formats have small enum values: a direct table for those (formatInfo
// is called per texel and per pixel on general paths).
constexpr uint32_t kDirectFormats = 256;
const std::array<const FormatInfo*, kDirectFormats>& directFormats() {
  static const std::array<const FormatInfo*, kDirectFormats> table = [] {
    std::array<const FormatInfo*, kDirectFormats> t{};
    for (uint32_t f = 0; f < kDirectFormats; ++f) t[f] = &searchFormat(static_cast<VkFormat>(f));
    return t;
  }();
  return table;
}
}  // namespace

std::span<const FormatInfo> supportedFormats() { return kFormats; }

const FormatInfo& formatInfo(VkFormat format) {
  const auto index = static_cast<uint32_t>(format);
  if (index < kDirectFormats) return *directFormats()[index];
  return searchFormat(format);
}

const float* srgb8DecodeTable() { return srgbTables().decode.data(); }

std::string_view formatName(VkFormat format) {
  const FormatInfo& f = formatInfo(format);
  return f.klass == FC::Unsupported ? std::string_view("unsupported format") : f.name;
}

uint32_t floatToUnorm(float f, int bits) {
  const double maxv = static_cast<double>((1u << bits) - 1u);
  if (!(f > 0.0f)) return 0;  // also NaN
  if (f >= 1.0f) return static_cast<uint32_t>(maxv);
  if (bits == 24 && mutation::on(mutation::Mutant::D24Truncates)) return static_cast<uint32_t>(static_cast<double>(f) * maxv);
  // f·maxv in double is exact for bits <= 24, so the rounding is the only one.
  return static_cast<uint32_t>(std::nearbyint(static_cast<double>(f) * maxv));
}

uint8_t linearToSrgb8(float linear) {
  if (mutation::on(mutation::Mutant::SrgbEncodeOff)) return static_cast<uint8_t>(floatToUnorm(linear, 8));
  if (!(linear > 0.0f)) return 0;
  const auto& t = srgbTables().encodeThreshold;
  return static_cast<uint8_t>(std::upper_bound(t.begin(), t.end(), linear) - t.begin());
}

float srgb8ToLinear(uint8_t code) { return srgbTables().decode[code]; }

uint16_t floatToHalf(float f) {
  const uint32_t x = std::bit_cast<uint32_t>(f);
  const uint32_t sign = (x >> 16) & 0x8000u;
  const uint32_t absx = x & 0x7fffffffu;
  if (absx >= 0x7f800000u) {  // Inf or NaN
    return static_cast<uint16_t>(sign | 0x7c00u | (absx > 0x7f800000u ? 0x200u : 0u));
  }
  if (absx >= 0x477ff000u) return static_cast<uint16_t>(sign | 0x7c00u);  // rounds to Inf
  if (absx < 0x38800000u) {  // half subnormal or zero: value = m · 2^-24
    const float a = std::bit_cast<float>(absx);
    // a·2^24 is exact; nearbyint rounds to nearest even.
    return static_cast<uint16_t>(sign | static_cast<uint32_t>(std::nearbyint(a * 16777216.0f)));
  }
  // Normal: rebias the exponent and round the mantissa to 10 bits, ties to even.
  uint32_t mant = absx & 0x7fffffu;
  uint32_t exp = (absx >> 23) - 127 + 15;
  uint32_t h = (exp << 10) | (mant >> 13);
  const uint32_t rest = mant & 0x1fffu;
  if (rest > 0x1000u || (rest == 0x1000u && (h & 1u))) ++h;  // a carry into the exponent is correct
  return static_cast<uint16_t>(sign | h);
}

float halfToFloat(uint16_t h) {
  const uint32_t sign = static_cast<uint32_t>(h & 0x8000u) << 16;
  const uint32_t exp = (h >> 10) & 0x1fu;
  const uint32_t mant = h & 0x3ffu;
  if (exp == 0) {
    const float v = static_cast<float>(mant) * (1.0f / 16777216.0f);
    return sign ? -v : v;
  }
  if (exp == 31) return std::bit_cast<float>(sign | 0x7f800000u | (mant << 13));
  return std::bit_cast<float>(sign | ((exp - 15 + 127) << 23) | (mant << 13));
}

Vec4<float> loadColor(VkFormat format, const std::byte* p) {
  switch (format) {
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_UNORM: {
      const auto* b = reinterpret_cast<const uint8_t*>(p);
      Vec4<float> c{unormToFloat(b[0], 8), unormToFloat(b[1], 8), unormToFloat(b[2], 8), unormToFloat(b[3], 8)};
      if (format == VK_FORMAT_B8G8R8A8_UNORM) std::swap(c.x, c.z);
      return c;
    }
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_SRGB: {
      const auto* b = reinterpret_cast<const uint8_t*>(p);
      Vec4<float> c{srgb8ToLinear(b[0]), srgb8ToLinear(b[1]), srgb8ToLinear(b[2]), unormToFloat(b[3], 8)};
      if (format == VK_FORMAT_B8G8R8A8_SRGB) std::swap(c.x, c.z);
      return c;
    }
    case VK_FORMAT_R32G32B32A32_SFLOAT:
      return {readAs<float>(p), readAs<float>(p + 4), readAs<float>(p + 8), readAs<float>(p + 12)};
    case VK_FORMAT_R16G16B16A16_SFLOAT:
      return {halfToFloat(readAs<uint16_t>(p)), halfToFloat(readAs<uint16_t>(p + 2)),
              halfToFloat(readAs<uint16_t>(p + 4)), halfToFloat(readAs<uint16_t>(p + 6))};
    case VK_FORMAT_R32_SFLOAT:
      return {readAs<float>(p), 0.0f, 0.0f, 1.0f};
    default:
      return {0.0f, 0.0f, 0.0f, 0.0f};
  }
}

void storeColor(VkFormat format, std::byte* p, const Vec4<float>& c) {
  switch (format) {
    case VK_FORMAT_R8G8B8A8_UNORM:
    case VK_FORMAT_B8G8R8A8_UNORM: {
      auto* b = reinterpret_cast<uint8_t*>(p);
      const bool bgra = format == VK_FORMAT_B8G8R8A8_UNORM;
      b[bgra ? 2 : 0] = static_cast<uint8_t>(floatToUnorm(c.x, 8));
      b[1] = static_cast<uint8_t>(floatToUnorm(c.y, 8));
      b[bgra ? 0 : 2] = static_cast<uint8_t>(floatToUnorm(c.z, 8));
      b[3] = static_cast<uint8_t>(floatToUnorm(c.w, 8));
      return;
    }
    case VK_FORMAT_R8G8B8A8_SRGB:
    case VK_FORMAT_B8G8R8A8_SRGB: {
      auto* b = reinterpret_cast<uint8_t*>(p);
      const bool bgra = format == VK_FORMAT_B8G8R8A8_SRGB;
      b[bgra ? 2 : 0] = linearToSrgb8(c.x);
      b[1] = linearToSrgb8(c.y);
      b[bgra ? 0 : 2] = linearToSrgb8(c.z);
      b[3] = static_cast<uint8_t>(floatToUnorm(c.w, 8));
      return;
    }
    case VK_FORMAT_R32G32B32A32_SFLOAT:
      writeAs(p, c.x); writeAs(p + 4, c.y); writeAs(p + 8, c.z); writeAs(p + 12, c.w);
      return;
    case VK_FORMAT_R16G16B16A16_SFLOAT:
      writeAs(p, floatToHalf(c.x)); writeAs(p + 2, floatToHalf(c.y));
      writeAs(p + 4, floatToHalf(c.z)); writeAs(p + 6, floatToHalf(c.w));
      return;
    case VK_FORMAT_R32_SFLOAT:
      writeAs(p, c.x);
      return;
    default:
      return;
  }
}

float loadDepth(VkFormat format, const std::byte* p) {
  switch (format) {
    case VK_FORMAT_D32_SFLOAT: return readAs<float>(p);
    case VK_FORMAT_D16_UNORM: return unormToFloat(readAs<uint16_t>(p), 16);
    case VK_FORMAT_D24_UNORM_S8_UINT: return unormToFloat(readAs<uint32_t>(p) & 0xffffffu, 24);
    default: return 0.0f;
  }
}

void storeDepth(VkFormat format, std::byte* p, float z) {
  switch (format) {
    case VK_FORMAT_D32_SFLOAT: writeAs(p, z); return;
    case VK_FORMAT_D16_UNORM: writeAs(p, static_cast<uint16_t>(floatToUnorm(z, 16))); return;
    case VK_FORMAT_D24_UNORM_S8_UINT: {
      const uint32_t old = readAs<uint32_t>(p);
      writeAs(p, (old & 0xff000000u) | floatToUnorm(z, 24));
      return;
    }
    default: return;
  }
}

uint8_t loadStencil(VkFormat format, const std::byte* p) {
  return format == VK_FORMAT_D24_UNORM_S8_UINT ? static_cast<uint8_t>(readAs<uint32_t>(p) >> 24) : 0;
}

void storeStencil(VkFormat format, std::byte* p, uint8_t s) {
  if (format != VK_FORMAT_D24_UNORM_S8_UINT) return;
  const uint32_t old = readAs<uint32_t>(p);
  writeAs(p, (old & 0xffffffu) | (static_cast<uint32_t>(s) << 24));
}

float quantizeDepth(VkFormat format, float z) {
  switch (format) {
    case VK_FORMAT_D16_UNORM: return unormToFloat(floatToUnorm(z, 16), 16);
    case VK_FORMAT_D24_UNORM_S8_UINT: return unormToFloat(floatToUnorm(z, 24), 24);
    default: return z;
  }
}

Vec4<float> loadAttribute(VkFormat format, const std::byte* p) {
  switch (format) {
    case VK_FORMAT_R32_SFLOAT: return {readAs<float>(p), 0.0f, 0.0f, 1.0f};
    case VK_FORMAT_R32G32_SFLOAT: return {readAs<float>(p), readAs<float>(p + 4), 0.0f, 1.0f};
    case VK_FORMAT_R32G32B32_SFLOAT: return {readAs<float>(p), readAs<float>(p + 4), readAs<float>(p + 8), 1.0f};
    case VK_FORMAT_R32G32B32A32_SFLOAT:
      return {readAs<float>(p), readAs<float>(p + 4), readAs<float>(p + 8), readAs<float>(p + 12)};
    case VK_FORMAT_R8G8B8A8_UNORM: return loadColor(format, p);
    case VK_FORMAT_R32_UINT: return {static_cast<float>(readAs<uint32_t>(p)), 0.0f, 0.0f, 1.0f};
    default: return {0.0f, 0.0f, 0.0f, 1.0f};
  }
}

}  // namespace softvk
