// Homogeneous clipping: outputs lie in the view volume and on the planes they
// were cut by, attributes follow the clip-space parameter, and primitives
// behind the eye or outside vanish.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "softvk/pipeline/clipper.hpp"

namespace softvk {
namespace {

constexpr uint32_t kN = 2;  // varyings: one smooth, one noperspective
const std::array<Interpolation, kMaxVaryingFloats> kInterp = [] {
  std::array<Interpolation, kMaxVaryingFloats> a{};
  a[1] = Interpolation::NoPerspective;
  return a;
}();

ClipContext context() {
  ClipContext c;
  c.varyingCount = kN;
  c.interpolation = &kInterp;
  c.viewport = ViewportTransform::from({0, 0, 64, 64, 0, 1});
  return c;
}

std::array<float, vertexStride(kN)> vertex(float x, float y, float z, float w, float a) {
  std::array<float, vertexStride(kN)> v{};
  v[0] = x;
  v[1] = y;
  v[2] = z;
  v[3] = w;
  v[kVaryingBase] = a;
  v[kVaryingBase + 1] = a;
  return v;
}

bool insideVolume(const float* v, float eps) {
  const float w = v[3];
  return v[0] <= w + eps && v[0] >= -w - eps && v[1] <= w + eps && v[1] >= -w - eps && v[2] >= -eps && v[2] <= w + eps;
}

TEST(Clipper, OutcodesNameThePlanes) {
  const ClipContext c = context();
  EXPECT_EQ(clipCode(vertex(0, 0, 0.5f, 1, 0).data(), c), 0u);
  EXPECT_EQ(clipCode(vertex(2, 0, 0.5f, 1, 0).data(), c), 1u << 0);
  EXPECT_EQ(clipCode(vertex(-2, 0, 0.5f, 1, 0).data(), c), 1u << 1);
  EXPECT_EQ(clipCode(vertex(0, 2, 0.5f, 1, 0).data(), c), 1u << 2);
  EXPECT_EQ(clipCode(vertex(0, -2, 0.5f, 1, 0).data(), c), 1u << 3);
  EXPECT_EQ(clipCode(vertex(0, 0, -0.5f, 1, 0).data(), c), 1u << 4);
  EXPECT_EQ(clipCode(vertex(0, 0, 2, 1, 0).data(), c), 1u << 5);
  EXPECT_NE(clipCode(vertex(std::nanf(""), 0, 0.5f, 1, 0).data(), c), 0u);  // NaN is outside
  ClipContext g = c;
  g.guardBand = true;
  EXPECT_EQ(clipCode(vertex(1.5f, -1.9f, 0.5f, 1, 0).data(), g), 0u);  // within the 2w band
}

TEST(Clipper, TriangleCrossingTheNearPlaneWithAVertexBehindTheEye) {
  const ClipContext c = context();
  // v2 is behind the eye (w < 0).
  const auto v0 = vertex(-0.5f, -0.5f, 0.5f, 1.0f, 0.0f), v1 = vertex(0.5f, -0.5f, 0.5f, 1.0f, 1.0f),
             v2 = vertex(0.0f, 0.5f, -1.5f, -0.5f, 2.0f);
  std::vector<float> out(kMaxClipVertices * vertexStride(kN));
  const uint32_t n = clipTriangle(v0.data(), v1.data(), v2.data(), c, out.data());
  ASSERT_EQ(n, 4u);
  for (uint32_t i = 0; i < n; ++i) {
    const float* v = out.data() + i * vertexStride(kN);
    EXPECT_TRUE(insideVolume(v, 1e-6f)) << i;
    EXPECT_GT(v[3], 0.0f);
    // The smooth attribute is linear in clip space along the cut edges:
    // here a = 2·(1 - t)… at the near plane z = 0: check a lies in [0, 2].
    EXPECT_GE(v[kVaryingBase], 0.0f);
    EXPECT_LE(v[kVaryingBase], 2.0f);
  }
  // The first output vertex is the provoking one, unchanged.
  EXPECT_EQ(out[0], v0[0]);
  EXPECT_EQ(out[kVaryingBase], 0.0f);
  // Cut vertices lie on the near plane z = 0 exactly where the edge crosses it.
  const float* cut = out.data() + 2 * vertexStride(kN);
  EXPECT_NEAR(cut[2], 0.0f, 1e-6f);
  // Edge v1 -> v2 crosses z = 0 at t = 0.5/2.0 = 0.25 (from v1): a = 1 + 0.25·(2 - 1).
  EXPECT_NEAR(cut[kVaryingBase], 1.25f, 1e-6f);
}

// A cut vertex is interpolated from the edge's endpoint nearer the plane
// (t <= 0.5), as Mesa 22.3's clipper does: near = near + t·(far - near) with
// t = dp_near / (dp_near - dp_far). Interpolating from the other endpoint
// rounds differently, and the depth of the clipped triangle shows it.
TEST(Clipper, CutVerticesInterpolateFromTheEndpointNearerThePlane) {
  const ClipContext c = context();
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> xy(-0.7f, 0.7f), w(0.5f, 3.0f), inside(0.01f, 0.99f), behind(-2.0f, -0.01f);
  std::vector<float> out(kMaxClipVertices * vertexStride(kN));
  int distinguishing = 0;
  for (int i = 0; i < 200; ++i) {
    // Only the near plane (z >= 0) cuts: a is behind it, b and d in front.
    const float wa = w(rng), wb = w(rng), wd = w(rng);
    const auto a = vertex(xy(rng) * wa, xy(rng) * wa, behind(rng) * wa, wa, 0);
    const auto b = vertex(xy(rng) * wb, xy(rng) * wb, inside(rng) * wb, wb, 1);
    const auto d = vertex(xy(rng) * wd, xy(rng) * wd, inside(rng) * wd, wd, 2);
    ASSERT_EQ(clipTriangle(a.data(), b.data(), d.data(), c, out.data()), 4u);
    // Output: cut(a→b), b, d, cut(d→a).
    const float* cuts[2] = {out.data(), out.data() + 3 * vertexStride(kN)};
    const float* ends[2] = {b.data(), d.data()};
    for (int e = 0; e < 2; ++e) {
      const float dpIn = ends[e][2], dpOut = a[2];
      const bool outNearer = -dpOut < dpIn;
      const float* nearV = outNearer ? a.data() : ends[e];
      const float* farV = outNearer ? ends[e] : a.data();
      const float dpNear = outNearer ? dpOut : dpIn, dpFar = outNearer ? dpIn : dpOut;
      const float t = dpNear / (dpNear - dpFar);
      const float tOther = dpFar / (dpFar - dpNear);
      for (int k = 0; k < 4; ++k) {
        const float expected = nearV[k] + t * (farV[k] - nearV[k]);
        const float other = farV[k] + tOther * (nearV[k] - farV[k]);
        EXPECT_EQ(cuts[e][k], expected) << "triangle " << i << " edge " << e << " component " << k;
        distinguishing += expected != other ? 1 : 0;
      }
    }
  }
  EXPECT_GT(distinguishing, 50);  // the rule is observable in these cases
}

TEST(Clipper, EverythingBehindTheEyeOrOutsideVanishes) {
  const ClipContext c = context();
  std::vector<float> out(kMaxClipVertices * vertexStride(kN));
  const auto a = vertex(0, 0, -1, -1, 0), b = vertex(1, 0, -1, -1, 0), d = vertex(0, 1, -2, -1, 0);
  EXPECT_EQ(clipTriangle(a.data(), b.data(), d.data(), c, out.data()), 0u);
  const auto e = vertex(2, 0, 0.5f, 1, 0), f = vertex(3, 0, 0.5f, 1, 0), g = vertex(2, 1, 0.5f, 1, 0);
  EXPECT_EQ(clipTriangle(e.data(), f.data(), g.data(), c, out.data()), 0u);
  // A vertex with w = 0 at the origin cannot be projected: the rest survive or not, but no NaN comes out.
  const auto z0 = vertex(0, 0, 0, 0, 0), h = vertex(-0.5f, 0.5f, 0.5f, 1, 1), k = vertex(0.5f, 0.5f, 0.5f, 1, 1);
  const uint32_t n = clipTriangle(z0.data(), h.data(), k.data(), c, out.data());
  for (uint32_t i = 0; i < n * vertexStride(kN); ++i) EXPECT_FALSE(std::isnan(out[i]));
  const auto nan = vertex(std::nanf(""), 0, 0.5f, 1, 0);
  EXPECT_EQ(clipTriangle(nan.data(), h.data(), k.data(), c, out.data()), 0u);
}

TEST(Clipper, RandomTrianglesStayInsideTheVolume) {
  const ClipContext c = context();
  std::mt19937 rng(21);
  std::uniform_real_distribution<float> u(-3.0f, 3.0f);
  std::vector<float> out(kMaxClipVertices * vertexStride(kN));
  int clipped = 0;
  for (int i = 0; i < 2000; ++i) {
    const auto a = vertex(u(rng), u(rng), u(rng), u(rng), 0), b = vertex(u(rng), u(rng), u(rng), u(rng), 1),
               d = vertex(u(rng), u(rng), u(rng), u(rng), 2);
    const uint32_t n = clipTriangle(a.data(), b.data(), d.data(), c, out.data());
    ASSERT_LE(n, kMaxClipVertices);
    clipped += n > 0 ? 1 : 0;
    for (uint32_t k = 0; k < n; ++k) {
      const float* v = out.data() + k * vertexStride(kN);
      EXPECT_TRUE(insideVolume(v, 1e-5f * std::max(1.0f, std::fabs(v[3]))));
    }
  }
  EXPECT_GT(clipped, 100);
}

TEST(Clipper, LinesAreCutAtThePlanes) {
  const ClipContext c = context();
  std::vector<float> out(2 * vertexStride(kN));
  const auto a = vertex(-2, 0, 0.5f, 1, 0), b = vertex(2, 0, 0.5f, 1, 4);
  ASSERT_TRUE(clipLine(a.data(), b.data(), c, out.data()));
  EXPECT_FLOAT_EQ(out[0], -1.0f);
  EXPECT_FLOAT_EQ(out[vertexStride(kN)], 1.0f);
  EXPECT_FLOAT_EQ(out[kVaryingBase], 1.0f);
  EXPECT_FLOAT_EQ(out[vertexStride(kN) + kVaryingBase], 3.0f);
  const auto e = vertex(2, 0, 0.5f, 1, 0), f = vertex(3, 1, 0.5f, 1, 0);
  EXPECT_FALSE(clipLine(e.data(), f.data(), c, out.data()));
}

}  // namespace
}  // namespace softvk
