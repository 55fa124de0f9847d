// The lit shaders called directly at chosen inputs, against shading.md's
// formulas evaluated here in double.
#include <gtest/gtest.h>

#include <bit>
#include <limits>
#include <random>
#include <vector>

#include <cmath>
#include <cstring>

#include "softvk/pipeline/program.hpp"
#include "softvk/pipeline/vertex_record.hpp"
#include "softvk/shaders/shading.hpp"

namespace softvk::shaders {
namespace {

using D3 = std::array<double, 3>;

double dot3(const D3& a, const D3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
D3 sub(const D3& a, const D3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
D3 scale(const D3& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
D3 norm(const D3& a) { return scale(a, 1.0 / std::sqrt(dot3(a, a))); }

// shading.md §2 for one light, no shadows, clamped.
D3 phongReference(const D3& P, const D3& N, const D3& eye, const D3& lpos, const D3& lcol, const D3& att, const D3& La,
                  const D3& Le, const D3& Ca, const D3& Cd, const D3& Cs, double ns) {
  const D3 V = norm(sub(eye, P));
  const D3 Lv = sub(lpos, P);
  const double d = std::sqrt(dot3(Lv, Lv));
  const D3 L = norm(Lv);
  const double a = 1.0 / (att[0] + att[1] * d + att[2] * d * d);
  const double nl = dot3(N, L);
  const D3 R = sub(scale(N, 2 * nl), L);
  const double rv = dot3(R, V);
  const double spec = rv > 0 ? std::pow(rv, ns) : 0.0;
  D3 out;
  for (int c = 0; c < 3; ++c) {
    out[c] = Le[c] + Ca[c] * La[c] + a * lcol[c] * (Cd[c] * std::max(nl, 0.0) + Cs[c] * spec);
    out[c] = std::clamp(out[c], 0.0, 1.0);
  }
  return out;
}

struct LightRig {
  FrameUniforms frame{};
  ObjectUniforms object{};
  std::array<std::byte, sizeof(FrameUniforms)> frameBytes{};
  std::array<std::byte, sizeof(ObjectUniforms)> objectBytes{};
  ShaderResources res;

  LightRig() {
    frame.eye = {0, 0, 5, 1};
    frame.ambient = {0.2f, 0.2f, 0.2f, 0};
    frame.params = {1, 0, 0, 0};
    frame.lights[0].position = {2, 3, 4, 1};
    frame.lights[0].color = {1.0f, 0.9f, 0.8f, 0};
    frame.lights[0].attenuation = {1.0f, 0.05f, 0.01f, 0};
    object.model = Mat4<float>::identity();
    object.normalMatrix = Mat4<float>::identity();
    object.emission = {0.05f, 0.0f, 0.0f, 0};
    object.ambient = {0.3f, 0.3f, 0.3f, 0};
    object.diffuse = {0.7f, 0.5f, 0.3f, 1.0f};
    object.specular = {0.5f, 0.5f, 0.5f, 20.0f};
    object.params = {0, 0, 0, 0};
    bind();
  }
  void bind() {
    std::memcpy(frameBytes.data(), &frame, sizeof frame);
    std::memcpy(objectBytes.data(), &object, sizeof object);
    res.sets[kFrameSet][0] = {DescriptorBinding::Kind::UniformBuffer, {frameBytes.data(), sizeof frame}, {}};
    res.sets[kObjectSet][0] = {DescriptorBinding::Kind::UniformBuffer, {objectBytes.data(), sizeof object}, {}};
  }
  D3 reference(const D3& P, const D3& N) const {
    const auto& l = frame.lights[0];
    return phongReference(P, N, {0, 0, 5}, {2, 3, 4}, {l.color.x, l.color.y, l.color.z},
                          {l.attenuation.x, l.attenuation.y, l.attenuation.z}, {0.2, 0.2, 0.2}, {0.05, 0, 0},
                          {0.3, 0.3, 0.3}, {0.7, 0.5, 0.3}, {0.5, 0.5, 0.5}, 20.0);
  }
};

template <class T>
Vec4<T> phongAt(const LightRig& s, const Vec3<T>& P, const Vec3<T>& N) {
  SurfaceVaryings<T> v;
  v.position = P;
  v.normal = N;
  v.color = {T(1), T(1), T(1), T(1)};
  FragmentContext<T> ctx(s.res, {}, true);
  return PhongFS{}(v, ctx);
}

TEST(Shading, PhongMatchesTheFormulaInDouble) {
  LightRig s;
  const std::vector<std::pair<D3, D3>> points = {
      {{0, 0, 0}, {0, 0, 1}}, {{0.5, 0.2, 0.1}, {0.267, 0.535, 0.802}}, {{1, -1, 0}, {0.6, 0, 0.8}}, {{-2, 0.5, 1}, {-0.707, 0, 0.707}}};
  for (const auto& [P, Nraw] : points) {
    const D3 N = norm(Nraw);
    const D3 want = s.reference(P, N);
    const Vec4<double> got = phongAt<double>(s, {P[0], P[1], P[2]}, {N[0], N[1], N[2]});
    const Vec4<float> gotF = phongAt<float>(s, Vec3<float>(Vec3<double>{P[0], P[1], P[2]}), Vec3<float>(Vec3<double>{N[0], N[1], N[2]}));
    for (int c = 0; c < 3; ++c) {
      EXPECT_NEAR(got[c], want[static_cast<size_t>(c)], 1e-6) << "channel " << c;  // double run: tiny differences only
      EXPECT_NEAR(gotF[c], want[static_cast<size_t>(c)], 2e-5) << "channel " << c;
    }
    EXPECT_EQ(gotF.w, 1.0f);
  }
}

TEST(Shading, EdgeCasesGiveNoNaN) {
  LightRig s;
  // Zero-length normal: falls back (no NaN); light exactly at the surface point;
  // R·V <= 0 (no highlight); shininess 0 and huge; attenuation dividing by 0.
  const Vec4<float> zeroNormal = phongAt<float>(s, {0.3f, 0.2f, 0.1f}, {0, 0, 0});
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isfinite(zeroNormal[c]));
  const Vec4<float> atLight = phongAt<float>(s, {2, 3, 4}, {0, 0, 1});
  for (int c = 0; c < 4; ++c) EXPECT_TRUE(std::isfinite(atLight[c]));
  // A normal facing away from the light: no diffuse, but the specular term
  // is not gated by N·L (here R·V > 0), exactly as the reference computes.
  const Vec4<float> away = phongAt<float>(s, {0, 0, 0}, {0, 0, -1});
  const D3 awayWant = s.reference({0, 0, 0}, {0, 0, -1});
  EXPECT_GT(awayWant[0], 0.05 + 0.3 * 0.2);
  EXPECT_NEAR(away.x, awayWant[0], 2e-5);
  for (float ns : {0.0f, 10000.0f}) {
    s.object.specular.w = ns;
    s.bind();
    const Vec4<float> c = phongAt<float>(s, {0.1f, 0.1f, 0.0f}, {0, 0, 1});
    for (int k = 0; k < 4; ++k) EXPECT_TRUE(std::isfinite(c[k])) << ns;
  }
  s.object.specular.w = 20.0f;
  s.frame.lights[0].attenuation = {0, 0, 0, 0};
  s.bind();
  const Vec4<float> noAtt = phongAt<float>(s, {0, 0, 0}, {0, 0, 1});
  EXPECT_NEAR(noAtt.x, 0.05f + 0.3f * 0.2f, 1e-6f);  // a non-positive denominator gives no light
  // Huge attenuated light clamps instead of overflowing.
  s.frame.lights[0].attenuation = {1e-30f, 0, 0, 0};
  s.bind();
  const Vec4<float> bright = phongAt<float>(s, {0, 0, 0}, {0, 0, 1});
  EXPECT_EQ(bright.x, 1.0f);
  EXPECT_TRUE(std::isfinite(bright.y));
}

TEST(Shading, CelBandsAndEdges) {
  LightRig s;
  s.object.specular = {0, 0, 0, 20};
  s.frame.lights[0].position = {0, 0, 100, 1};  // a light along +z
  s.bind();
  auto cel = [&](const Vec3<float>& n, const Vec3<float>& p) {
    SurfaceVaryings<float> v;
    v.position = p;
    v.normal = normalize(n);
    v.color = {1, 1, 1, 1};
    FragmentContext<float> ctx(s.res, {}, true);
    return CelFS{}(v, ctx);
  };
  // N·L = 1: dif' = 0.7 → Cd·0.7·Ci.
  EXPECT_NEAR(cel({0, 0, 1}, {0, 0, 0}).x, 0.7f * 0.7f * 1.0f, 1e-6f);
  // N·L ≈ 0.45 (< 0.5): the 0.3 band; V·N ≈ 0.45 ≥ 0.3: no edge.
  EXPECT_NEAR(cel({0.893f, 0, 0.45f}, {0, 0, 0}).x, 0.7f * 0.3f, 1e-5f);
  // V·N < 0.3: an edge, black.
  EXPECT_EQ(cel({1, 0, 0.2f}, {0, 0, 0}).x, 0.0f);
}

TEST(Shading, GouraudSplitsShadowingLights) {
  // With no shadowing light, the fragment sum equals per-vertex Phong clamped.
  LightRig s;
  VertexInput<double> in;
  in.attributes[kPositionLocation] = {0.5f, 0.2f, 0.1f, 1};
  in.attributes[kNormalLocation] = {0.267f, 0.535f, 0.802f, 0};
  in.attributes[kColorLocation] = {1, 1, 1, 1};
  const auto out = GouraudVS{}(in, s.res);
  FragmentContext<double> ctx(s.res, {}, true);
  const Vec4<double> c = GouraudFS{}(out.varyings, ctx);
  const Vec4<double> phong = phongAt<double>(s, {0.5, 0.2, 0.1}, normalize(Vec3<double>{0.267, 0.535, 0.802}) * 1.0);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], phong[k], 1e-6);
  // A shadowing light's term travels separately.
  s.frame.lights[0].attenuation.w = 1.0f;
  s.bind();
  const auto split = GouraudVS{}(in, s.res);
  EXPECT_GT(split.varyings.diffuse[0].x, 0.0);
  EXPECT_NEAR(split.varyings.base.x, 0.05 + 0.3 * 0.2, 1e-6);
}

TEST(Shading, UnshadowedGouraudIsBitIdenticalWithoutShadowingLights) {
  // The compact varyings (used when no light casts shadows) give exactly the
  // colour of the full ones, vertex stage and fragment stage, in float.
  LightRig s;
  s.frame.params.x = 3;
  s.frame.lights[1] = s.frame.lights[0];
  s.frame.lights[1].position = {-3, 1, 2, 1};
  s.frame.lights[2] = s.frame.lights[0];
  s.frame.lights[2].position = {0, -4, 3, 0};  // directional
  s.bind();
  std::mt19937 rng(7);
  std::uniform_real_distribution<float> u(-1.0f, 1.0f);
  for (int i = 0; i < 2000; ++i) {
    VertexInput<float> in;
    in.attributes[kPositionLocation] = {u(rng), u(rng), u(rng), 1};
    in.attributes[kNormalLocation] = {u(rng), u(rng), u(rng), 0};
    in.attributes[kColorLocation] = {0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng), 0.5f + 0.5f * u(rng), 1};
    const auto full = GouraudVS{}(in, s.res);
    const auto compact = GouraudUnshadowedVS{}(in, s.res);
    FragmentContext<float> ctx(s.res, {}, true);
    const Vec4<float> a = GouraudFS{}(full.varyings, ctx);
    const Vec4<float> b = GouraudFS{}(compact.varyings, ctx);
    for (int k = 0; k < 4; ++k) ASSERT_EQ(a[k], b[k]) << "vertex " << i << " channel " << k;
    for (int k = 0; k < 4; ++k) ASSERT_EQ(full.position[k], compact.position[k]);
  }
  static_assert(sizeof(GouraudUnshadowedVaryings<float>) == 9 * sizeof(float));
  static_assert(sizeof(GouraudUnshadowedVaryings<float, false>) == 4 * sizeof(float));  // without texture coordinates: C and alpha
  static_assert(sizeof(SurfaceVaryings<float, false>) == 10 * sizeof(float));
  static_assert(sizeof(FlatVaryings<float, false>) == 4 * sizeof(float));
}

TEST(Shading, FlatLightsTheCentroidWithTheFaceNormal) {
  LightRig s;
  VertexInput<double> in;
  in.attributes[kPositionLocation] = {0, 0, 0, 1};
  in.attributes[kCorner0Location] = {0, 0, 0, 1};
  in.attributes[kCorner1Location] = {1, 0, 0, 1};
  in.attributes[kCorner2Location] = {0, 1, 0, 1};
  in.attributes[kColorLocation] = {1, 1, 1, 1};
  const auto out = FlatVS{}(in, s.res);
  const D3 want = s.reference({1.0 / 3, 1.0 / 3, 0}, {0, 0, 1});
  for (int c = 0; c < 3; ++c) EXPECT_NEAR(out.varyings.color[c], want[static_cast<size_t>(c)], 1e-6);
}

TEST(Shading, VertexColoursModulateAmbientDiffuseAndAlpha) {
  LightRig s;
  s.object.params.x = 1.0f;
  s.object.diffuse.w = 0.5f;
  s.object.specular = {0, 0, 0, 20};
  s.bind();
  SurfaceVaryings<float> v;
  v.position = {0, 0, 0};
  v.normal = {0, 0, -1};  // only Le + Ca∘La
  v.color = {0.5f, 1.0f, 1.0f, 0.5f};
  FragmentContext<float> ctx(s.res, {}, true);
  const Vec4<float> c = PhongFS{}(v, ctx);
  EXPECT_NEAR(c.x, 0.05f + 0.3f * 0.5f * 0.2f, 1e-6f);
  EXPECT_NEAR(c.w, 0.25f, 1e-6f);
}

// Vertex stages that offer four vertices at once (kQuadVertices) give, lane
// by lane, the records of one-by-one shading: every built-in stage, several
// lights (a shadowing one, a directional one), random attributes with zero
// vectors, huge and NaN values among them.
struct AnyVaryingsFS {  // the program needs a fragment stage; only the vertex stage runs
  template <class T, class V>
  Vec4<T> operator()(const V&, FragmentContext<T>&) const { return {}; }
};

// Random shader inputs in [-2, 2], with zero, NaN and 1e30 each one time in
// `oneIn`.
class RandomInputs {
 public:
  RandomInputs(uint32_t seed, int oneIn) : rng_(seed), special_(0, oneIn) {}
  float operator()() {
    switch (special_(rng_)) {
      case 0: return 0.0f;
      case 1: return std::numeric_limits<float>::quiet_NaN();
      case 2: return 1e30f;
      default: return u_(rng_);
    }
  }

