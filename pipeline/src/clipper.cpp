#include "softvk/pipeline/mutation.hpp"
#include "softvk/pipeline/clipper.hpp"

#include <algorithm>
#include <type_traits>
#include <cmath>
#include <cstring>

namespace softvk {
namespace {

constexpr int kPlaneCount = 6;
static_assert(kPlaneCount <= 8, "the draw executor keeps clip codes in a byte");
using Plane = std::array<float, 4>;
constexpr std::array<Plane, kPlaneCount> kPlanes = {{
    {-1, 0, 0, 1}, {1, 0, 0, 1}, {0, -1, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0}, {0, 0, -1, 1}}};
constexpr std::array<Plane, 4> kGuardBandPlanes = {{
    {-0.5f, 0, 0, 1}, {0.5f, 0, 0, 1}, {0, -0.5f, 0, 1}, {0, 0.5f, 0, 1}}};

const Plane& plane(int i, const ClipContext& ctx) { return ctx.guardBand && i < 4 ? kGuardBandPlanes[i] : kPlanes[i]; }
bool planeActive(int i, const ClipContext& ctx) { return i < 4 || ctx.depthClip; }

// dot4 in lavapipe's order, unfused.
template <class T>
T distance(const T* v, const Plane& p) { return v[0] * T(p[0]) + v[1] * T(p[1]) + v[2] * T(p[2]) + v[3] * T(p[3]); }

// Clip coordinates beyond this magnitude are clipped in double: float's
// out + t·(in - out) would be off by whole clip units there (lavapipe's float
// clipper is; below it softvk follows lavapipe's float arithmetic exactly).
constexpr float kPreciseClipMagnitude = 65536.0f;

bool finiteClip(const float* v) {
  return std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2]) && std::isfinite(v[3]);
}

// Window position of a clipper-made vertex: the unfused viewport transform.
void applyViewport(float* v, const ClipContext& ctx) { ctx.viewport.applyUnfused(v); }
void applyViewport(double* v, const ClipContext& ctx) {
  const ViewportTransform& t = ctx.viewport;
  const double oow = 1.0 / v[kClipW];
  v[kWinX] = v[0] * oow * t.scaleX + t.translateX;
  v[kWinY] = v[1] * oow * t.scaleY + t.translateY;
  v[kWinZ] = v[2] * oow * t.scaleZ + t.translateZ;
  v[kWinOOW] = oow;
}

// dst = out + t·(in - out) for the clip position and every varying; the
// noperspective ones with the parameter measured in screen space.
template <class T>
void interpolate(T* dst, T t, const T* out, const T* in, const ClipContext& ctx) {
  for (uint32_t k = 0; k < 4; ++k) dst[k] = out[k] + t * (in[k] - out[k]);
  dst[kPointSize] = out[kPointSize] + t * (in[kPointSize] - out[kPointSize]);
  applyViewport(dst, ctx);
  T tScreen = t;
  for (uint32_t k = 0; k < 2; ++k) {
    if (in[k] != out[k]) {
      const T inCoord = in[k] / in[kClipW];
      const T outCoord = out[k] / out[kClipW];
      const T dstCoord = dst[k] / dst[kClipW];
      tScreen = (dstCoord - outCoord) / (inCoord - outCoord);
      break;
    }
  }
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    const uint32_t k = kVaryingBase + j;
    const T tj = (*ctx.interpolation)[j] == Interpolation::NoPerspective ? tScreen : t;
    dst[k] = mutation::on(mutation::Mutant::ClipOtherEndpoint) ? in[k] + tj * (out[k] - in[k]) : out[k] + tj * (in[k] - out[k]);
  }
}

bool huge(const float* v) {
  return std::fabs(v[0]) > kPreciseClipMagnitude || std::fabs(v[1]) > kPreciseClipMagnitude ||
         std::fabs(v[2]) > kPreciseClipMagnitude || std::fabs(v[3]) > kPreciseClipMagnitude;
}

}  // namespace

uint32_t clipCode(const float* v, const ClipContext& ctx) {
  uint32_t code = 0;
  for (int i = 0; i < kPlaneCount; ++i) {
    if (planeActive(i, ctx) && !(distance(v, plane(i, ctx)) >= 0.0f)) code |= 1u << i;
  }
  return code;
}

