// Output merger: blends fragment colours into the colour attachments and
// converts them to the attachments' formats ("The Framebuffer": blending,
// colour write mask, format conversion). Attachments without a target
// (VK_ATTACHMENT_UNUSED) are skipped.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/math.hpp"
#include "softvk/pipeline/state.hpp"
#include "softvk/pipeline/texel_address.hpp"

namespace softvk {

struct ColorTarget {
  std::byte* data = nullptr;  // nullptr: unused attachment; else the texel of (originX, originY) (texelAddress)
  size_t rowPitch = 0;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t texelBytes = 0;
  int32_t originX = 0, originY = 0;
};

struct OutputMergerOps {
  const ColorBlendState* blend = nullptr;
  const DynamicValues* dynamic = nullptr;
  bool dynamicBlendConstants = false;
  uint32_t colorCount = 0;
  std::array<ColorTarget, kMaxColorAttachments> color{};
};

// Writes one lane's colour to attachment `index` at pixel (x, y).
void writeColor(const OutputMergerOps& ops, uint32_t index, int32_t x, int32_t y, const Vec4<float>& color);

// Writes the covered lanes of the quad at (x, y); colors[i] is attachment i's
// output (lanes TL, TR, BL, BR). A single 8-bit UNORM RGBA/BGRA attachment
// with all channels written takes a fast path (whole quad on lanes, blend
// factors chosen once); everything else, and the fast path's tests, use
// writeQuadReference, lane by lane through writeColor. Both give
// bit-identical results. Quads never straddle the framebuffer's edge: the
// rasterizer only emits lanes inside it, but the fast path touches only
// covered lanes' texels.
void writeQuad(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors);
void writeQuadReference(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors);

}  // namespace softvk
