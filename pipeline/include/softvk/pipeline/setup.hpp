// Primitive setup: from window-space vertex records to what the rasterizer
// and the interpolator need ("Basic Polygon Rasterization", "Depth Bias",
// "Basic Line Segment Rasterization", "Basic Point Rasterization").
//
// Positions are snapped to 1/256 pixel as RNE((x_f - 0.5)·256), so pixel
// centres sit at integer multiples of 256. Coverage is E_i > 0 for every edge
// function E_i = c_i + dcdy_i·(256·py) - dcdx_i·(256·px), evaluated in int64,
// where c_i already carries the top-left bias (left and top edges inclusive).
// Zero-area triangles are dropped. Attribute planes a = A0 + dadx·x + dady·y
// are set up in float from the unsnapped positions, in lavapipe's operation
// order (docs/lavapipe-rules.md §3.5), but not all from the same origin:
// - depth (z) from pixel (0, 0), as lavapipe: x = px, y = py, so stored
//   depth is lavapipe's bit for bit;
// - 1/w and the varyings from the primitive's origin pixel, the first of
//   its bounds: x = px - bounds.x0, y = py - bounds.y0 (evalFromOrigin).
//   lavapipe's A0 is the value extrapolated to the framebuffer origin, so a
//   small triangle at x = 1000 carries dadx·1000 in A0 and cancels it
//   again per pixel, losing the low bits of the value (§3.5's FIXME).
//   From the origin pixel the terms stay as small as the triangle: bunny
//   Gouraud's mean error against the double reference halves (docs/accuracy.md).
#pragma once

#include "softvk/pipeline/mutation.hpp"
#include <array>
#include <cmath>
#include <cstdint>

#if defined(__SSE__)
#include <immintrin.h>
#endif

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/shader.hpp"
#include "softvk/pipeline/state.hpp"

