// Coverage: setup + rasterizer against the independent reference, shared
// edges, top-left ties, snapping ties and degenerate triangles.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <tuple>
#include <vector>

#include "reference/coverage_reference.hpp"
#include "softvk/pipeline/rasterizer.hpp"
#include "softvk/pipeline/setup.hpp"
#include "softvk/pipeline/vertex_record.hpp"

namespace softvk {
namespace {

const std::array<Interpolation, kMaxVaryingFloats> kNoVaryings{};

struct Record {
  std::array<float, kVaryingBase> v{};
};

Record windowVertex(float x, float y) {
  Record r;
  r.v[kClipW] = 1.0f;
  r.v[kWinX] = x;
  r.v[kWinY] = y;
  r.v[kWinZ] = 0.5f;
  r.v[kWinOOW] = 1.0f;
  return r;
}

SetupContext context(int32_t w, int32_t h) {
  SetupContext c;
  c.interpolation = &kNoVaryings;
  c.drawRect = {0, 0, w, h};
  return c;
}

// Coverage of one triangle as a w×h mask (0/1), through setup and the rasterizer.
std::vector<int> rasterize(float x0, float y0, float x1, float y1, float x2, float y2, int32_t w, int32_t h) {
  std::vector<int> mask(static_cast<size_t>(w * h), 0);
  const Record a = windowVertex(x0, y0), b = windowVertex(x1, y1), c = windowVertex(x2, y2);
  PrimitiveSetup s;
  if (!setupTriangle(a.v.data(), b.v.data(), c.v.data(), context(w, h), s, nullptr)) return mask;
  std::vector<QuadCoverage> quads;
  rasterizePrimitive(s, {0, 0, w, h}, quads);
  for (const QuadCoverage& q : quads) {
    for (uint32_t lane = 0; lane < 4; ++lane) {
      if (q.mask & (1u << lane)) mask[static_cast<size_t>((q.y + int32_t(lane >> 1)) * w + q.x + int32_t(lane & 1))] += 1;
    }
  }
  return mask;
}

std::vector<int> reference(float x0, float y0, float x1, float y1, float x2, float y2, int32_t w, int32_t h) {
  const auto t = reference::snapTriangle({x0, x1, x2}, {y0, y1, y2});
  std::vector<int> mask(static_cast<size_t>(w * h), 0);
  for (int32_t py = 0; py < h; ++py) {
    for (int32_t px = 0; px < w; ++px) mask[static_cast<size_t>(py * w + px)] = reference::covered(t, px, py) ? 1 : 0;
  }
  return mask;
}

// The Vulkan CTS's check: 1000 seeded random triangles on 256x256.
TEST(Rasterizer, ThousandRandomTrianglesMatchTheReference) {
  std::mt19937 rng(1337);
  std::uniform_real_distribution<float> coord(-64.0f, 320.0f);
  std::uniform_int_distribution<int> tie(0, 3);
  int mismatches = 0, covered = 0;
  for (int i = 0; i < 1000; ++i) {
    float v[6];
    for (float& c : v) {
      c = coord(rng);
      // A quarter of the coordinates land exactly on pixel centres or edges,
      // where the fill rule decides.
      if (tie(rng) == 0) c = std::floor(c) + (tie(rng) < 2 ? 0.5f : 0.0f);
    }
    const auto got = rasterize(v[0], v[1], v[2], v[3], v[4], v[5], 256, 256);
    const auto want = reference(v[0], v[1], v[2], v[3], v[4], v[5], 256, 256);
    for (size_t p = 0; p < got.size(); ++p) {
      mismatches += got[p] != want[p] ? 1 : 0;
      covered += want[p];
    }
  }
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(covered, 1000000);  // the triangles really cover something
}

// The block walk (8x8 blocks, corner accept/reject) against the plain walk:
// the same quads with the same masks, for random triangles of every size
// and for regions that start and end on odd pixels (as tiles clipped by a
// scissor do).
TEST(Rasterizer, BlockWalkMatchesThePlainWalk) {
  std::mt19937 rng(4242);
  std::uniform_real_distribution<float> coord(-40.0f, 300.0f), size(0.3f, 120.0f), small(0.3f, 5.0f), huge(300.0f, 900.0f),
      unit(-1.0f, 1.0f);
  std::uniform_int_distribution<int> edge(0, 255);
  uint64_t quadsCompared = 0;
  for (int i = 0; i < 3000; ++i) {
    // Every fourth triangle fits one 8×8 block (the walk without block
    // tests); every fourth is huge, often holding the whole region (the
    // fill without any test).
    const float cx = coord(rng), cy = coord(rng), sz = i % 4 == 1 ? small(rng) : i % 4 == 3 ? huge(rng) : size(rng);
    const Record a = windowVertex(cx + sz * unit(rng), cy + sz * unit(rng));
    const Record b = windowVertex(cx + sz * unit(rng), cy + sz * unit(rng));
    const Record c = windowVertex(cx + sz * unit(rng), cy + sz * unit(rng));
    PrimitiveSetup s;
    if (!setupTriangle(a.v.data(), b.v.data(), c.v.data(), context(256, 256), s, nullptr)) continue;
    int32_t x0 = edge(rng), x1 = edge(rng), y0 = edge(rng), y1 = edge(rng);
    if (x0 > x1) std::swap(x0, x1);
    if (y0 > y1) std::swap(y0, y1);
    const PixelRect region = (i % 3 == 0) ? PixelRect{0, 0, 256, 256} : PixelRect{x0, y0, x1 + 1, y1 + 1};
    std::vector<QuadCoverage> fast, plain;
    rasterizePrimitive(s, region, fast);
    rasterizePrimitiveReference(s, region, plain);
    auto key = [](const QuadCoverage& q) { return std::tuple(q.y, q.x, q.mask); };
    std::sort(fast.begin(), fast.end(), [&](const auto& l, const auto& r) { return key(l) < key(r); });
    std::sort(plain.begin(), plain.end(), [&](const auto& l, const auto& r) { return key(l) < key(r); });
    ASSERT_EQ(fast.size(), plain.size()) << "triangle " << i;
    for (size_t q = 0; q < fast.size(); ++q) {
      ASSERT_EQ(key(fast[q]), key(plain[q])) << "triangle " << i << " quad " << q;
    }
    quadsCompared += fast.size();
  }
  EXPECT_GT(quadsCompared, 100000u);
}

TEST(Rasterizer, FanAroundAPixelCentreCoversEveryPixelOnce) {
  // 12 triangles around the centre of pixel (32, 32); outer ring radius 20.
  constexpr int kW = 64;
  std::vector<int> count(kW * kW, 0);
  const float cx = 32.5f, cy = 32.5f;
  constexpr int kN = 12;
  for (int i = 0; i < kN; ++i) {
    const double a0 = 2 * M_PI * i / kN, a1 = 2 * M_PI * (i + 1) / kN;
    const auto m = rasterize(cx, cy, cx + 20.0f * float(std::cos(a0)), cy + 20.0f * float(std::sin(a0)),
                             cx + 20.0f * float(std::cos(a1)), cy + 20.0f * float(std::sin(a1)), kW, kW);
    for (size_t p = 0; p < m.size(); ++p) count[p] += m[p];
  }
  EXPECT_EQ(*std::max_element(count.begin(), count.end()), 1);
  EXPECT_EQ(count[32 * kW + 32], 1);  // the shared vertex's pixel exactly once
  // Every pixel well inside the polygon is covered.
  for (int y = 0; y < kW; ++y) {
    for (int x = 0; x < kW; ++x) {
      const double r = std::hypot(x + 0.5 - cx, y + 0.5 - cy);
      if (r < 18.0) {
        EXPECT_EQ(count[static_cast<size_t>(y * kW + x)], 1) << x << "," << y;
      }
    }
  }
}

TEST(Rasterizer, JitteredGridIsWatertight) {
  // A 16x16 grid of quads with jittered interior vertices, two triangles each.
  constexpr int kW = 128, kN = 16;
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> jitter(-2.5f, 2.5f);
  std::vector<float> gx((kN + 1) * (kN + 1)), gy(gx.size());
  for (int j = 0; j <= kN; ++j) {
    for (int i = 0; i <= kN; ++i) {
      const bool border = i == 0 || j == 0 || i == kN || j == kN;
      gx[j * (kN + 1) + i] = 4.0f + 7.5f * float(i) + (border ? 0.0f : jitter(rng));
      gy[j * (kN + 1) + i] = 4.0f + 7.5f * float(j) + (border ? 0.0f : jitter(rng));
    }
  }
  std::vector<int> count(kW * kW, 0);
  auto add = [&](int a, int b, int c) {
    const auto m = rasterize(gx[a], gy[a], gx[b], gy[b], gx[c], gy[c], kW, kW);
    for (size_t p = 0; p < m.size(); ++p) count[p] += m[p];
  };
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i) {
      const int a = j * (kN + 1) + i, b = a + 1, c = a + kN + 1, d = c + 1;
      add(a, c, b);
      add(b, c, d);
    }
  }
  int covered = 0;
  for (int y = 0; y < kW; ++y) {
    for (int x = 0; x < kW; ++x) {
      const int n = count[static_cast<size_t>(y * kW + x)];
      EXPECT_LE(n, 1);
      // Pixel centres strictly inside the outer square [4, 124) are all hit.
      if (x + 0.5 > 4 && x + 0.5 < 124 && y + 0.5 > 4 && y + 0.5 < 124) {
        EXPECT_EQ(n, 1) << x << "," << y;
      }
      covered += n;
    }
  }
  EXPECT_EQ(covered, 120 * 120);
}

