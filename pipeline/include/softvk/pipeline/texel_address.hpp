// Where a target's texel lives. A target (ColorTarget, DepthStencilTarget,
// a queued clear's copy of one) names the texel of pixel (originX, originY)
// by `data`, and rows of `rowPitch` bytes from there: an image has origin
// (0, 0); a tile buffer has the origin of its tile, so that the back end
// addresses it with the same pixel coordinates as the image, without a
// pointer outside the buffer (as llvmpipe's lp_rast_get_color_block_pointer
// addresses a tile from the tile's own corner).
#pragma once

#include <cstddef>
#include <cstdint>

namespace softvk {

template <class Target>
inline std::byte* texelAddress(const Target& t, int32_t x, int32_t y) {
  return t.data + static_cast<size_t>(y - t.originY) * t.rowPitch + static_cast<size_t>(x - t.originX) * t.texelBytes;
}

// The same for a target whose texels are known to be kTexelBytes bytes.
template <size_t kTexelBytes, class Target>
inline std::byte* texelAddress(const Target& t, int32_t x, int32_t y) {
  return t.data + static_cast<size_t>(y - t.originY) * t.rowPitch + static_cast<size_t>(x - t.originX) * kTexelBytes;
}

}  // namespace softvk
