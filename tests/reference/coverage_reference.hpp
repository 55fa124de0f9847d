// Independent coverage oracle for tests: decides whether a pixel centre lies
// in a triangle from the snapped vertices alone, with the top-left rule
// stated geometrically (a horizontal edge with the interior below it is a top
// edge; a non-horizontal edge with the interior on its +x side is a left
// edge; samples exactly on top or left edges are covered). It shares no code
// with pipeline/setup.cpp.
#pragma once

#include <cmath>
#include <cstdint>

namespace softvk::reference {

struct SnappedTriangle {
  int64_t x[3], y[3];
};

// Snap as the spec allows with 8 sub-pixel bits, ties to even, computed in double.
inline int64_t snap(float windowCoord) {
  return static_cast<int64_t>(std::nearbyint(static_cast<double>(windowCoord) * 256.0 - 128.0));
}

inline SnappedTriangle snapTriangle(const float (&xs)[3], const float (&ys)[3]) {
  SnappedTriangle t;
  for (int i = 0; i < 3; ++i) {
    t.x[i] = snap(xs[i]);
    t.y[i] = snap(ys[i]);
  }
  return t;
}

// Pixel (px, py)'s centre is at (256·px, 256·py) in snapped units.
inline bool covered(const SnappedTriangle& t, int64_t px, int64_t py) {
  const int64_t X = px * 256, Y = py * 256;
  auto cross = [](int64_t ax, int64_t ay, int64_t bx, int64_t by) { return ax * by - ay * bx; };
  const int64_t area = cross(t.x[1] - t.x[0], t.y[1] - t.y[0], t.x[2] - t.x[0], t.y[2] - t.y[0]);
  if (area == 0) return false;
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3, k = (i + 2) % 3;
    const int64_t ex = t.x[j] - t.x[i], ey = t.y[j] - t.y[i];
    const int64_t side = cross(ex, ey, X - t.x[i], Y - t.y[i]);
    const int64_t interior = cross(ex, ey, t.x[k] - t.x[i], t.y[k] - t.y[i]);  // same sign as area
    if (side == 0) {
      bool topOrLeft;
      if (ey == 0) {
        topOrLeft = t.y[k] > t.y[i];  // interior below (y grows downwards)
      } else {
        const int64_t plusX = cross(ex, ey, 1, 0);  // which side +x lies on
        topOrLeft = (plusX > 0) == (interior > 0);
      }
      if (!topOrLeft) return false;
    } else if ((side > 0) != (interior > 0)) {
      return false;
    }
  }
  return true;
}

}  // namespace softvk::reference