TEST(Rasterizer, TopAndLeftEdgesThroughCentresAreInclusive) {
  // Rectangle with all four edges through pixel centres: x in [2.5, 6.5], y in [3.5, 5.5].
  constexpr int kW = 16;
  std::vector<int> m(kW * kW, 0);
  for (const auto& tri : {std::array<float, 6>{2.5f, 3.5f, 2.5f, 5.5f, 6.5f, 3.5f},
                          std::array<float, 6>{6.5f, 3.5f, 2.5f, 5.5f, 6.5f, 5.5f}}) {
    const auto r = rasterize(tri[0], tri[1], tri[2], tri[3], tri[4], tri[5], kW, kW);
    for (size_t p = 0; p < m.size(); ++p) m[p] += r[p];
  }
  for (int y = 0; y < kW; ++y) {
    for (int x = 0; x < kW; ++x) {
      const bool inside = x >= 2 && x < 6 && y >= 3 && y < 5;  // left/top in, right/bottom out
      EXPECT_EQ(m[static_cast<size_t>(y * kW + x)], inside ? 1 : 0) << x << "," << y;
    }
  }
}

TEST(Rasterizer, BothWindingsGiveTheSameCoverage) {
  const auto ccw = rasterize(3.2f, 1.7f, 1.1f, 9.5f, 12.0f, 6.25f, 16, 16);
  const auto cw = rasterize(3.2f, 1.7f, 12.0f, 6.25f, 1.1f, 9.5f, 16, 16);
  EXPECT_EQ(ccw, cw);
  EXPECT_GT(std::count(ccw.begin(), ccw.end(), 1), 20);
}

