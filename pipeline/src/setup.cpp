#include "softvk/pipeline/mutation.hpp"
#include "softvk/pipeline/setup.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <utility>

#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/vertex_record.hpp"

namespace softvk {
namespace {

// util_iround: round half away from zero (lines and points use it).
int32_t roundHalfAway(float f) { return f >= 0.0f ? static_cast<int32_t>(f + 0.5f) : static_cast<int32_t>(f - 0.5f); }

// Window coordinates beyond this (in pixels) cannot come out of the clipper
// for a valid viewport; anything larger is rejected rather than overflowing.
constexpr float kMaxWindowCoord = 4194304.0f;  // 2^22

bool usableWindowPosition(const float* v) {
  return std::isfinite(v[kWinX]) && std::isfinite(v[kWinY]) && std::isfinite(v[kWinZ]) && std::isfinite(v[kWinOOW]) &&
         std::fabs(v[kWinX]) < kMaxWindowCoord && std::fabs(v[kWinY]) < kMaxWindowCoord;
}

// Edge functions of a convex polygon with positive (ccw) orientation, with the
// top-left bias folded into c.
void buildEdges(const int32_t* X, const int32_t* Y, uint32_t n, PrimitiveSetup& out) {
  out.edgeCount = n;
  for (uint32_t i = 0; i < n; ++i) {
    const uint32_t j = (i + 1) % n;
    EdgeFunction& e = out.edges[i];
    const int64_t dcdx = static_cast<int64_t>(Y[i]) - Y[j], dcdy = static_cast<int64_t>(X[i]) - X[j];
    e.dcdx = static_cast<int32_t>(dcdx);  // |dcdx|, |dcdy| < 2^31 (EdgeFunction)
    e.dcdy = static_cast<int32_t>(dcdy);
    e.c = dcdx * X[i] - dcdy * Y[i];
    const bool topEdge = mutation::on(mutation::Mutant::TopLeftRule) ? dcdy < 0 : dcdy > 0;
    if (dcdx < 0 || (dcdx == 0 && topEdge)) e.c += 1;  // left or top edge: inclusive
  }
}

// Pixels whose centres lie in the snapped box [minX, maxX] × [minY, maxY].
bool setBounds(const int32_t* X, const int32_t* Y, uint32_t n, const SetupContext& ctx, PrimitiveSetup& out) {
  const int32_t minX = *std::min_element(X, X + n), maxX = *std::max_element(X, X + n);
  const int32_t minY = *std::min_element(Y, Y + n), maxY = *std::max_element(Y, Y + n);
  const PixelRect box{(minX + kSubpixelOne - 1) >> kSubpixelBits, (minY + kSubpixelOne - 1) >> kSubpixelBits,
                      (maxX >> kSubpixelBits) + 1, (maxY >> kSubpixelBits) + 1};
  out.bounds = box.intersect(ctx.drawRect);
  return !out.bounds.empty();
}

// The centre of the primitive's origin pixel, the first of its bounds,
// from which 1/w and the varyings are set up (setup.hpp; ox + 0.5 is exact
// below 2^22).
float originCentreX(const PrimitiveSetup& s) { return static_cast<float>(s.bounds.x0) + 0.5f; }
float originCentreY(const PrimitiveSetup& s) { return static_cast<float>(s.bounds.y0) + 0.5f; }

float perspectiveInput(const float* v, uint32_t j, Interpolation mode) {
  const float a = v[kVaryingBase + j];
  const bool perspective = mode == Interpolation::Smooth && !(j == 0 && mutation::on(mutation::Mutant::PerspectiveOff));
  return perspective ? a * v[kWinOOW] : a;
}

// The depth-bias offset of a filled triangle (lavapipe's lp_do_offset_tri).
float triangleDepthOffset(const float* v0, const float* v1, const float* v2, float ooa, const SetupContext& ctx) {
  const float dx01 = v0[kWinX] - v1[kWinX], dy01 = v0[kWinY] - v1[kWinY], dz01 = v0[kWinZ] - v1[kWinZ];
  const float dx20 = v2[kWinX] - v0[kWinX], dy20 = v2[kWinY] - v0[kWinY], dz20 = v2[kWinZ] - v0[kWinZ];
  const float dzdx = std::fabs((dz20 * dy01 - dy20 * dz01) * ooa);
  const float dzdy = std::fabs((dx20 * dz01 - dz20 * dx01) * ooa);
  const float m = (dzdx > dzdy || std::isnan(dzdx) || std::isnan(dzdy)) ? dzdx : dzdy;
  const float mult = m * ctx.depthBiasSlope;
  float offset;
  if (ctx.depthFormat == VK_FORMAT_D32_SFLOAT) {
    const float zmax = std::max({std::fabs(v0[kWinZ]), std::fabs(v1[kWinZ]), std::fabs(v2[kWinZ])});
    const int32_t bits = static_cast<int32_t>(std::bit_cast<uint32_t>(zmax) & 0x7f800000u) - (23 << 23);
    offset = std::bit_cast<float>(static_cast<uint32_t>(std::max(0, bits))) * ctx.depthBiasConstant + mult;
  } else {
    const int depthBits = ctx.depthFormat == VK_FORMAT_D16_UNORM ? 16 : 24;
    const double mrd = 1.0 / static_cast<double>((1u << depthBits) - 1u);
    offset = static_cast<float>(static_cast<double>(ctx.depthBiasConstant) * mrd * 2.0) + mult;
  }
  if (ctx.depthBiasClamp > 0.0f) offset = std::min(ctx.depthBiasClamp, offset);
  else if (ctx.depthBiasClamp < 0.0f) offset = std::max(ctx.depthBiasClamp, offset);
  return offset;
}

// Planes constant over the primitive, taking the vertex's values.
void constantPlanes(const float* v, const SetupContext& ctx, PrimitiveSetup& out, Plane* planes) {
  out.z = {0.0f, 0.0f, v[kWinZ]};
  out.w = {0.0f, 0.0f, v[kWinOOW]};
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    planes[j] = {0.0f, 0.0f, perspectiveInput(v, j, (*ctx.interpolation)[j])};
  }
}

}  // namespace

