#include "softvk/pipeline/clipper.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>

namespace softvk {
namespace {

constexpr int kPlaneCount = 6;
using Plane = std::array<float, 4>;
constexpr std::array<Plane, kPlaneCount> kPlanes = {{
    {-1, 0, 0, 1}, {1, 0, 0, 1}, {0, -1, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0}, {0, 0, -1, 1}}};
constexpr std::array<Plane, 4> kGuardBandPlanes = {{
    {-0.5f, 0, 0, 1}, {0.5f, 0, 0, 1}, {0, -0.5f, 0, 1}, {0, 0.5f, 0, 1}}};

const Plane& plane(int i, const ClipContext& ctx) { return ctx.guardBand && i < 4 ? kGuardBandPlanes[i] : kPlanes[i]; }
bool planeActive(int i, const ClipContext& ctx) { return i < 4 || ctx.depthClip; }

// dot4 in lavapipe's order, unfused.
float distance(const float* v, const Plane& p) { return v[0] * p[0] + v[1] * p[1] + v[2] * p[2] + v[3] * p[3]; }

bool finiteClip(const float* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
}

// dst = out + t·(in - out) for the clip position and every varying; the
// noperspective ones with the parameter measured in screen space.
void interpolate(float* dst, float t, const float* out, const float* in, const ClipContext& ctx) {
  for (uint32_t k = 0; k < 4; ++k) dst[k] = out[k] + t * (in[k] - out[k]);
  dst[kPointSize] = out[kPointSize] + t * (in[kPointSize] - out[kPointSize]);
  ctx.viewport.applyUnfused(dst);
  float tScreen = t;
  for (uint32_t k = 0; k < 2; ++k) {
    if (in[k] != out[k]) {
      const float inCoord = in[k] / in[kClipW];
      const float outCoord = out[k] / out[kClipW];
      const float dstCoord = dst[k] / dst[kClipW];
      tScreen = (dstCoord - outCoord) / (inCoord - outCoord);
      break;
    }
  }
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    const uint32_t k = kVaryingBase + j;
    const float tj = (*ctx.interpolation)[j] == Interpolation::NoPerspective ? tScreen : t;
    dst[k] = out[k] + tj * (in[k] - out[k]);
  }
}

}  // namespace

uint32_t clipCode(const float* v, const ClipContext& ctx) {
  uint32_t code = 0;
  for (int i = 0; i < kPlaneCount; ++i) {
    if (planeActive(i, ctx) && !(distance(v, plane(i, ctx)) >= 0.0f)) code |= 1u << i;
  }
  return code;
}

uint32_t clipTriangle(const float* v0, const float* v1, const float* v2, const ClipContext& ctx, float* out) {
  if (!finiteClip(v0) || !finiteClip(v1) || !finiteClip(v2)) return 0;
  const uint32_t stride = vertexStride(ctx.varyingCount);
  // Two polygon buffers of vertex records, ping-ponged between planes; each
  // gets one extra slot to close the loop without rotating the polygon.
  std::array<float, (kMaxClipVertices + 1) * vertexStride(kMaxVaryingFloats)> bufA, bufB;
  float* in = bufA.data();
  float* next = bufB.data();
  std::memcpy(in, v0, stride * sizeof(float));
  std::memcpy(in + stride, v1, stride * sizeof(float));
  std::memcpy(in + 2 * stride, v2, stride * sizeof(float));
  // Flat varyings come from the provoking vertex, whichever vertices survive.
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    if ((*ctx.interpolation)[j] == Interpolation::Flat) {
      in[stride + kVaryingBase + j] = v0[kVaryingBase + j];
      in[2 * stride + kVaryingBase + j] = v0[kVaryingBase + j];
    }
  }
  uint32_t n = 3;
  const uint32_t codes = clipCode(v0, ctx) | clipCode(v1, ctx) | clipCode(v2, ctx);
  for (int p = 0; p < kPlaneCount; ++p) {
    if (!(codes & (1u << p))) continue;
    const Plane& pl = plane(p, ctx);
    std::memcpy(in + n * stride, in, stride * sizeof(float));
    uint32_t m = 0;
    const float* prev = in;
    float dpPrev = distance(prev, pl);
    for (uint32_t i = 1; i <= n; ++i) {
      const float* cur = in + i * stride;
      const float dp = distance(cur, pl);
      bool differentSign;
      if (dpPrev >= 0.0f) {
        if (m >= kMaxClipVertices) return 0;
        std::memcpy(next + m++ * stride, prev, stride * sizeof(float));
        differentSign = dp < 0.0f;
      } else {
        differentSign = !(dp < 0.0f);
      }
      if (differentSign) {
        if (m >= kMaxClipVertices) return 0;
        float* dst = next + m++ * stride;
        if (dp < 0.0f) {
          interpolate(dst, dp / (dp - dpPrev), cur, prev, ctx);  // going out
        } else {
          interpolate(dst, dpPrev / (dpPrev - dp), prev, cur, ctx);  // coming back in
        }
      }
      prev = cur;
      dpPrev = dp;
    }
    std::swap(in, next);
    n = m;
    if (n < 3) return 0;
  }
  std::memcpy(out, in, n * stride * sizeof(float));
  return n;
}

bool clipLine(const float* v0, const float* v1, const ClipContext& ctx, float* out) {
  if (!finiteClip(v0) || !finiteClip(v1)) return false;
  const uint32_t stride = vertexStride(ctx.varyingCount);
  float t0 = 0.0f, t1 = 0.0f;
  for (int p = 0; p < kPlaneCount; ++p) {
    if (!planeActive(p, ctx)) continue;
    const float dp0 = distance(v0, plane(p, ctx));
    const float dp1 = distance(v1, plane(p, ctx));
    if (!std::isfinite(dp0) || !std::isfinite(dp1)) return false;
    if (dp1 < 0.0f) t1 = std::max(t1, dp1 / (dp1 - dp0));
    if (dp0 < 0.0f) t0 = std::max(t0, dp0 / (dp0 - dp1));
    if (t0 + t1 >= 1.0f) return false;
  }
  std::memcpy(out, v0, stride * sizeof(float));
  std::memcpy(out + stride, v1, stride * sizeof(float));
  if (clipCode(v0, ctx) != 0) interpolate(out, t0, v0, v1, ctx);
  if (clipCode(v1, ctx) != 0) {
    interpolate(out + stride, t1, v1, v0, ctx);
    // The line's flat varyings come from its provoking (first) vertex.
  }
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    if ((*ctx.interpolation)[j] == Interpolation::Flat) out[stride + kVaryingBase + j] = v0[kVaryingBase + j];
  }
  return true;
}

}  // namespace softvk
