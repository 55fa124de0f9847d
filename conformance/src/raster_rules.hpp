// The rasterization and output rules shared by the two double-precision
// checks, the functor reference (reference.cpp) and the oracle (oracle.cpp):
// snapping to 1/256 pixel with ties to even, int64 edge functions with the
// top-left rule, Vulkan's depth bias for D32, and exact rounding to a colour
// format (docs/rasterization.md). Neither check shares this with softvk's
// pipeline, which it judges.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/format.hpp"

namespace softvk::conformance::rules {

// Sutherland-Hodgman against the view volume (−w ≤ x, y ≤ w, 0 ≤ z ≤ w),
// in double. clipOf(v) gives v's clip position (indexable 0..3); cut(a, b,
// s) the vertex at a + s·(b − a) where an edge crosses a plane.
template <class V, class ClipOf, class Cut>
std::vector<V> clipToViewVolume(std::vector<V> poly, ClipOf clipOf, Cut cut) {
  static constexpr double kPlanes[6][4] = {{-1, 0, 0, 1}, {1, 0, 0, 1}, {0, -1, 0, 1}, {0, 1, 0, 1}, {0, 0, 1, 0}, {0, 0, -1, 1}};
  for (const auto& pl : kPlanes) {
    auto dist = [&](const V& v) {
      const auto& c = clipOf(v);
      return c[0] * pl[0] + c[1] * pl[1] + c[2] * pl[2] + c[3] * pl[3];
    };
    std::vector<V> out;
    for (size_t i = 0; i < poly.size(); ++i) {
      const V& a = poly[i];
      const V& b = poly[(i + 1) % poly.size()];
      const double da = dist(a), db = dist(b);
      if (da >= 0) out.push_back(a);
      if ((da >= 0) != (db >= 0)) out.push_back(cut(a, b, da / (da - db)));
    }
    poly = std::move(out);
    if (poly.size() < 3) return {};
  }
  return poly;
}

// A vertex after the perspective division and the viewport.
struct WindowVertex {
  double x, y, z, oow;
};

// A triangle's snapped edge functions. `area` > 0 is counter-clockwise in
// the image (y down); orient() makes it so by swapping vertices 1 and 2.
struct Edges {
  int64_t X[3], Y[3];
  int64_t area = 0;
  int64_t c[3], dcdx[3], dcdy[3];

  static Edges snap(const std::array<WindowVertex, 3>& w) {
    Edges e;
    for (int i = 0; i < 3; ++i) {
      e.X[i] = static_cast<int64_t>(std::nearbyint((w[size_t(i)].x - 0.5) * 256.0));
      e.Y[i] = static_cast<int64_t>(std::nearbyint((w[size_t(i)].y - 0.5) * 256.0));
    }
    e.area = (e.X[0] - e.X[1]) * (e.Y[2] - e.Y[0]) - (e.X[2] - e.X[0]) * (e.Y[0] - e.Y[1]);
    return e;
  }
  void swap12() {
    std::swap(X[1], X[2]);
    std::swap(Y[1], Y[2]);
    area = -area;
  }
  // Edge functions with the top-left bias (call once counter-clockwise).
  void setUp() {
    for (int i = 0; i < 3; ++i) {
      const int j = (i + 1) % 3;
      dcdx[i] = Y[i] - Y[j];
      dcdy[i] = X[i] - X[j];
      c[i] = dcdx[i] * X[i] - dcdy[i] * Y[i];
      if (dcdx[i] < 0 || (dcdx[i] == 0 && dcdy[i] > 0)) c[i] += 1;
    }
  }
  bool covers(int64_t px, int64_t py) const {
    for (int i = 0; i < 3; ++i) {
      if (c[i] + dcdy[i] * (py * 256) - dcdx[i] * (px * 256) <= 0) return false;
    }
    return true;
  }
  // The pixel bounds to walk, within a width × height target.
  void bounds(uint32_t width, uint32_t height, int64_t& minX, int64_t& maxX, int64_t& minY, int64_t& maxY) const {
    minX = std::max<int64_t>(0, (std::min({X[0], X[1], X[2]}) >> 8) - 1);
    maxX = std::min<int64_t>(int64_t{width} - 1, (std::max({X[0], X[1], X[2]}) >> 8) + 1);
    minY = std::max<int64_t>(0, (std::min({Y[0], Y[1], Y[2]}) >> 8) - 1);
    maxY = std::min<int64_t>(int64_t{height} - 1, (std::max({Y[0], Y[1], Y[2]}) >> 8) + 1);
  }
};

// Twice the signed screen area of the unsnapped triangle, and its
// barycentrics at (x, y).
inline double screenArea(const std::array<WindowVertex, 3>& w) {
  return (w[1].x - w[0].x) * (w[2].y - w[0].y) - (w[2].x - w[0].x) * (w[1].y - w[0].y);
}
inline std::array<double, 3> barycentrics(const std::array<WindowVertex, 3>& w, double A, double x, double y) {
  const double b1 = ((x - w[0].x) * (w[2].y - w[0].y) - (w[2].x - w[0].x) * (y - w[0].y)) / A;
  const double b2 = ((w[1].x - w[0].x) * (y - w[0].y) - (x - w[0].x) * (w[1].y - w[0].y)) / A;
  return {1 - b1 - b2, b1, b2};
}

// Vulkan's depth bias on a D32 target: r = 2^(e − 23) of the largest |z|,
// the slope term the larger of |∂z/∂x| and |∂z/∂y|, then the clamp.
inline double depthBias(const std::array<WindowVertex, 3>& w, double A, double constant, double clampValue, double slope) {
  const double dzdx = ((w[1].z - w[0].z) * (w[2].y - w[0].y) - (w[2].z - w[0].z) * (w[1].y - w[0].y)) / A;
  const double dzdy = ((w[1].x - w[0].x) * (w[2].z - w[0].z) - (w[2].x - w[0].x) * (w[1].z - w[0].z)) / A;
  const double zmax = std::max({std::fabs(w[0].z), std::fabs(w[1].z), std::fabs(w[2].z)});
  int e = 0;
  std::frexp(zmax, &e);  // zmax = f·2^e, f in [0.5, 1): the float exponent is e - 1
  double offset = std::max(std::fabs(dzdx), std::fabs(dzdy)) * slope + std::ldexp(1.0, std::max(e - 1 - 23, -149)) * constant;
  if (clampValue > 0) offset = std::min(clampValue, offset);
  else if (clampValue < 0) offset = std::max(clampValue, offset);
  return offset;
}

// What a target of format `f` holds after storing `c`: exact rounding (the
// next blend reads this value, as Vulkan blends with the stored colour).
inline double storedValue(VkFormat f, double c, bool alpha) {
  const FormatInfo& info = formatInfo(f);
  if (info.numeric == NumericType::Unorm || (info.numeric == NumericType::Srgb && alpha)) {
    return std::nearbyint(std::clamp(c, 0.0, 1.0) * 255.0) / 255.0;
  }
  if (info.numeric == NumericType::Srgb) {
    const double x = std::clamp(c, 0.0, 1.0);
    const double enc = x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055;
    const double q = std::nearbyint(enc * 255.0) / 255.0;
    return q <= 0.04045 ? q / 12.92 : std::pow((q + 0.055) / 1.055, 2.4);
  }
  if (f == VK_FORMAT_R16G16B16A16_SFLOAT) return halfToFloat(floatToHalf(static_cast<float>(c)));
  return static_cast<float>(c);
}

}  // namespace softvk::conformance::rules
