// The shader testing kit (softvk/testing.hpp) on a custom toon pair, as
// docs/api.md's walkthrough writes it: uniforms and a texture bound without
// a device, both stages on every number type, and triangles shaded through
// the rasterizer.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "softvk/softvk.hpp"
#include "softvk/testing.hpp"

namespace softvk {
namespace {

// ---- the pair under test (the walkthrough's) ----
struct ToonUniforms {
  Mat4<float> mvp;
  Vec4<float> lightDir;  // towards the light, normalized
  Vec4<float> color;
};

template <class T> struct ToonVaryings {
  Vec3<T> normal;
  Vec2<T> uv;
};

struct ToonVS {
  template <class T> using Varyings = ToonVaryings<T>;
  static constexpr bool kQuadVertices = true;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& r) const {
    const ToonUniforms& u = uniform<ToonUniforms>(r, 0, 0);
    VertexOutput<T, Varyings<T>> out;
    out.position = Mat4<T>(u.mvp) * in.attribute(0);
    out.varyings.normal = in.attribute(1).xyz();
    out.varyings.uv = {in.attribute(2).x, in.attribute(2).y};
    return out;
  }
};

struct ToonFS {
  template <class T>
  Vec4<T> operator()(const ToonVaryings<T>& v, FragmentContext<T>& ctx) const {
    const ToonUniforms& u = uniform<ToonUniforms>(ctx, 0, 0);
    const T nl = dot(normalize(v.normal), Vec3<T>(u.lightDir.xyz()));
    const T band = select(nl > T(0.5f), T(1.0f), select(nl > T(0.0f), T(0.6f), T(0.3f)));
    const Vec4<T> tex = ctx.texture(0, 1, v.uv);
    return {band * T(u.color.x) * tex.x, band * T(u.color.y) * tex.y, band * T(u.color.z) * tex.z, T(1.0f)};
  }
};

// A white 1x1 texture, for tests that do not look at it.
testing::Texture white() {
  const std::array<uint8_t, 4> px{255, 255, 255, 255};
  return testing::Texture::rgba8(1, 1, px);
}

void bindToon(testing::Resources& res, Vec4<float> lightDir) {
  res.uniform(0, 0, ToonUniforms{Mat4<float>::identity(), lightDir, {1.0f, 0.5f, 0.25f, 1.0f}});
}

TEST(TestingKit, VertexStageOnFloatDoubleAndQuad) {
  testing::Resources res;
  bindToon(res, {0, 0, 1, 0});
  const VertexInput<float> v = testing::vertex({{0.25f, -0.5f, 0.75f, 1.0f}, {0, 0, 1, 0}, {0.3f, 0.7f, 0, 0}});
  const auto f = testing::runVertex<float>(ToonVS{}, v, res);
  const auto d = testing::runVertex<double>(ToonVS{}, v, res);
  EXPECT_EQ(f.position.x, 0.25f);
  EXPECT_EQ(d.position.y, -0.5);
  EXPECT_FLOAT_EQ(f.varyings.uv.y, 0.7f);
  std::array<VertexInput<float>, 4> four{v, v, v, v};
  four[2].attributes[0].x = 0.5f;
  const auto q = testing::runVertex4(ToonVS{}, four, res);
  EXPECT_EQ(q.position.x[0], 0.25f);
  EXPECT_EQ(q.position.x[2], 0.5f);
}

TEST(TestingKit, FragmentStageBandsOnEveryNumberType) {
  testing::Resources res;
  bindToon(res, {0, 0, 1, 0});
  res.texture(0, 1, white());
  // The three bands of N·L: above 0.5, between 0 and 0.5, below 0.
  const std::array<Vec3<float>, 3> normals = {Vec3<float>{0, 0, 1}, Vec3<float>{0.9f, 0, 0.3f}, Vec3<float>{0, 0, -1}};
  const std::array<float, 3> bands = {1.0f, 0.6f, 0.3f};
  for (size_t i = 0; i < 3; ++i) {
    const ToonVaryings<float> vf{normals[i], {0.5f, 0.5f}};
    EXPECT_FLOAT_EQ(testing::runFragment<float>(ToonFS{}, vf, res).x, bands[i]) << "band " << i;
    const ToonVaryings<double> vd{Vec3<double>(normals[i]), {0.5, 0.5}};
    EXPECT_NEAR(testing::runFragment<double>(ToonFS{}, vd, res).y, 0.5 * bands[i], 1e-6);
  }
  // A quad pair whose lanes take the three bands in turn gives each lane its own.
  ToonVaryings<QuadPair> vp;
  for (int l = 0; l < 8; ++l) {
    const Vec3<float>& n = normals[static_cast<size_t>(l % 3)];
    vp.normal.x.v[l] = n.x;
    vp.normal.y.v[l] = n.y;
    vp.normal.z.v[l] = n.z;
  }
  vp.uv = {QuadPair(0.5f), QuadPair(0.5f)};
  const Vec4<QuadPair> c = testing::runFragment<QuadPair>(ToonFS{}, vp, res);
  for (int l = 0; l < 8; ++l) EXPECT_FLOAT_EQ(c.x.v[l], bands[static_cast<size_t>(l % 3)]) << "lane " << l;
}

TEST(TestingKit, TextureFromPixels) {
  testing::Resources res;
  bindToon(res, {0, 0, 1, 0});
  // 2x2: red, green / blue, white; nearest filtering (the default sampler).
  const std::array<uint8_t, 16> px{255, 0, 0, 255, 0, 255, 0, 255, 0, 0, 255, 255, 255, 255, 255, 255};
  res.texture(0, 1, testing::Texture::rgba8(2, 2, px));
  auto at = [&](float s, float t) { return testing::runFragment<float>(ToonFS{}, ToonVaryings<float>{{0, 0, 1}, {s, t}}, res); };
  EXPECT_FLOAT_EQ(at(0.25f, 0.25f).x, 1.0f);   // red texel: colour.x · 1
  EXPECT_FLOAT_EQ(at(0.75f, 0.25f).y, 0.5f);   // green texel: colour.y · 1
  EXPECT_FLOAT_EQ(at(0.25f, 0.75f).z, 0.25f);  // blue texel: colour.z · 1
  EXPECT_FLOAT_EQ(at(0.25f, 0.75f).x, 0.0f);
  EXPECT_THROW(res.texture(0, 1, testing::Texture::rgba8(3, 3, px)), std::invalid_argument);  // 16 bytes for 3x3
  EXPECT_THROW(res.uniform(kMaxDescriptorSets, 0, 1.0f), std::invalid_argument);
}

// Shows the interpolated texture coordinates as red and green.
struct UvFS {
  template <class T>
  Vec4<T> operator()(const ToonVaryings<T>& v, FragmentContext<T>&) const {
    return {v.uv.x, v.uv.y, T(0.0f), T(1.0f)};
  }
};

TEST(TestingKit, ShadeTrianglesInterpolatesAtPixelCentres) {
  testing::Resources res;
  bindToon(res, {0, 0, 1, 0});
  res.texture(0, 1, white());
  // A full-screen quad with uv = (x, y) in [0, 1].
  auto corner = [](float x, float y) { return testing::vertex({{2 * x - 1, 2 * y - 1, 0.5f, 1.0f}, {0, 0, 1, 0}, {x, y, 0, 0}}); };
  const std::vector<VertexInput<float>> quad = {corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 0), corner(1, 1), corner(0, 1)};
  const testing::Image img = testing::shadeTriangles(ToonVS{}, UvFS{}, quad, 8, 4, res);
  EXPECT_EQ(img.coveredCount(), 32u);
  for (uint32_t y = 0; y < 4; ++y) {
    for (uint32_t x = 0; x < 8; ++x) {
      EXPECT_NEAR(img.at(x, y).x, (static_cast<float>(x) + 0.5f) / 8, 1e-6f) << x << "," << y;
      EXPECT_NEAR(img.at(x, y).y, (static_cast<float>(y) + 0.5f) / 4, 1e-6f) << x << "," << y;
    }
  }
  // One triangle, the lower-left half in clip space (window y grows down):
  // a pixel is covered exactly when its centre is inside or on a top-left edge.
  const std::vector<VertexInput<float>> half = {corner(0, 0), corner(1, 0), corner(0, 1)};
  const testing::Image h = testing::shadeTriangles(ToonVS{}, ToonFS{}, half, 8, 8, res);
  size_t inside = 0;
  for (uint32_t y = 0; y < 8; ++y) {
    for (uint32_t x = 0; x < 8; ++x) {
      const bool strictlyInside = x + y < 7;
      const bool outside = x + y > 7;
      if (strictlyInside) {
        EXPECT_TRUE(h.coveredAt(x, y)) << x << "," << y;
      }
      if (outside) {
        EXPECT_FALSE(h.coveredAt(x, y)) << x << "," << y;
        EXPECT_EQ(h.at(x, y).w, 0.0f);  // the clear colour
      }
      if (h.coveredAt(x, y)) {
        EXPECT_FLOAT_EQ(h.at(x, y).x, 1.0f);  // N·L = 1: the top band, colour.x
      }
      inside += strictlyInside ? 1 : 0;
    }
  }
  EXPECT_GE(h.coveredCount(), inside);
  EXPECT_LE(h.coveredCount(), inside + 8);  // at most the 8 centres on the diagonal
}

}  // namespace
}  // namespace softvk