TEST(Rasterizer, SnappingRoundsTiesToEven) {
  // (x - 0.5)·256 = 512.5 rounds to 512; 513.5 rounds to 514.
  EXPECT_EQ(snapCoordinate(2.5f + 1.0f / 512), 512);
  EXPECT_EQ(snapCoordinate(2.5f + 3.0f / 512), 514);
  EXPECT_EQ(snapCoordinate(2.5f + 1.0f / 512 + 1.0f / 4096), 513);
  // An edge at 2.5 + 1/512 snaps onto pixel 2's centre, so a left edge there covers it.
  const auto m = rasterize(2.5f + 1.0f / 512, 0.0f, 2.5f + 1.0f / 512, 8.0f, 8.0f, 0.0f, 16, 16);
  EXPECT_EQ(m[1 * 16 + 2], 1);
  const auto n = rasterize(2.5f + 3.0f / 512, 0.0f, 2.5f + 3.0f / 512, 8.0f, 8.0f, 0.0f, 16, 16);
  EXPECT_EQ(n[1 * 16 + 2], 0);
}

TEST(Rasterizer, SnappingEqualsRoundToNearestEvenOverTheWindowRange) {
  // Every tie in [-8, 8) (x·256 - 128 = k + 0.5), negative and positive.
  for (int k = -4096; k < 4096; ++k) {
    const float x = (static_cast<float>(k) + 0.5f) / 256.0f + 0.5f;
    ASSERT_EQ(snapCoordinate(x), static_cast<int32_t>(std::lrint((static_cast<double>(x) - 0.5) * 256.0))) << x;
  }
  // Random coordinates up to the setup limit 2^22, and the limit's neighbours.
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> any(-4194304.0f, 4194304.0f);
  for (int i = 0; i < 100000; ++i) {
    const float x = any(rng);
    ASSERT_EQ(snapCoordinate(x), static_cast<int32_t>(std::lrintf((x - 0.5f) * 256.0f))) << x;
  }
  EXPECT_EQ(snapCoordinate(std::nextafter(4194304.0f, 0.0f)), static_cast<int32_t>(std::lrintf((std::nextafter(4194304.0f, 0.0f) - 0.5f) * 256.0f)));
  EXPECT_EQ(snapCoordinate(-4194303.5f), -1073741824 + 0);  // (-2^22 + 0.5 - 0.5)·256 = -2^30
}