 private:
  std::mt19937 rng_;
  std::uniform_real_distribution<float> u_{-2.0f, 2.0f};
  std::uniform_int_distribution<int> special_;
};

template <class VS>
void expectFourAtOnceEqualsOneByOne(const LightRig& s, uint32_t seed) {
  const ShaderProgram prog = makeShaderProgram(VS{}, AnyVaryingsFS{});
  ASSERT_NE(prog.vertex4, nullptr);
  const uint32_t stride = vertexStride(prog.varyingCount);
  RandomInputs value(seed, 30);
  for (int trial = 0; trial < 500; ++trial) {
    std::array<VertexInput<float>, 4> in;
    for (VertexInput<float>& v : in) {
      for (auto& a : v.attributes) a = {value(), value(), value(), trial % 3 == 0 ? value() : 1.0f};
      if (trial % 5 == 0) v.attributes[kNormalLocation] = {0, 0, 0, 0};
    }
    std::vector<float> one(4 * stride), four(4 * stride);
    for (int l = 0; l < 4; ++l) prog.vertex(prog.vertexShader.get(), in[l], s.res, one.data() + l * stride);
    float* recs[4] = {four.data(), four.data() + stride, four.data() + 2 * stride, four.data() + 3 * stride};
    prog.vertex4(prog.vertexShader.get(), in.data(), s.res, recs);
    for (size_t i = 0; i < one.size(); ++i) {
      ASSERT_EQ(std::bit_cast<uint32_t>(one[i]), std::bit_cast<uint32_t>(four[i])) << "trial " << trial << " float " << i;
    }
  }
}

TEST(Shading, VertexStagesGiveTheSameRecordsFourAtOnce) {
  LightRig s;
  s.frame.params.x = 3;
  s.frame.lights[1] = s.frame.lights[0];
  s.frame.lights[1].position = {-3, 1, 2, 1};
  s.frame.lights[1].attenuation.w = 1.0f;  // casts shadows
  s.frame.lights[2] = s.frame.lights[0];
  s.frame.lights[2].position = {0, -4, 3, 0};  // directional
  s.object.specular = {0.5f, 0.5f, 0.5f, 20};
  s.object.params.x = 1.0f;  // vertex colours
  s.bind();
  expectFourAtOnceEqualsOneByOne<SurfaceVS>(s, 1);
  expectFourAtOnceEqualsOneByOne<FlatVS>(s, 2);
  expectFourAtOnceEqualsOneByOne<ConstantVS>(s, 3);
  expectFourAtOnceEqualsOneByOne<GouraudVS>(s, 4);
  expectFourAtOnceEqualsOneByOne<GouraudUnshadowedVS>(s, 5);
  expectFourAtOnceEqualsOneByOne<ShadowVS>(s, 6);
}

// The fragment stages run on two quads at once in the rasterizer (QuadPair);
// every lane must be what the stage gives on its quad alone: every built-in
// stage, with textures (sRGB with mips, UNORM), a shadow map with PCF,
// several lights, random varyings with zero, huge and NaN values among them.
struct PairRig {
  LightRig s;
  std::vector<uint32_t> texels0, texels1;
  std::vector<float> depths;
  TextureView tex0, tex1, shadowMap;
  SamplerState linearRepeat, nearestClamp, compare;
  PairRig() {
    std::mt19937 rng(11);
    for (int i = 0; i < 32 * 32 + 16 * 16; ++i) texels0.push_back(static_cast<uint32_t>(rng()));
    for (int i = 0; i < 8 * 8; ++i) texels1.push_back(static_cast<uint32_t>(rng()));
    std::uniform_real_distribution<float> d(0.0f, 1.0f);
    for (int i = 0; i < 16 * 16; ++i) depths.push_back(d(rng));
    tex0.format = VK_FORMAT_R8G8B8A8_SRGB;
    tex0.levelCount = 2;
    tex0.layerCount = 1;
    tex0.levels[0] = {reinterpret_cast<const std::byte*>(texels0.data()), 32, 32, 128, 4096};
    tex0.levels[1] = {reinterpret_cast<const std::byte*>(texels0.data() + 1024), 16, 16, 64, 1024};
    tex1.format = VK_FORMAT_R8G8B8A8_UNORM;
    tex1.levelCount = tex1.layerCount = 1;
    tex1.levels[0] = {reinterpret_cast<const std::byte*>(texels1.data()), 8, 8, 32, 256};
    shadowMap.format = VK_FORMAT_D32_SFLOAT;
    shadowMap.depth = true;
    shadowMap.levelCount = shadowMap.layerCount = 1;
    shadowMap.levels[0] = {reinterpret_cast<const std::byte*>(depths.data()), 16, 16, 64, 1024};
    linearRepeat.magFilter = linearRepeat.minFilter = VK_FILTER_LINEAR;
    linearRepeat.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
    linearRepeat.addressModeU = linearRepeat.addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
    nearestClamp.addressModeU = nearestClamp.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    compare = nearestClamp;
    compare.magFilter = compare.minFilter = VK_FILTER_LINEAR;
    compare.compareEnable = true;
    compare.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    s.frame.params = {3, 1, 0, 0};  // three lights, 2x2 PCF
    s.frame.lights[1] = s.frame.lights[0];
    s.frame.lights[1].position = {-3, 1, 2, 1};
    s.frame.lights[1].attenuation.w = 1.0f;  // casts shadows
    s.frame.lights[1].shadowViewProj = Mat4<float>::identity();
    s.frame.lights[2] = s.frame.lights[0];
    s.frame.lights[2].position = {0, -4, 3, 0};  // directional
    s.object.params = {1, static_cast<float>(TextureMode::Modulate), static_cast<float>(TextureMode::Decal), 0};
    s.bind();
    using Kind = DescriptorBinding::Kind;
    s.res.sets[kObjectSet][kTextureBinding] = {Kind::CombinedImageSampler, {}, {&tex0, &linearRepeat, {}}};
    s.res.sets[kObjectSet][kTextureBinding + 1] = {Kind::CombinedImageSampler, {}, {&tex1, &nearestClamp, {}}};
    s.res.sets[kFrameSet][kShadowMapBinding + 1] = {Kind::CombinedImageSampler, {}, {&shadowMap, &compare, {}}};
  }
};

template <template <class> class V, class FS>
void expectPairEqualsQuads(const PairRig& rig, const FS& fs, uint32_t seed) {
  constexpr uint32_t kN = detail::floatCount<V<float>>();
  static_assert(kN > 0);
  RandomInputs value(seed, 40);
  auto random4 = [&]() { return Quad{}.v + Quad::Vector{value(), value(), value(), value()}; };
  for (int trial = 0; trial < 400; ++trial) {
    Quad lanes[2][kN];
    Vec4<Quad> coord[2];
    for (int h = 0; h < 2; ++h) {
      for (uint32_t k = 0; k < kN; ++k) lanes[h][k].v = random4();
      // Neighbouring lanes close together, as in a real quad (textures then
      // pick a level); some quads far apart.
      if (trial % 2 == 0) {
        for (uint32_t k = 0; k < kN; ++k) {
          for (int l = 1; l < 4; ++l) lanes[h][k][l] = lanes[h][k][0] + 0.01f * static_cast<float>(l);
        }
      }
      coord[h] = {Quad(10.5f), Quad(20.5f), Quad(0.5f), Quad(1.0f)};
    }
    V<Quad> q[2];
    V<QuadPair> pair;
    QuadPair pairLanes[kN];
    for (uint32_t k = 0; k < kN; ++k) pairLanes[k] = pairOf(lanes[0][k], lanes[1][k]);
    std::memcpy(static_cast<void*>(&q[0]), lanes[0], sizeof(q[0]));
    std::memcpy(static_cast<void*>(&q[1]), lanes[1], sizeof(q[1]));
    std::memcpy(static_cast<void*>(&pair), pairLanes, sizeof(pair));
    if constexpr (std::is_same_v<V<Quad>, SurfaceVaryings<Quad>>) {
      if (trial % 4 == 1) {  // no interpolated normal: the face normal from the derivatives
        q[0].normal = q[1].normal = Vec3<Quad>(Quad(0.0f), Quad(0.0f), Quad(0.0f));
        pair.normal = Vec3<QuadPair>(QuadPair(0.0f), QuadPair(0.0f), QuadPair(0.0f));
      }
    }
    Vec4<Quad> one[2];
    for (int h = 0; h < 2; ++h) {
      FragmentContext<Quad> ctx(rig.s.res, coord[h], true);
      one[h] = fs(q[h], ctx);
    }
    const Vec4<QuadPair> pc = pairOf(coord[0], coord[1]);
    FragmentContext<QuadPair> ctx(rig.s.res, pc, true);
    const Vec4<QuadPair> two = fs(pair, ctx);
    for (int c = 0; c < 4; ++c) {
      for (int l = 0; l < 8; ++l) {
        const float pairLane = two[c].v[l], quadLane = one[l / 4][c].v[l % 4];
        ASSERT_EQ(std::bit_cast<uint32_t>(pairLane), std::bit_cast<uint32_t>(quadLane))
            << "trial " << trial << " channel " << c << " lane " << l;
      }
    }
  }
}

TEST(Shading, FragmentStagesGiveTheSameColoursOnTwoQuadsAtOnce) {
  const PairRig rig;
  expectPairEqualsQuads<SurfaceVaryings>(rig, PhongFS{}, 1);
  expectPairEqualsQuads<SurfaceVaryings>(rig, PhongFS{true}, 2);
  expectPairEqualsQuads<SurfaceVaryings>(rig, CelFS{}, 3);
  expectPairEqualsQuads<SurfaceVaryings>(rig, CelFS{true}, 4);
  expectPairEqualsQuads<SurfaceVaryings>(rig, UnlitFS{}, 5);
  expectPairEqualsQuads<FlatVaryings>(rig, FlatFS{}, 6);
  expectPairEqualsQuads<GouraudVaryings>(rig, GouraudFS{true}, 7);
  expectPairEqualsQuads<GouraudUnshadowedVaryings>(rig, GouraudFS{}, 8);
}

}  // namespace
}  // namespace softvk::shaders
