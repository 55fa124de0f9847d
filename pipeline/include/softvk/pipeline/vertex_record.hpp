// The post-vertex-stage vertex record shared by clipper and setup: a flat
// array of floats per vertex, so any number of varyings moves without
// templates.
//   [0..3]  clip-space position x, y, z, w
//   [4..7]  window position x_f, y_f, z_f and 1/w_c (valid after viewport)
//   [8]     point size
//   [9..]   the varyings, one float each
// The viewport transform is "Controlling the Viewport": x_f = (p_x/2)·x_d +
// o_x. It is evaluated as lavapipe does (docs/lavapipe-rules.md §3.1/3.2): the
// vertex stage's path fuses the multiply-add, the clipper's does not.
#pragma once

#include <cmath>
#include <cstdint>

#include <vulkan/vulkan_core.h>

namespace softvk {

inline constexpr uint32_t kClipX = 0, kClipW = 3;
inline constexpr uint32_t kWinX = 4, kWinY = 5, kWinZ = 6, kWinOOW = 7;
inline constexpr uint32_t kPointSize = 8;
inline constexpr uint32_t kVaryingBase = 9;

constexpr uint32_t vertexStride(uint32_t varyingCount) { return kVaryingBase + varyingCount; }

struct ViewportTransform {
  float scaleX = 0, translateX = 0, scaleY = 0, translateY = 0, scaleZ = 0, translateZ = 0;

  static ViewportTransform from(const VkViewport& vp) {
    ViewportTransform t;
    t.scaleX = 0.5f * vp.width;
    t.translateX = 0.5f * vp.width + vp.x;
    t.scaleY = 0.5f * vp.height;
    t.translateY = 0.5f * vp.height + vp.y;
    // Depth terms computed in double, then stored as float.
    t.scaleZ = static_cast<float>(static_cast<double>(vp.maxDepth) - static_cast<double>(vp.minDepth));
    t.translateZ = vp.minDepth;
    return t;
  }

  // The vertex stage's transform: one true divide, then fused multiply-adds.
  void applyFused(float* v) const {
    const float oow = 1.0f / v[kClipW];
    v[kWinX] = std::fma(v[0] * oow, scaleX, translateX);
    v[kWinY] = std::fma(v[1] * oow, scaleY, translateY);
    v[kWinZ] = std::fma(v[2] * oow, scaleZ, translateZ);
    v[kWinOOW] = oow;
  }
  // The clipper's transform for the vertices it creates: separate operations.
  void applyUnfused(float* v) const {
    const float oow = 1.0f / v[kClipW];
    v[kWinX] = v[0] * oow * scaleX + translateX;
    v[kWinY] = v[1] * oow * scaleY + translateY;
    v[kWinZ] = v[2] * oow * scaleZ + translateZ;
    v[kWinOOW] = oow;
  }
};

}  // namespace softvk