// Edges between coordinates near the setup limit ±2^22: their x and y
// differences (about 2^31 subpixels) are stored in 32 bits (EdgeFunction)
// and must come out exact, so coverage still equals the reference's.
TEST(Rasterizer, EdgesAtTheCoordinateLimitStayExact) {
  const float far = 4194303.5f;  // the largest float below 2^22 whose snap is exact: (far - 0.5)·256 = 2^30 - 256
  const std::array<std::array<float, 6>, 4> triangles = {{
      {-far, -far, far, -far, far, far},        // diagonal through the window's top-left corner
      {-far, -far, far, far, far, -far},        // the same, clockwise
      {-far, 20.25f, far, 3.5f, far, 40.75f},   // long, nearly horizontal edges across the window
      {30.5f, -far, 2.25f, far, -far, -far},
  }};
  for (const auto& t : triangles) {
    const Record a = windowVertex(t[0], t[1]), b = windowVertex(t[2], t[3]), c = windowVertex(t[4], t[5]);
    PrimitiveSetup s;
    ASSERT_TRUE(setupTriangle(a.v.data(), b.v.data(), c.v.data(), context(64, 64), s, nullptr));
    const int32_t X[3] = {snapCoordinate(t[0]), snapCoordinate(t[2]), snapCoordinate(t[4])};
    const int32_t Y[3] = {snapCoordinate(t[1]), snapCoordinate(t[3]), snapCoordinate(t[5])};
    // The edges in either order of the vertices (setup may reverse a clockwise triangle).
    int64_t largest = 0;
    for (uint32_t i = 0; i < s.edgeCount; ++i) {
      bool found = false;
      for (int j = 0; j < 3 && !found; ++j) {
        for (int k = 0; k < 3 && !found; ++k) {
          found = j != k && s.edges[i].dcdx == int64_t{Y[j]} - Y[k] && s.edges[i].dcdy == int64_t{X[j]} - X[k];
        }
      }
      EXPECT_TRUE(found) << "edge " << i << ": " << s.edges[i].dcdx << ", " << s.edges[i].dcdy;
      largest = std::max({largest, std::abs(int64_t{s.edges[i].dcdx}), std::abs(int64_t{s.edges[i].dcdy})});
    }
    EXPECT_GT(largest, int64_t{1} << 30);  // the test reaches the range it is about
    EXPECT_EQ(rasterize(t[0], t[1], t[2], t[3], t[4], t[5], 64, 64), reference(t[0], t[1], t[2], t[3], t[4], t[5], 64, 64));
  }
}

TEST(Rasterizer, DegenerateTrianglesProduceNothing) {
  PrimitiveSetup s;
  const Record a = windowVertex(1, 1), b = windowVertex(5, 5), c = windowVertex(9, 9);
  EXPECT_FALSE(setupTriangle(a.v.data(), b.v.data(), c.v.data(), context(16, 16), s, nullptr));  // collinear
  const Record d = windowVertex(4, 4);
  EXPECT_FALSE(setupTriangle(d.v.data(), d.v.data(), c.v.data(), context(16, 16), s, nullptr));  // repeated vertex
  // Area below the snapping grid: all three snap to one point.
  const Record e = windowVertex(4.0f, 4.0f), f = windowVertex(4.001f, 4.0f), g = windowVertex(4.0f, 4.001f);
  EXPECT_FALSE(setupTriangle(e.v.data(), f.v.data(), g.v.data(), context(16, 16), s, nullptr));
  // NaN and infinite window positions are rejected, not rasterized.
  const Record n = windowVertex(std::nanf(""), 3.0f), inf = windowVertex(INFINITY, 3.0f);
  EXPECT_FALSE(setupTriangle(n.v.data(), b.v.data(), c.v.data(), context(16, 16), s, nullptr));
  EXPECT_FALSE(setupTriangle(inf.v.data(), b.v.data(), d.v.data(), context(16, 16), s, nullptr));
}

