// Formats: which VkFormats softvk supports, their texel layout, and the
// conversions between stored texels and shader values.
//
// Conversions follow the Vulkan spec ("Fixed-Point Data Conversions",
// "sRGB transfer functions"): UNORM writes clamp to [0,1] and round to the
// nearest integer (ties to even, NaN to 0); UNORM reads are c/(2^b-1); sRGB
// writes use the exact sRGB curve, rounded to nearest; half floats round to
// nearest even. Depth: D16/D24 store round(clamp(z)·(2^b-1)) exactly.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/math.hpp"

namespace softvk {

enum class FormatClass : uint8_t { Unsupported, Color, Depth, DepthStencil, Vertex, Index };
enum class NumericType : uint8_t { Unorm, Srgb, Sfloat, Uint };

struct FormatInfo {
  VkFormat format = VK_FORMAT_UNDEFINED;
  std::string_view name;
  FormatClass klass = FormatClass::Unsupported;
  NumericType numeric = NumericType::Unorm;
  uint8_t texelBytes = 0;    // bytes per texel (depth/stencil: the packed size in memory)
  uint8_t components = 0;    // colour/vertex components stored
  uint8_t componentBits = 0; // bits per component (depth: depth bits)
  bool bgra = false;         // components stored B, G, R, A
  bool renderable = false;   // usable as a colour or depth/stencil attachment
  bool sampleable = false;   // usable through a sampler
  bool hasDepth = false;
  bool hasStencil = false;
};

// Info for any VkFormat; unsupported ones have klass == Unsupported.
const FormatInfo& formatInfo(VkFormat format);
// Every format softvk supports, one entry per use (R32_SFLOAT is a colour
// and a vertex format): the one list the scene format, the CLI and the
// tests read.
std::span<const FormatInfo> supportedFormats();
std::string_view formatName(VkFormat format);

// ----------------------------------------------------- scalar conversions ---

// round(clamp(f,0,1)·(2^bits-1)) with ties to even; NaN gives 0.
uint32_t floatToUnorm(float f, int bits);
inline float unormToFloat(uint32_t c, int bits) {
  return static_cast<float>(c) / static_cast<float>((1u << bits) - 1u);
}
// Exact sRGB encode of a linear value, to 8 bits: the integer nearest to
// 255·EOTF⁻¹(clamp(x,0,1)), decided against thresholds computed in double.
uint8_t linearToSrgb8(float linear);
// Exact decode of an 8-bit sRGB code (a table computed in double).
float srgb8ToLinear(uint8_t code);
const float* srgb8DecodeTable();  // the 256 entries srgb8ToLinear returns
// IEEE binary16 <-> binary32, round to nearest even, NaN kept NaN.
uint16_t floatToHalf(float f);
float halfToFloat(uint16_t h);

// ------------------------------------------------------ texel conversions ---

// Decode one colour texel to RGBA float (missing components: 0,0,0,1).
Vec4<float> loadColor(VkFormat format, const std::byte* texel);
// Encode RGBA float into one colour texel (clamping/rounding per the format).
void storeColor(VkFormat format, std::byte* texel, const Vec4<float>& rgba);

// Depth in [0,1] as float; stencil as uint8.
float loadDepth(VkFormat format, const std::byte* texel);
void storeDepth(VkFormat format, std::byte* texel, float depth);
uint8_t loadStencil(VkFormat format, const std::byte* texel);
void storeStencil(VkFormat format, std::byte* texel, uint8_t stencil);
// The value a depth test sees after a store: z quantized to the format.
float quantizeDepth(VkFormat format, float depth);

// Vertex attribute fetch: decode `format` at `data` into a Vec4 with the
// Vulkan fill rule (missing components 0,0,0,1). R32_UINT yields the integer
// converted to float in x (softvk's shaders take integer attributes as float
// values; exact up to 2^24).
Vec4<float> loadAttribute(VkFormat format, const std::byte* data);

}  // namespace softvk
