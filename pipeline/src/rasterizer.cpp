#include "softvk/pipeline/rasterizer.hpp"

#include <algorithm>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

namespace softvk {

void rasterizePrimitiveReference(const PrimitiveSetup& prim, const PixelRect& region, std::vector<QuadCoverage>& out) {
  const PixelRect r = prim.bounds.intersect(region);
  if (r.empty()) return;
  const int32_t qx0 = r.x0 & ~1, qy0 = r.y0 & ~1;
  const uint32_t n = prim.edgeCount;
  // Edge values at the first quad's top-left pixel, stepped incrementally.
  int64_t rowStart[4];
  int64_t stepX[4], stepY[4];
  for (uint32_t i = 0; i < n; ++i) {
    const EdgeFunction& e = prim.edges[i];
    stepX[i] = -int64_t{e.dcdx} * kSubpixelOne;
    stepY[i] = int64_t{e.dcdy} * kSubpixelOne;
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

namespace {

constexpr int32_t kBlock = 8;  // pixels per block side (4x4 quads)

// Every quad of r, covered wherever it lies in r, without edge tests.
void writeRegion(const PixelRect& r, std::vector<QuadCoverage>& out) {
  const int32_t bx0 = r.x0 & ~1, by0 = r.y0 & ~1;
  // Lanes 0, 2 are column qx, lanes 1, 3 column qx + 1; lanes 0, 1 row qy.
  auto columns = [&](int32_t qx) { return (qx >= r.x0 ? 0x5u : 0u) | (qx + 1 < r.x1 ? 0xau : 0u); };
  auto rows = [&](int32_t qy) { return (qy >= r.y0 ? 0x3u : 0u) | (qy + 1 < r.y1 ? 0xcu : 0u); };
  const size_t cols = static_cast<size_t>((r.x1 - bx0 + 1) / 2), lines = static_cast<size_t>((r.y1 - by0 + 1) / 2);
  size_t at = out.size();
  out.resize(at + cols * lines);
  for (int32_t qy = by0; qy < r.y1; qy += 2) {
    const uint32_t rowMask = rows(qy);
    int32_t qx = bx0;
#if defined(__AVX2__)
    // Eight quads (24 ints) per three stores, x stepping by 2; the first
    // and last columns' masks are set after (they may be partial).
    static_assert(sizeof(QuadCoverage) == 12);
    const int32_t m = static_cast<int32_t>(rowMask);
    __m256i v0 = _mm256_setr_epi32(qx, qy, m, qx + 2, qy, m, qx + 4, qy);
    __m256i v1 = _mm256_setr_epi32(m, qx + 6, qy, m, qx + 8, qy, m, qx + 10);
    __m256i v2 = _mm256_setr_epi32(qy, m, qx + 12, qy, m, qx + 14, qy, m);
    const __m256i i0 = _mm256_setr_epi32(16, 0, 0, 16, 0, 0, 16, 0), i1 = _mm256_setr_epi32(0, 16, 0, 0, 16, 0, 0, 16);
    const __m256i i2 = _mm256_setr_epi32(0, 0, 16, 0, 0, 16, 0, 0);
    const size_t rowStart = at;
    for (; qx + 14 < r.x1; qx += 16, at += 8) {
      auto* d = reinterpret_cast<__m256i*>(out.data() + at);
      _mm256_storeu_si256(d, v0);
      _mm256_storeu_si256(d + 1, v1);
      _mm256_storeu_si256(d + 2, v2);
      v0 = _mm256_add_epi32(v0, i0);
      v1 = _mm256_add_epi32(v1, i1);
      v2 = _mm256_add_epi32(v2, i2);
    }
    if (at > rowStart) {
      out[rowStart].mask = columns(bx0) & rowMask;
      out[at - 1].mask = columns(qx - 2) & rowMask;
    }
#endif
    for (; qx < r.x1; qx += 2) out[at++] = {qx, qy, columns(qx) & rowMask};
  }
}

#if !defined(__AVX2__)
// The quads of the block [bx, xEnd) × [by, yEnd) pixel by pixel (base: edge
// values at (bx, by); inside: every edge passes everywhere).
void walkBlockScalar(const PixelRect& r, uint32_t n, const int64_t* dx, const int64_t* dy, int32_t bx, int32_t by, int32_t xEnd,
                     int32_t yEnd, const int64_t* base, bool inside, std::vector<QuadCoverage>& out) {
  for (int32_t qy = by; qy < yEnd; qy += 2) {
    for (int32_t qx = bx; qx < xEnd; qx += 2) {
      uint32_t mask = 0;
      for (uint32_t lane = 0; lane < 4; ++lane) {
        const int32_t px = qx + static_cast<int32_t>(lane & 1u), py = qy + static_cast<int32_t>(lane >> 1);
        if (px < r.x0 || px >= r.x1 || py < r.y0 || py >= r.y1) continue;
        bool covered = true;
        if (!inside) {
          for (uint32_t k = 0; k < n && covered; ++k) covered = base[k] + dx[k] * (px - bx) + dy[k] * (py - by) > 0;
        }
        if (covered) mask |= 1u << lane;
      }
      if (mask != 0) out.push_back({qx, qy, mask});
    }
  }
}
#endif

}  // namespace

void rasterizePrimitive(const PrimitiveSetup& prim, const PixelRect& region, std::vector<QuadCoverage>& out) {
  const PixelRect r = prim.bounds.intersect(region);
  if (r.empty()) return;
  const uint32_t n = prim.edgeCount;
  int64_t dx[4], dy[4];  // edge change per pixel in x and y
  for (uint32_t i = 0; i < n; ++i) {
    dx[i] = -int64_t{prim.edges[i].dcdx} * kSubpixelOne;
    dy[i] = int64_t{prim.edges[i].dcdy} * kSubpixelOne;
  }
  auto edgeAt = [&](uint32_t i, int32_t px, int32_t py) {
    const EdgeFunction& e = prim.edges[i];
    return e.c + e.dcdy * (static_cast<int64_t>(py) << kSubpixelBits) - e.dcdx * (static_cast<int64_t>(px) << kSubpixelBits);
  };
  const int32_t bx0 = r.x0 & ~1, by0 = r.y0 & ~1;  // quads stay on even pixels
  if (r.x1 - r.x0 > kBlock || r.y1 - r.y0 > kBlock) {
    // Coverage is an intersection of half-planes and the edge functions are
    // exact and affine: when r's four corner pixels pass every edge, every
    // pixel of r does, and r's quads are written without block tests (a
    // tile inside a large primitive: full-screen layers, floors, walls).
    bool inside = true;
    for (uint32_t i = 0; i < n && inside; ++i) {
      const int64_t a = edgeAt(i, r.x0, r.y0), b = a + dx[i] * (r.x1 - 1 - r.x0), c = a + dy[i] * (r.y1 - 1 - r.y0);
      const int64_t d = b + dy[i] * (r.y1 - 1 - r.y0);
      inside = a > 0 && b > 0 && c > 0 && d > 0;
    }
    if (inside) {
      writeRegion(r, out);
      return;
    }
  }
#if defined(__AVX2__)
  // The quads of the block [bx, xEnd) × [by, yEnd) (base: edge values at
  // (bx, by)) with the four lanes' edge values on one register per edge
  // (64-bit, as the scalar walk below), stepped per quad; `clipped` when the
  // block reaches outside r, `inside` when every edge passes everywhere.
  __m256i laneOffset[4], quadStep[4];  // per edge: the four lanes' offsets from a quad's top-left, and one quad's step
  for (uint32_t k = 0; k < n; ++k) {
    laneOffset[k] = _mm256_setr_epi64x(0, dx[k], dy[k], dx[k] + dy[k]);
    quadStep[k] = _mm256_set1_epi64x(2 * dx[k]);
  }
  // N: the edge count (3 for triangles, 4 for lines and points) known to
  // the compiler, so the per-edge loops unroll and the edge values stay in
  // registers (with n known only at run time they go through the stack).
  auto walkQuadsOf = [&]<uint32_t N>(int32_t bx, int32_t by, int32_t xEnd, int32_t yEnd, const int64_t* base, bool inside, bool clipped) {
    auto regionMask = [&](int32_t qx, int32_t qy) {
      const uint32_t cols = (qx >= r.x0 && qx < r.x1 ? 0x5u : 0u) | (qx + 1 >= r.x0 && qx + 1 < r.x1 ? 0xau : 0u);
      const uint32_t rows = (qy >= r.y0 && qy < r.y1 ? 0x3u : 0u) | (qy + 1 >= r.y0 && qy + 1 < r.y1 ? 0xcu : 0u);
      return cols & rows;
    };
    const __m256i zero = _mm256_setzero_si256();
    for (int32_t qy = by; qy < yEnd; qy += 2) {
      __m256i e[4];
      for (uint32_t k = 0; k < N; ++k) e[k] = _mm256_add_epi64(_mm256_set1_epi64x(base[k] + dy[k] * (qy - by)), laneOffset[k]);
      for (int32_t qx = bx; qx < xEnd; qx += 2) {
        uint32_t mask = clipped ? regionMask(qx, qy) : 0xfu;
        if (!inside) {
          __m256i covered = _mm256_cmpgt_epi64(e[0], zero);
          for (uint32_t k = 1; k < N; ++k) covered = _mm256_and_si256(covered, _mm256_cmpgt_epi64(e[k], zero));
          mask &= static_cast<uint32_t>(_mm256_movemask_pd(_mm256_castsi256_pd(covered)));
          for (uint32_t k = 0; k < N; ++k) e[k] = _mm256_add_epi64(e[k], quadStep[k]);
        }
        if (mask != 0) out.push_back({qx, qy, mask});
      }
    }
  };
  auto walkQuads = [&](int32_t bx, int32_t by, int32_t xEnd, int32_t yEnd, const int64_t* base, bool inside, bool clipped) {
    if (n == 3) walkQuadsOf.template operator()<3>(bx, by, xEnd, yEnd, base, inside, clipped);
    else walkQuadsOf.template operator()<4>(bx, by, xEnd, yEnd, base, inside, clipped);
  };
  if (r.x1 - bx0 <= kBlock && r.y1 - by0 <= kBlock) {
    // Within one block (most primitives of a dense mesh): the block loop
    // below would visit just this one, and its corner tests only decide what
    // the per-quad masks decide anyway (nothing, or every lane).
    int64_t base[4];
    for (uint32_t i = 0; i < n; ++i) base[i] = edgeAt(i, bx0, by0);
    walkQuads(bx0, by0, r.x1, r.y1, base, false, true);
    return;
  }
#endif
  for (int32_t by = by0; by < r.y1; by += kBlock) {
    const int32_t yEnd = std::min(by + kBlock, r.y1);
    for (int32_t bx = bx0; bx < r.x1; bx += kBlock) {
      const int32_t xEnd = std::min(bx + kBlock, r.x1);
      // The block's pixels inside r: [max(bx, r.x0), xEnd) x [max(by, r.y0), yEnd).
      const int32_t cx0 = std::max(bx, r.x0), cy0 = std::max(by, r.y0), cx1 = xEnd - 1, cy1 = yEnd - 1;
      bool outside = false, inside = true;
      int64_t base[4];
      for (uint32_t i = 0; i < n && !outside; ++i) {
        const int64_t a = edgeAt(i, cx0, cy0), b = a + dx[i] * (cx1 - cx0), c = a + dy[i] * (cy1 - cy0), d = b + dy[i] * (cy1 - cy0);
        if (a <= 0 && b <= 0 && c <= 0 && d <= 0) outside = true;
        inside = inside && a > 0 && b > 0 && c > 0 && d > 0;
        base[i] = edgeAt(i, bx, by);
      }
      if (outside) continue;
      if (inside && cx0 == bx && cy0 == by && xEnd == bx + kBlock && yEnd == by + kBlock) {  // all 16 quads, whole
        for (int32_t qy = by; qy < yEnd; qy += 2) {
          for (int32_t qx = bx; qx < xEnd; qx += 2) out.push_back({qx, qy, 0xfu});
        }
        continue;
      }
#if defined(__AVX2__)
      walkQuads(bx, by, xEnd, yEnd, base, inside, cx0 != bx || cy0 != by || xEnd != bx + kBlock || yEnd != by + kBlock);
#else
      walkBlockScalar(r, n, dx, dy, bx, by, xEnd, yEnd, base, inside, out);
#endif
    }
  }
}

}  // namespace softvk