TEST(Rasterizer, CullingFollowsFacing) {
  PrimitiveSetup s;
  SetupContext c = context(16, 16);
  // Counter-clockwise as seen in the image (y down): (1,1) -> (1,9) -> (9,1) has positive area.
  const Record a = windowVertex(1, 1), b = windowVertex(1, 9), d = windowVertex(9, 1);
  c.cullMode = VK_CULL_MODE_BACK_BIT;
  EXPECT_TRUE(setupTriangle(a.v.data(), b.v.data(), d.v.data(), c, s, nullptr));
  EXPECT_TRUE(s.frontFacing);
  EXPECT_FALSE(setupTriangle(a.v.data(), d.v.data(), b.v.data(), c, s, nullptr));
  c.frontFace = VK_FRONT_FACE_CLOCKWISE;
  EXPECT_TRUE(setupTriangle(a.v.data(), d.v.data(), b.v.data(), c, s, nullptr));
  c.cullMode = VK_CULL_MODE_FRONT_AND_BACK;
  EXPECT_FALSE(setupTriangle(a.v.data(), d.v.data(), b.v.data(), c, s, nullptr));
}

TEST(Rasterizer, PointsFollowLavapipeSquareRule) {
  // docs/lavapipe-rules.md §4.7: size 2.5 at (8.25, 8.75) covers columns 7-8, rows 7-9.
  Record p = windowVertex(8.25f, 8.75f);
  p.v[kPointSize] = 2.5f;
  PrimitiveSetup s;
  ASSERT_TRUE(setupPoint(p.v.data(), context(16, 16), s, nullptr));
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) EXPECT_EQ(covers(s, x, y), x >= 7 && x <= 8 && y >= 7 && y <= 9) << x << "," << y;
  }
  // Sizes below one pixel still give one pixel.
  p = windowVertex(3.5f, 3.5f);
  p.v[kPointSize] = 0.5f;
  ASSERT_TRUE(setupPoint(p.v.data(), context(16, 16), s, nullptr));
  int n = 0;
  for (int y = 0; y < 16; ++y) {
    for (int x = 0; x < 16; ++x) n += covers(s, x, y) ? 1 : 0;
  }
  EXPECT_EQ(n, 1);
  EXPECT_TRUE(covers(s, 3, 3));
}

TEST(Rasterizer, RectangularLinesFollowLavapipeProbes) {
  // §4.7: width 1 at y = 8.0 covers row 7 only; width 4 rows 6-9; width 3 at
  // y = 8.25 rows 7-9; x from 2 to 14 covers columns 2-13.
  auto rows = [](float y, float width) {
    Record a = windowVertex(2.0f, y), b = windowVertex(14.0f, y);
    SetupContext c = context(16, 16);
    c.lineWidth = width;
    PrimitiveSetup s;
    EXPECT_TRUE(setupLine(a.v.data(), b.v.data(), c, s, nullptr));
    std::vector<int> covered;
    for (int py = 0; py < 16; ++py) {
      bool any = false;
      for (int px = 0; px < 16; ++px) {
        if (covers(s, px, py)) {
          any = true;
          EXPECT_TRUE(px >= 2 && px <= 13) << px;
        }
      }
      if (any) covered.push_back(py);
    }
    return covered;
  };
  EXPECT_EQ(rows(8.0f, 1.0f), (std::vector<int>{7}));
  EXPECT_EQ(rows(8.0f, 4.0f), (std::vector<int>{6, 7, 8, 9}));
  EXPECT_EQ(rows(8.25f, 3.0f), (std::vector<int>{7, 8, 9}));
}

