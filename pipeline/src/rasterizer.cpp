#include "softvk/pipeline/rasterizer.hpp"

namespace softvk {

void rasterizePrimitive(const PrimitiveSetup& prim, const PixelRect& region, std::vector<QuadCoverage>& out) {
  const PixelRect r = prim.bounds.intersect(region);
  if (r.empty()) return;
  const int32_t qx0 = r.x0 & ~1, qy0 = r.y0 & ~1;
  const uint32_t n = prim.edgeCount;
  // Edge values at the first quad's top-left pixel, stepped incrementally.
  int64_t rowStart[4];
  int64_t stepX[4], stepY[4];
  for (uint32_t i = 0; i < n; ++i) {
    const EdgeFunction& e = prim.edges[i];
    stepX[i] = -e.dcdx * kSubpixelOne;
    stepY[i] = e.dcdy * kSubpixelOne;
    rowStart[i] = e.c + e.dcdy * (static_cast<int64_t>(qy0) << kSubpixelBits) -
                  e.dcdx * (static_cast<int64_t>(qx0) << kSubpixelBits);
  }
  for (int32_t y = qy0; y < r.y1; y += 2) {
    int64_t e[4];
    for (uint32_t i = 0; i < n; ++i) e[i] = rowStart[i];
    for (int32_t x = qx0; x < r.x1; x += 2) {
      uint32_t mask = 0;
      for (uint32_t lane = 0; lane < 4; ++lane) {
        const int32_t dx = static_cast<int32_t>(lane & 1u), dy = static_cast<int32_t>(lane >> 1);
        const int32_t px = x + dx, py = y + dy;
        if (px < r.x0 || px >= r.x1 || py < r.y0 || py >= r.y1) continue;
        bool inside = true;
        for (uint32_t i = 0; i < n && inside; ++i) inside = e[i] + dx * stepX[i] + dy * stepY[i] > 0;
        if (inside) mask |= 1u << lane;
      }
      if (mask != 0) out.push_back({x, y, mask});
      for (uint32_t i = 0; i < n; ++i) e[i] += 2 * stepX[i];
    }
    for (uint32_t i = 0; i < n; ++i) rowStart[i] += 2 * stepY[i];
  }
}

}  // namespace softvk
