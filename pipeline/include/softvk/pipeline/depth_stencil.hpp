// Depth and stencil tests ("Stencil Test", "Depth Test"), in the spec's
// order: stencil test, then depth test, then the stencil op chosen by the two
// results, then the depth write. The fragment's depth is clamped to [0,1]
// (and to the viewport's range with depth clamp), then quantized to the
// attachment's format before it is compared. Without a depth (stencil)
// aspect the corresponding test passes and nothing is written.
#pragma once

#include <cstddef>
#include <algorithm>
#include <cstdint>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/state.hpp"
#include "softvk/pipeline/texel_address.hpp"

namespace softvk {

struct DepthStencilTarget {
  std::byte* data = nullptr;  // nullptr: no depth/stencil attachment; else the texel of (originX, originY) (texelAddress)
  size_t rowPitch = 0;
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t texelBytes = 0;
  bool depthAttached = true;    // the depth aspect takes part (a stencil-only attachment clears this)
  bool stencilAttached = true;  // the stencil aspect takes part
  int32_t originX = 0, originY = 0;
};

struct DepthStencilOps {
  const DepthStencilState* state = nullptr;
  const DynamicValues* dynamic = nullptr;
  DepthStencilTarget target;
  bool depthClamp = false;
  float viewportMinDepth = 0.0f, viewportMaxDepth = 1.0f;
};

bool compare(VkCompareOp op, float reference, float stored);
bool compareStencil(VkCompareOp op, uint32_t reference, uint32_t stored, uint32_t compareMask);
uint8_t applyStencilOp(VkStencilOp op, uint8_t stored, uint8_t reference);

// The depth a fragment carries into the test: clamped as the spec requires
// (NaN stays NaN and fails every ordered compare).
inline float fragmentDepth(const DepthStencilOps& ops, float z) {
  z = std::clamp(z, 0.0f, 1.0f);
  if (ops.depthClamp) {
    z = std::clamp(z, std::min(ops.viewportMinDepth, ops.viewportMaxDepth), std::max(ops.viewportMinDepth, ops.viewportMaxDepth));
  }
  return z;
}

// Tests the covered lanes (mask bits) of the quad at (x, y) with depths z[4]
// and returns the lanes that pass; performs stencil and depth writes.
// D32_SFLOAT depth without stencil and an ordering compare op takes a fast
// path specialized per op; depthStencilQuadReference is the general lane by
// lane version the fast path is tested against (bit-identical).
uint32_t depthStencilQuad(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z,
                          bool frontFacing);
uint32_t depthStencilQuadReference(const DepthStencilOps& ops, int32_t x, int32_t y, uint32_t mask, const float* z,
                                   bool frontFacing);

}  // namespace softvk