// 1/w and the varyings are interpolated from each primitive's origin pixel
// (setup.hpp): small triangles and lines far from pixel (0, 0) keep their
// values to a few float ULPs of the exact linear interpolation of the same
// float inputs. From the framebuffer origin (lavapipe's A0) a 4-pixel
// triangle at x = 4000 is off by about 5e-5.
TEST(Rasterizer, InterpolationStaysExactFarFromTheOrigin) {
  std::array<Interpolation, kMaxVaryingFloats> modes{};
  modes[0] = Interpolation::NoPerspective;
  SetupContext ctx = context(4096, 4096);
  ctx.varyingCount = 1;
  ctx.interpolation = &modes;
  struct Vertex {
    std::array<float, kVaryingBase + 1> v{};
  };
  auto vertex = [](float x, float y, float oow, float a) {
    Vertex r;
    r.v[kClipW] = 1.0f / oow;
    r.v[kWinX] = x;
    r.v[kWinY] = y;
    r.v[kWinZ] = 0.5f;
    r.v[kWinOOW] = oow;
    r.v[kVaryingBase] = a;
    return r;
  };
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> pos(0.0f, 4088.0f), size(0.5f, 8.0f), unit(0.0f, 1.0f), oow(0.2f, 1.0f);
  double worst = 0;
  uint64_t checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const float x = pos(rng), y = pos(rng), s = size(rng);
    const Vertex v[3] = {vertex(x, y, oow(rng), unit(rng)), vertex(x + s * unit(rng), y + s * unit(rng), oow(rng), unit(rng)),
                         vertex(x + s * unit(rng), y + s * unit(rng), oow(rng), unit(rng))};
    PrimitiveSetup ps;
    Plane plane;
    if (!setupTriangle(v[0].v.data(), v[1].v.data(), v[2].v.data(), ctx, ps, &plane)) continue;
    // Exact barycentrics (in double) of the float window positions.
    const double x0 = v[0].v[kWinX], y0 = v[0].v[kWinY], x1 = v[1].v[kWinX], y1 = v[1].v[kWinY];
    const double x2 = v[2].v[kWinX], y2 = v[2].v[kWinY];
    const double area = (x1 - x0) * (y2 - y0) - (x2 - x0) * (y1 - y0);
    if (std::fabs(area) < 0.05) continue;  // slivers: float set-up itself is the limit there
    std::vector<QuadCoverage> quads;
    rasterizePrimitive(ps, ctx.drawRect, quads);
    for (const QuadCoverage& q : quads) {
      for (uint32_t lane = 0; lane < 4; ++lane) {
        if (!(q.mask & (1u << lane))) continue;
        const int32_t px = q.x + int32_t(lane & 1), py = q.y + int32_t(lane >> 1);
        const double cx = px + 0.5, cy = py + 0.5;
        const double b1 = ((cx - x0) * (y2 - y0) - (x2 - x0) * (cy - y0)) / area;
        const double b2 = ((x1 - x0) * (cy - y0) - (cx - x0) * (y1 - y0)) / area;
        const double b0 = 1 - b1 - b2;
        for (int k = 0; k < 2; ++k) {
          const int slot = k == 0 ? int(kVaryingBase) : int(kWinOOW);
          const double exact = b0 * v[0].v[size_t(slot)] + b1 * v[1].v[size_t(slot)] + b2 * v[2].v[size_t(slot)];
          const float got = evalFromOrigin(ps, k == 0 ? plane : ps.w, px, py);
          worst = std::max(worst, std::fabs(double(got) - exact));
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 10000u);
  EXPECT_LT(worst, 1e-6) << "over " << checked << " values";
  // A short line near the far corner: the value along it, from t.
  Plane linePlane;
  PrimitiveSetup ls;
  const Vertex a = vertex(4000.3f, 3990.6f, 1.0f, 0.25f), b = vertex(4007.9f, 3993.1f, 1.0f, 0.75f);
  ASSERT_TRUE(setupLine(a.v.data(), b.v.data(), ctx, ls, &linePlane));
  std::vector<QuadCoverage> quads;
  rasterizePrimitive(ls, ctx.drawRect, quads);
  const double dx = double(b.v[kWinX]) - a.v[kWinX], dy = double(b.v[kWinY]) - a.v[kWinY];
  double lineWorst = 0;
  uint32_t lineChecked = 0;
  for (const QuadCoverage& q : quads) {
    for (uint32_t lane = 0; lane < 4; ++lane) {
      if (!(q.mask & (1u << lane))) continue;
      const int32_t px = q.x + int32_t(lane & 1), py = q.y + int32_t(lane >> 1);
      const double t = ((px + 0.5 - a.v[kWinX]) * dx + (py + 0.5 - a.v[kWinY]) * dy) / (dx * dx + dy * dy);
      const double exact = 0.25 + t * 0.5;
      lineWorst = std::max(lineWorst, std::fabs(double(evalFromOrigin(ls, linePlane, px, py)) - exact));
      ++lineChecked;
    }
  }
  EXPECT_GT(lineChecked, 5u);
  EXPECT_LT(lineWorst, 1e-6);
}

TEST(Rasterizer, ViewportRectangleRounding) {
  const PixelRect r = viewportRect({4.0f, 4.0f, 8.0f, 8.0f, 0.0f, 1.0f});
  EXPECT_EQ(r.x0, 4);
  EXPECT_EQ(r.y0, 4);
  EXPECT_EQ(r.x1, 12);
  EXPECT_EQ(r.y1, 12);
}

}  // namespace
}  // namespace softvk
