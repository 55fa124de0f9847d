// Colour blending ("Blending"): C = op(Cs·Sf, Cd·Df) per channel with every
// core VkBlendFactor and VkBlendOp, evaluated in float. For UNORM and sRGB
// attachments the source, destination and constants are clamped to [0,1]
// first; sRGB destinations are blended in linear space (format.hpp decodes
// them). Dual-source factors are not supported (rejected at pipeline
// creation).
#pragma once

#include <array>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/math.hpp"

namespace softvk {

// The factor for colour channel c (0..2) or alpha (c == 3).
float blendFactor(VkBlendFactor factor, int channel, const Vec4<float>& src, const Vec4<float>& dst,
                  const std::array<float, 4>& constants);
float blendOp(VkBlendOp op, float s, float sf, float d, float df);

Vec4<float> blend(const VkPipelineColorBlendAttachmentState& state, Vec4<float> src, Vec4<float> dst,
                  std::array<float, 4> constants, bool clampInputs);

// True when `factor` reads the blend constants.
bool usesBlendConstants(VkBlendFactor factor);

}  // namespace softvk