float polygonDepthOffset(const float* v0, const float* v1, const float* v2, const SetupContext& ctx) {
  const float dx01 = v0[kWinX] - v1[kWinX], dy01 = v0[kWinY] - v1[kWinY];
  const float dx20 = v2[kWinX] - v0[kWinX], dy20 = v2[kWinY] - v0[kWinY];
  float ooa = 1.0f / (dx01 * dy20 - dy01 * dx20);
  if (!std::isfinite(ooa)) ooa = 0.0f;
  return triangleDepthOffset(v0, v1, v2, ooa, ctx);
}

int64_t snappedArea(const float* v0, const float* v1, const float* v2) {
  if (!usableWindowPosition(v0) || !usableWindowPosition(v1) || !usableWindowPosition(v2)) return 0;
  const int64_t X0 = snapCoordinate(v0[kWinX]), X1 = snapCoordinate(v1[kWinX]), X2 = snapCoordinate(v2[kWinX]);
  const int64_t Y0 = snapCoordinate(v0[kWinY]), Y1 = snapCoordinate(v1[kWinY]), Y2 = snapCoordinate(v2[kWinY]);
  return (X0 - X1) * (Y2 - Y0) - (X2 - X0) * (Y0 - Y1);
}

PixelRect viewportRect(const VkViewport& vp) {
  // lavapipe: x0 = (int)(vx + 0.499f), x1 = (int)(2·scale.x + vx - 0.501f) inclusive.
  const float sx = 0.5f * vp.width, sy = 0.5f * vp.height;
  const float loY = std::min(vp.y, vp.y + vp.height);
  const float spanY = std::fabs(2.0f * sy);
  return {static_cast<int32_t>(vp.x + 0.499f), static_cast<int32_t>(loY + 0.499f),
          static_cast<int32_t>(2.0f * sx + vp.x - 0.501f) + 1, static_cast<int32_t>(spanY + loY - 0.501f) + 1};
}

