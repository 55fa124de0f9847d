// The stock functor shaders called directly, on each number type.
#include <gtest/gtest.h>

#include "softvk/shaders/basic.hpp"

namespace softvk {
namespace {

template <class T>
void vertexStagePassesThrough() {
  VertexInput<T> in;
  in.attributes[0] = {0.25f, -0.5f, 0.75f, 2.0f};
  in.attributes[1] = {0.1f, 0.2f, 0.3f, 0.4f};
  ShaderResources res;
  const auto out = shaders::ClipSpaceColorVS<>{}(in, res);
  EXPECT_EQ(out.position.x, T(0.25f));
  EXPECT_EQ(out.position.w, T(2.0f));
  EXPECT_EQ(out.varyings.color.z, T(0.3f));
  EXPECT_EQ(out.pointSize, T(1));
}

// A templated stage reads a uniform with the free uniform<U>(ctx, …), no
// `ctx.template` needed; unbound or too small reads zeros.
struct Tint {
  float r, g, b, a;
};
template <class T, class Context>
Vec4<T> tinted(const Context& ctx) {
  const Tint& t = uniform<Tint>(ctx, 1, 2);
  return {T(t.r), T(t.g), T(t.b), T(t.a)};
}

TEST(BasicShaders, FreeUniformReadsTheBinding) {
  const Tint tint{0.25f, 0.5f, 0.75f, 1.0f};
  ShaderResources res;
  DescriptorBinding& b = res.sets[1][2];
  b.kind = DescriptorBinding::Kind::UniformBuffer;
  b.uniform = {reinterpret_cast<const std::byte*>(&tint), sizeof tint};
  const Vec4<float> c = tinted<float>(res);
  EXPECT_EQ(c.y, 0.5f);
  EXPECT_EQ(c.w, 1.0f);
  b.uniform.size = sizeof tint - 1;  // too small: zeros
  EXPECT_EQ(tinted<float>(res).y, 0.0f);
}

TEST(BasicShaders, VertexStageOnFloatAndDouble) {
  vertexStagePassesThrough<float>();
  vertexStagePassesThrough<double>();
}

TEST(BasicShaders, FragmentStageOnFloatDoubleAndQuads) {
  ShaderResources res;
  {
    FragmentContext<float> ctx(res, {0.5f, 0.5f, 0.0f, 1.0f}, true);
    const shaders::ColorVaryings<float> v{{0.1f, 0.2f, 0.3f, 0.4f}};
    EXPECT_EQ(shaders::ColorFS{}(v, ctx).y, 0.2f);
  }
  {
    FragmentContext<double> ctx(res, {0.5, 0.5, 0.0, 1.0}, true);
    const shaders::ColorVaryings<double> v{{0.1, 0.2, 0.3, 0.4}};
    EXPECT_EQ(shaders::ColorFS{}(v, ctx).w, 0.4);
  }
  {
    FragmentContext<Quad> ctx(res, {Quad(0.5f), Quad(0.5f), Quad(0.0f), Quad(1.0f)}, true);
    shaders::ColorVaryings<Quad> v;
    v.color = {Quad(1.0f), Quad(0.5f), Quad(0.25f), Quad(1.0f)};
    v.color.x[3] = 0.0f;
    const Vec4<Quad> c = shaders::ColorFS{}(v, ctx);
    EXPECT_EQ(c.x[0], 1.0f);
    EXPECT_EQ(c.x[3], 0.0f);
  }
  // Unbound textures sample as zeros instead of crashing.
  FragmentContext<float> ctx(res, {0.5f, 0.5f, 0.0f, 1.0f}, true);
  const Vec4<float> t = shaders::TextureFS{}(shaders::UvVaryings<float>{{0.5f, 0.5f}}, ctx);
  EXPECT_EQ(t.x, 0.0f);
  EXPECT_EQ(t.w, 0.0f);
}

TEST(BasicShaders, LaneMathAndDerivatives) {
  Quad a;
  for (int i = 0; i < 4; ++i) a[i] = float(i * i);  // TL 0, TR 1, BL 4, BR 9
  EXPECT_EQ(dFdx(a)[2], 1.0f);
  EXPECT_EQ(dFdy(a)[1], 4.0f);
  const Quad s = select(a > Quad(2.0f), a, Quad(-1.0f));
  EXPECT_EQ(s[0], -1.0f);
  EXPECT_EQ(s[3], 9.0f);
  EXPECT_EQ(max(Quad(std::nanf("")), Quad(1.0f))[0], 1.0f);  // GLSL max keeps the non-NaN operand
  const Vec3<double> n = normalize_or(Vec3<double>(0.0), Vec3<double>(0.0, 0.0, 1.0));
  EXPECT_EQ(n.z, 1.0);
  const Vec3<float> r = reflect(Vec3<float>(1.0f, -1.0f, 0.0f), Vec3<float>(0.0f, 1.0f, 0.0f));
  EXPECT_EQ(r.y, 1.0f);
  EXPECT_EQ(dFdx(3.0f), 0.0f);  // no neighbours on a scalar
}

}  // namespace
}  // namespace softvk