namespace {

// Sutherland-Hodgman on records of T (float: lavapipe's arithmetic; double:
// for huge coordinates). Writes float records to `out`.
template <class T>
uint32_t clipPolygon(const float* v0, const float* v1, const float* v2, uint32_t codes, const ClipContext& ctx, float* out) {
  const uint32_t stride = vertexStride(ctx.varyingCount);
  // Two polygon buffers of vertex records, ping-ponged between planes; each
  // gets one extra slot to close the loop without rotating the polygon.
  std::array<T, (kMaxClipVertices + 1) * vertexStride(kMaxVaryingFloats)> bufA, bufB;
  T* in = bufA.data();
  T* next = bufB.data();
  const float* src[3] = {v0, v1, v2};
  for (uint32_t v = 0; v < 3; ++v) {
    for (uint32_t k = 0; k < stride; ++k) in[v * stride + k] = T(src[v][k]);
  }
  // Flat varyings come from the provoking vertex, whichever vertices survive.
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    if ((*ctx.interpolation)[j] == Interpolation::Flat) {
      in[stride + kVaryingBase + j] = T(v0[kVaryingBase + j]);
      in[2 * stride + kVaryingBase + j] = T(v0[kVaryingBase + j]);
    }
  }
  uint32_t n = 3;
  for (int p = 0; p < kPlaneCount; ++p) {
    if (!(codes & (1u << p))) continue;
    const Plane& pl = plane(p, ctx);
    std::copy(in, in + stride, in + n * stride);
    uint32_t m = 0;
    const T* prev = in;
    T dpPrev = distance(prev, pl);
    for (uint32_t i = 1; i <= n; ++i) {
      const T* cur = in + i * stride;
      const T dp = distance(cur, pl);
      bool differentSign;
      if (dpPrev >= T(0)) {
        if (m >= kMaxClipVertices) return 0;
        std::copy(prev, prev + stride, next + m++ * stride);
        differentSign = dp < T(0);
      } else {
        differentSign = !(dp < T(0));
      }
      if (differentSign) {
        if (m >= kMaxClipVertices) return 0;
        T* dst = next + m++ * stride;
        // From whichever endpoint is nearer the plane, so t <= 0.5.
        const T denom = dp - dpPrev;
        if (dp < T(0)) {  // going out
          if (-dp < dpPrev) {
            interpolate(dst, dp / denom, cur, prev, ctx);
          } else {
            interpolate(dst, -dpPrev / denom, prev, cur, ctx);
          }
        } else {  // coming back in
          if (-dpPrev < dp) {
            interpolate(dst, -dpPrev / denom, prev, cur, ctx);
          } else {
            interpolate(dst, dp / denom, cur, prev, ctx);
          }
        }
      }
      prev = cur;
      dpPrev = dp;
    }
    std::swap(in, next);
    n = m;
    if (n < 3) return 0;
  }
  for (uint32_t k = 0; k < n * stride; ++k) out[k] = static_cast<float>(in[k]);
  if constexpr (std::is_same_v<T, double>) {
    // The original vertices keep the vertex stage's (fused) window position.
    for (uint32_t v = 0; v < n; ++v) {
      for (const float* s : src) {
        if (s[0] == out[v * stride] && s[1] == out[v * stride + 1] && s[2] == out[v * stride + 2] && s[3] == out[v * stride + 3]) {
          std::copy(s + kWinX, s + kWinOOW + 1, out + v * stride + kWinX);
        }
      }
    }
  }
  return n;
}

}  // namespace

uint32_t clipTriangle(const float* v0, const float* v1, const float* v2, const ClipContext& ctx, float* out) {
  if (!finiteClip(v0) || !finiteClip(v1) || !finiteClip(v2)) return 0;
  const uint32_t codes = clipCode(v0, ctx) | clipCode(v1, ctx) | clipCode(v2, ctx);
  if (huge(v0) || huge(v1) || huge(v2)) return clipPolygon<double>(v0, v1, v2, codes, ctx, out);
  return clipPolygon<float>(v0, v1, v2, codes, ctx, out);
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