bool setupTriangle(const float* v0, const float* v1, const float* v2, const SetupContext& ctx, PrimitiveSetup& out,
                   Plane* planes) {
  if (!usableWindowPosition(v0) || !usableWindowPosition(v1) || !usableWindowPosition(v2)) return false;
  const float* v[3] = {v0, v1, v2};
  int32_t X[3], Y[3];
  for (int i = 0; i < 3; ++i) {
    X[i] = snapCoordinate(v[i][kWinX]);
    Y[i] = snapCoordinate(v[i][kWinY]);
  }
  const int64_t area = (static_cast<int64_t>(X[0]) - X[1]) * (static_cast<int64_t>(Y[2]) - Y[0]) -
                       (static_cast<int64_t>(X[2]) - X[0]) * (static_cast<int64_t>(Y[0]) - Y[1]);
  if (area == 0) return false;
  out.frontFacing = (area > 0) == (ctx.frontFace == VK_FRONT_FACE_COUNTER_CLOCKWISE);
  if (mutation::on(mutation::Mutant::FrontFaceFlipped)) out.frontFacing = !out.frontFacing;
  if ((ctx.cullMode & VK_CULL_MODE_FRONT_BIT) && out.frontFacing) return false;
  if ((ctx.cullMode & VK_CULL_MODE_BACK_BIT) && !out.frontFacing) return false;
  if (area < 0) {  // make it ccw, keeping the provoking vertex first
    std::swap(v[1], v[2]);
    std::swap(X[1], X[2]);
    std::swap(Y[1], Y[2]);
  }
  buildEdges(X, Y, 3, out);
  if (!setBounds(X, Y, 3, ctx, out)) return false;

  // Attribute planes from the unsnapped positions, in lavapipe's operation
  // order (init_args/calc_coef). Depth is set up exactly as lavapipe does,
  // at pixel (0, 0)'s centre; 1/w and the varyings at the centre of the
  // bounds' first pixel (setup.hpp: a value extrapolated to the framebuffer
  // origin loses the low bits of a small triangle far from it).
  const float dx01 = v[0][kWinX] - v[1][kWinX], dy01 = v[0][kWinY] - v[1][kWinY];
  const float dx20 = v[2][kWinX] - v[0][kWinX], dy20 = v[2][kWinY] - v[0][kWinY];
  float ooa = 1.0f / (dx01 * dy20 - dy01 * dx20);
  if (!std::isfinite(ooa)) ooa = 0.0f;  // sub-float-precision area: constant planes
  const float dx20o = dx20 * ooa, dy20o = dy20 * ooa, dx01o = dx01 * ooa, dy01o = dy01 * ooa;
  auto coef = [&](float a0, float a1, float a2, float x0c, float y0c) {
    const float da01 = a0 - a1, da20 = a2 - a0;
    Plane p;
    p.dadx = da01 * dy20o - da20 * dy01o;
    p.dady = da20 * dx01o - da01 * dx20o;
    p.a0 = a0 - (p.dadx * x0c + p.dady * y0c);
    return p;
  };
  out.z = coef(v[0][kWinZ], v[1][kWinZ], v[2][kWinZ], v[0][kWinX] - 0.5f, v[0][kWinY] - 0.5f);
  const float x0o = v[0][kWinX] - originCentreX(out), y0o = v[0][kWinY] - originCentreY(out);
  out.w = coef(v[0][kWinOOW], v[1][kWinOOW], v[2][kWinOOW], x0o, y0o);
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    const Interpolation mode = (*ctx.interpolation)[j];
    if (mode == Interpolation::Flat) {
      planes[j] = {0.0f, 0.0f, v[0][kVaryingBase + j]};
    } else {
      planes[j] = coef(perspectiveInput(v[0], j, mode), perspectiveInput(v[1], j, mode), perspectiveInput(v[2], j, mode), x0o, y0o);
    }
  }
  out.depthOffset = ctx.depthBiasEnable ? triangleDepthOffset(v[0], v[1], v[2], ooa, ctx) : 0.0f;
  return true;
}