namespace softvk {

inline constexpr int kSubpixelBits = 8;
inline constexpr int kSubpixelOne = 1 << kSubpixelBits;

// dcdx and dcdy are differences of two snapped coordinates: setup accepts
// window coordinates below 2^22 pixels in magnitude, which snap to at most
// 2^30 + 64 subpixels, so a difference stays below 2^31 and fits 32 bits
// (every use widens it to int64 before multiplying). Half the width of c
// keeps an edge at 16 bytes and a triangle's set-up within two cache lines.
struct EdgeFunction {
  int64_t c = 0;
  int32_t dcdx = 0;
  int32_t dcdy = 0;
};

// A plane a(x, y) = a0 + dadx·x + dady·y over pixel indices (x, y) from the
// plane's origin (above: pixel (0, 0) for depth, the primitive's origin
// pixel for 1/w and the varyings).
struct Plane {
  float dadx = 0, dady = 0, a0 = 0;
};

// Pixel rectangle [x0, x1) × [y0, y1).
struct PixelRect {
  int32_t x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool empty() const { return x0 >= x1 || y0 >= y1; }
  PixelRect intersect(const PixelRect& o) const {
    return {std::max(x0, o.x0), std::max(y0, o.y0), std::min(x1, o.x1), std::min(y1, o.y1)};
  }
};

// Two cache lines, aligned to them: the front end writes a set-up on one
// core and the back end often reads it on another, one line at a time.
struct alignas(64) PrimitiveSetup {
  std::array<EdgeFunction, 4> edges{};
  uint32_t edgeCount = 0;
  PixelRect bounds;           // pixels that may be covered (already within the draw rect)
  Plane z;                    // window depth
  float depthOffset = 0.0f;   // depth bias, added after interpolation
  Plane w;                    // 1/w_clip
  uint32_t planeOffset = 0;   // first of this primitive's varying planes in the draw's plane array
  bool frontFacing = true;
};
static_assert(sizeof(PrimitiveSetup) == 128, "a set-up spans two cache lines");

struct SetupContext {
  uint32_t varyingCount = 0;
  const std::array<Interpolation, kMaxVaryingFloats>* interpolation = nullptr;
  VkCullModeFlags cullMode = VK_CULL_MODE_NONE;
  VkFrontFace frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  bool depthBiasEnable = false;
  float depthBiasConstant = 0, depthBiasSlope = 0, depthBiasClamp = 0;
  VkFormat depthFormat = VK_FORMAT_UNDEFINED;
  float lineWidth = 1.0f;
  LineMode lineMode = LineMode::Rectangular;
  PixelRect drawRect;  // framebuffer ∩ scissor ∩ viewport rectangle
};

// The pixel rectangle lavapipe allows for viewport 0 (docs/lavapipe-rules.md §3.3).
PixelRect viewportRect(const VkViewport& vp);

// Snap one window coordinate: RNE((x_f - 0.5)·256), for |x_f| < 2^22 (the
// window positions setup accepts). Inline: setup snaps six per triangle.
inline int32_t snapCoordinate(float windowCoord) {
  const float scaled = (windowCoord - 0.5f) * static_cast<float>(kSubpixelOne);
  if (mutation::on(mutation::Mutant::SnapTruncates)) return static_cast<int32_t>(scaled);
#if defined(__SSE__)
  return _mm_cvtss_si32(_mm_set_ss(scaled));  // the current rounding mode (RNE), as lrintf
#else
  return static_cast<int32_t>(std::lrintf(scaled));
#endif
}

// Each returns false when the primitive produces no fragments; on success
// `planes` receives varyingCount planes.
bool setupTriangle(const float* v0, const float* v1, const float* v2, const SetupContext& ctx, PrimitiveSetup& out,
                   Plane* planes);
bool setupLine(const float* v0, const float* v1, const SetupContext& ctx, PrimitiveSetup& out, Plane* planes);
bool setupPoint(const float* v, const SetupContext& ctx, PrimitiveSetup& out, Plane* planes);

// The depth-bias offset of triangle (v0, v1, v2) (used directly by polygon
// mode LINE/POINT, which offsets the vertices, then saturates, as lavapipe).
float polygonDepthOffset(const float* v0, const float* v1, const float* v2, const SetupContext& ctx);
// Twice the signed area of the snapped triangle (> 0: counter-clockwise in
// the triangle convention), or 0 if degenerate or not representable.
int64_t snappedArea(const float* v0, const float* v1, const float* v2);

// Coverage of one pixel (for references and tests).
inline bool covers(const PrimitiveSetup& p, int32_t px, int32_t py) {
  const int64_t X = static_cast<int64_t>(px) << kSubpixelBits;
  const int64_t Y = static_cast<int64_t>(py) << kSubpixelBits;
  for (uint32_t i = 0; i < p.edgeCount; ++i) {
    if (p.edges[i].c + p.edges[i].dcdy * Y - p.edges[i].dcdx * X <= 0) return false;
  }
  return true;
}

inline float evalPlane(const Plane& p, float px, float py) {
  return std::fma(p.dady, py, std::fma(p.dadx, px, p.a0));
}
// The same on a quad's four lanes (one fused multiply-add per step, as above).
inline Quad evalPlane(const Plane& p, const Quad& px, const Quad& py) {
  return fma(Quad(p.dady), py, fma(Quad(p.dadx), px, Quad(p.a0)));
}
inline QuadPair evalPlane(const Plane& p, const QuadPair& px, const QuadPair& py) {
  return fma(QuadPair(p.dady), py, fma(QuadPair(p.dadx), px, QuadPair(p.a0)));
}
// 1/w or a varying of primitive `s` at pixel (px, py) (for references and
// tests; the fragment entry does the same on a pair's lanes).
inline float evalFromOrigin(const PrimitiveSetup& s, const Plane& p, int32_t px, int32_t py) {
  return evalPlane(p, static_cast<float>(px - s.bounds.x0), static_cast<float>(py - s.bounds.y0));
}

}  // namespace softvk