namespace {

// A Bresenham line's end in (major, minor) axes: its offsets from its
// pixel's centre, in [-0.5, 0.5), and its minor coordinate's fraction.
struct LineEnd {
  float majD, minD, minFrac;
};

bool nonNegative(float f) { return f >= 0.0f; }

// The diamond-exit rule as lavapipe evaluates it (docs/lavapipe-rules.md,
// lines): a line fills its start's pixel when it starts inside the pixel's
// diamond |x| + |y| < 0.5 or leaves through it, and its end's pixel only
// when it crosses the diamond before ending outside it. d: start minus end
// (the reverse heading); slope: minor per major. The x- and y-major tests
// differ where an offset is 0, as lavapipe's do.
bool fillsStart(const LineEnd& e, bool xMajor, float dMaj, float dMin, float slope) {
  if (std::fabs(e.majD) + std::fabs(e.minD) < 0.5f) return true;
  if (xMajor ? nonNegative(e.majD) == nonNegative(-dMaj) : nonNegative(-e.majD) == nonNegative(dMaj)) return false;
  if (xMajor ? nonNegative(-e.minD) != nonNegative(dMin) : nonNegative(e.minD) != nonNegative(-dMin)) return true;
  const float crossing = e.minFrac + e.majD * slope;
  return crossing > 0.0f && crossing < 1.0f;
}

bool fillsEnd(const LineEnd& e, bool xMajor, float dMaj, float dMin, float slope) {
  if (std::fabs(e.majD) + std::fabs(e.minD) < 0.5f) return false;
  if (xMajor ? nonNegative(e.majD) != nonNegative(-dMaj) : nonNegative(-e.majD) != nonNegative(dMaj)) return false;
  if (xMajor ? nonNegative(-e.minD) == nonNegative(dMin) : nonNegative(e.minD) == nonNegative(-dMin)) return true;
  const float crossing = e.minFrac + e.majD * slope;
  return (xMajor ? crossing > 0.0f : crossing >= 0.0f) && crossing < 1.0f;
}

// lavapipe's Bresenham line: a parallelogram round(width) pixels across
// the minor axis, each end moved along the major axis so that the
// parallelogram holds the end's pixel exactly when the diamond-exit rule
// fills it. X, Y: the corners (start, end, end, start) in 1/256 pixel.
void bresenhamCorners(const float* v0, const float* v1, float lineWidth, int32_t* X, int32_t* Y) {
  const bool xMajor = std::fabs(v0[kWinX] - v1[kWinX]) >= std::fabs(v0[kWinY] - v1[kWinY]);
  const uint32_t maj = xMajor ? kWinX : kWinY, mn = xMajor ? kWinY : kWinX;
  const float dMaj = v0[maj] - v1[maj], dMin = v0[mn] - v1[mn];
  const float slope = dMin / dMaj;
  auto endOf = [&](const float* v) {
    return LineEnd{v[maj] - std::floor(v[maj]) - 0.5f, v[mn] - std::floor(v[mn]) - 0.5f, v[mn] - std::floor(v[mn])};
  };
  const LineEnd a = endOf(v0);
  LineEnd b = endOf(v1);
  if (b.minD == -0.5f && dMin < 0.0f) b.minD = 0.5f;  // an end on a pixel edge, heading down it
  const bool drawStart = fillsStart(a, xMajor, dMaj, dMin, slope), drawEnd = fillsEnd(b, xMajor, dMaj, dMin, slope);
  // Unmoved, an end edge through the end's position holds its pixel when
  // the position lies past the pixel's centre in the heading; otherwise the
  // end moves to the pixel's far (near) edge.
  // (As lavapipe decides it, x- and y-major differ again where an offset is 0.)
  const bool startHeld = xMajor ? nonNegative(-a.majD) != nonNegative(dMaj) : nonNegative(a.majD) == nonNegative(dMaj);
  const bool endHeld = b.majD == 0.0f || (xMajor ? nonNegative(b.majD) == nonNegative(-dMaj) : nonNegative(-b.majD) == nonNegative(dMaj));
  const float edge = dMaj < 0.0f ? -0.5f : 0.5f;
  const float startMove = startHeld != drawStart ? -a.majD + edge : 0.0f, endMove = endHeld != drawEnd ? -b.majD + edge : 0.0f;
  auto snap = [](float f) { return roundHalfAway((f - 0.5f) * kSubpixelOne); };
  const int32_t half = std::max(1, roundHalfAway(std::max(1.0f, lineWidth))) * kSubpixelOne / 2;
  const int32_t aMaj = snap(v0[maj] + startMove), bMaj = snap(v1[maj] + endMove);
  const int32_t aMin = snap(v0[mn] + startMove * slope), bMin = snap(v1[mn] + endMove * slope);
  const int32_t M[4] = {aMaj, bMaj, bMaj, aMaj}, N[4] = {aMin - half, bMin - half, bMin + half, aMin + half};
  for (int i = 0; i < 4; ++i) {
    X[i] = xMajor ? M[i] : N[i];
    Y[i] = xMajor ? N[i] : M[i];
  }
}

// A Bresenham line's planes: its attributes vary along the major axis only,
// at a_i's change per pixel of it, evaluated as lavapipe does: gradient
// (a0 − a1)·g/|d|² with g = d·(1 + slope²) on the major axis, depth from
// pixel (0, 0), 1/w and the varyings from the bounds' first pixel.
void bresenhamPlanes(const float* v0, const float* v1, const SetupContext& ctx, PrimitiveSetup& out, Plane* planes) {
  const float dx = v0[kWinX] - v1[kWinX], dy = v0[kWinY] - v1[kWinY];
  const float ooa = 1.0f / (dx * dx + dy * dy);
  const bool xMajor = std::fabs(dx) >= std::fabs(dy);
  const float gx = xMajor ? dx * (1.0f + (dy / dx) * (dy / dx)) : 0.0f;
  const float gy = xMajor ? 0.0f : dy * (1.0f + (dx / dy) * (dx / dy));
  auto coef = [&](float a0, float a1, float xRef, float yRef) {
    const float da = a0 - a1;
    Plane p;
    p.dadx = da * gx * ooa;
    p.dady = da * gy * ooa;
    p.a0 = a0 - (p.dadx * xRef + p.dady * yRef);
    return p;
  };
  out.z = coef(v0[kWinZ], v1[kWinZ], v0[kWinX] - 0.5f, v0[kWinY] - 0.5f);
  const float xo = v0[kWinX] - originCentreX(out), yo = v0[kWinY] - originCentreY(out);
  out.w = coef(v0[kWinOOW], v1[kWinOOW], xo, yo);
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    const Interpolation mode = (*ctx.interpolation)[j];
    planes[j] = mode == Interpolation::Flat ? Plane{0.0f, 0.0f, v0[kVaryingBase + j]}
                                            : coef(perspectiveInput(v0, j, mode), perspectiveInput(v1, j, mode), xo, yo);
  }
}

}  // namespace

bool setupLine(const float* v0, const float* v1, const SetupContext& ctx, PrimitiveSetup& out, Plane* planes) {
  if (!usableWindowPosition(v0) || !usableWindowPosition(v1)) return false;
  const float dx = v1[kWinX] - v0[kWinX], dy = v1[kWinY] - v0[kWinY];
  const float len2 = dx * dx + dy * dy;
  if (!(len2 > 0.0f) || !std::isfinite(len2)) return false;
  int32_t X[4], Y[4];
  if (ctx.lineMode == LineMode::Rectangular) {
    // A rectangle of the line's width centred on the segment.
    const int32_t x0 = roundHalfAway((v0[kWinX] - 0.5f) * kSubpixelOne), y0 = roundHalfAway((v0[kWinY] - 0.5f) * kSubpixelOne);
    const int32_t x1 = roundHalfAway((v1[kWinX] - 0.5f) * kSubpixelOne), y1 = roundHalfAway((v1[kWinY] - 0.5f) * kSubpixelOne);
    const float scale = (ctx.lineWidth * 0.5f) / std::sqrt(len2);
    const int32_t tx = roundHalfAway(-dy * scale * kSubpixelOne), ty = roundHalfAway(dx * scale * kSubpixelOne);
    const int32_t px[4] = {x0 - tx, x1 - tx, x1 + tx, x0 + tx}, py[4] = {y0 - ty, y1 - ty, y1 + ty, y0 + ty};
    std::copy(px, px + 4, X);
    std::copy(py, py + 4, Y);
  } else {
    bresenhamCorners(v0, v1, ctx.lineWidth, X, Y);
  }
  // Orient ccw (positive area in the triangle convention).
  int64_t area2 = 0;
  for (int i = 0; i < 4; ++i) {
    const int j = (i + 1) % 4;
    area2 += static_cast<int64_t>(X[i]) * Y[j] - static_cast<int64_t>(X[j]) * Y[i];
  }
  if (area2 == 0) return false;
  if (area2 > 0) {  // shoelace > 0 is clockwise with y down: reverse
    std::reverse(X, X + 4);
    std::reverse(Y, Y + 4);
  }
  buildEdges(X, Y, 4, out);
  if (!setBounds(X, Y, 4, ctx, out)) return false;
  out.frontFacing = true;
  out.depthOffset = 0.0f;
  if (ctx.lineMode == LineMode::Bresenham) {
    bresenhamPlanes(v0, v1, ctx, out, planes);
    return true;
  }
  // Rectangular lines' attributes vary along the segment: t = ((p -
  // p0)·d)/|d|² at pixel centres; depth from pixel (0, 0), the rest from the
  // bounds' first pixel (as for triangles).
  const float kx = dx / len2, ky = dy / len2;
  const float t00 = (0.5f - v0[kWinX]) * kx + (0.5f - v0[kWinY]) * ky;
  const float tOrigin = (originCentreX(out) - v0[kWinX]) * kx + (originCentreY(out) - v0[kWinY]) * ky;
  auto along = [&](float a0, float a1, float t) {
    const float da = a1 - a0;
    return Plane{da * kx, da * ky, a0 + da * t};
  };
  out.z = along(v0[kWinZ], v1[kWinZ], t00);
  out.w = along(v0[kWinOOW], v1[kWinOOW], tOrigin);
  for (uint32_t j = 0; j < ctx.varyingCount; ++j) {
    const Interpolation mode = (*ctx.interpolation)[j];
    planes[j] = mode == Interpolation::Flat ? Plane{0.0f, 0.0f, v0[kVaryingBase + j]}
                                            : along(perspectiveInput(v0, j, mode), perspectiveInput(v1, j, mode), tOrigin);
  }
  return true;
}

bool setupPoint(const float* v, const SetupContext& ctx, PrimitiveSetup& out, Plane* planes) {
  if (!usableWindowPosition(v)) return false;
  float size = v[kPointSize];
  if (!std::isfinite(size)) size = 1.0f;
  size = std::clamp(size, 0.0f, 255.0f);
  const int32_t fixedWidth = std::max(kSubpixelOne, roundHalfAway(size * kSubpixelOne));
  const int32_t x0 = roundHalfAway((v[kWinX] - 0.5f) * kSubpixelOne) - fixedWidth / 2;
  const int32_t y0 = roundHalfAway((v[kWinY] - 0.5f) * kSubpixelOne) - fixedWidth / 2;
  // The square [x0, x0+w) × [y0, y0+w): left and top inclusive.
  const int32_t X[4] = {x0, x0, x0 + fixedWidth, x0 + fixedWidth};
  const int32_t Y[4] = {y0, y0 + fixedWidth, y0 + fixedWidth, y0};
  buildEdges(X, Y, 4, out);
  if (!setBounds(X, Y, 4, ctx, out)) return false;
  out.frontFacing = true;
  out.depthOffset = 0.0f;
  constantPlanes(v, ctx, out, planes);
  return true;
}

}  // namespace softvk
