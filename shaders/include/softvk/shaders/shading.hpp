// The shading modes of docs/shading.md §3 as vertex/fragment functor pairs:
// unlit (constant and wireframe), flat, Gouraud, Phong, cel, and the shadow
// depth pass. Each follows shading.md's formulas exactly; the GLSL twins in
// shaders/glsl/ do the same arithmetic.
#pragma once

#include "softvk/pipeline/mutation.hpp"
#include <type_traits>

#include "softvk/shaders/basic.hpp"
#include "softvk/shaders/lighting.hpp"

namespace softvk::shaders {

// ----------------------------------------------------------- varyings --

// kTexCoords false: the same varyings without texture coordinates, for
// materials without texture stages (every stage Off), where the fragment
// stage would interpolate them for nothing. The image is the same.
template <class T, bool kTexCoords = true>
struct SurfaceVaryings {  // world position, world normal, vertex colour, texture coordinates
  Vec3<T> position, normal;
  Vec4<T> color;
  Vec2<T> uv;
};
template <class T>
struct SurfaceVaryings<T, false> {
  Vec3<T> position, normal;
  Vec4<T> color;
};

// Lit once per triangle at the provoking vertex: C and alpha, and B for the
// texture stages (shading.md §2).
template <class T, bool kTexCoords = true>
struct FlatVaryings {
  Vec4<T> color;
  Vec3<T> base;
  Vec2<T> uv;
  static constexpr std::array<Interpolation, 9> interpolation = {
      Interpolation::Flat, Interpolation::Flat, Interpolation::Flat, Interpolation::Flat,  Interpolation::Flat,
      Interpolation::Flat, Interpolation::Flat, Interpolation::Smooth, Interpolation::Smooth};
};
template <class T>
struct FlatVaryings<T, false> {
  Vec4<T> color;
  static constexpr std::array<Interpolation, 4> interpolation = {Interpolation::Flat, Interpolation::Flat, Interpolation::Flat,
                                                                 Interpolation::Flat};
};

// The vertex's texture coordinates into varyings that carry them.
template <class T, class V>
void passTexCoords(const VertexInput<T>& in, V& v) {
  if constexpr (requires { v.uv; }) {
    const Vec4<T> uv = in.attribute(kUvLocation);
    v.uv = {uv.x, uv.y};
  }
}

// The fragment's colour from C and B: the texture stages when the varyings
// carry texture coordinates; without them every stage is Off (the
// pipelines' contract) and the colour is C. The textured stages'
// firstTexture names its first lookup (firstTextureLookup).
template <class T, class R, class V>
Vec4<T> texturedColor(const R& res, const ObjectUniforms& o, const ClampedLit<T>& lit, T alpha, const V& v) {
  if constexpr (requires { v.uv; }) {
    return texturedLit(res, o, lit, alpha, v.uv);
  } else {
    return clampColor(lit.color, alpha);
  }
}

// Gouraud with shadowing lights: visibility is per fragment, so the vertex
// keeps, unclamped, the part no shadow affects and each shadowing light's
// terms apart (shading.md §3); the fragment weights, sums and clamps.
// Textured: diffuse and specular apart, as the stages need B.
template <class T, bool kTexCoords = true>
struct GouraudVaryings {
  Vec3<T> base;      // Le + Ca∘La + the diffuse terms of lights without shadows
  Vec3<T> specular;  // the specular terms of lights without shadows
  std::array<Vec3<T>, kMaxLights> diffuse;   // per shadowing light
  std::array<Vec3<T>, kMaxLights> specularDirect;
  Vec3<T> position;
  Vec2<T> uv;
  T alpha;
};
template <class T>
struct GouraudVaryings<T, false> {
  Vec3<T> base;  // Le + Ca∘La + both terms of lights without shadows
  std::array<Vec3<T>, kMaxLights> direct;  // per shadowing light: diffuse + specular
  Vec3<T> position;
  T alpha;
};

// The same when no light of the frame casts shadows: each vertex's C (and B,
// textured), clamped there and interpolated (shading.md §3).
template <class T, bool kTexCoords = true>
struct GouraudUnshadowedVaryings {
  Vec3<T> color;
  Vec3<T> base;
  Vec2<T> uv;
  T alpha;
};
template <class T>
struct GouraudUnshadowedVaryings<T, false> {
  Vec3<T> color;
  T alpha;
};

// C and B into varyings that carry them (B only with texture coordinates).
template <class T, class V>
void passLit(const ClampedLit<T>& lit, V& v) {
  v.color.x = lit.color.x;
  v.color.y = lit.color.y;
  v.color.z = lit.color.z;
  if constexpr (requires { v.base; }) v.base = lit.base;
}

template <class T>
Vec3<T> worldNormal(const ObjectUniforms& o, const Vec3<T>& n) {
  return normalize_or(transformNormal(o.normalMatrix, n), Vec3<T>(T(0), T(0), T(1)));
}

// ------------------------------------------------------------- vertex --

// Transforms to world and clip space and passes the surface attributes on.
template <bool kTexCoords>
struct SurfaceStage {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  template <class T> using Varyings = SurfaceVaryings<T, kTexCoords>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& res) const {
    const FrameUniforms& f = res.uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = res.uniform<ObjectUniforms>(kObjectSet, 0);
    const Vec4<T> world = transformPoint(o.model, in.attribute(kPositionLocation).xyz());
    VertexOutput<T, Varyings<T>> out;
    out.position = f.viewProj * world;
    out.varyings.position = world.xyz();
    out.varyings.normal = worldNormal(o, in.attribute(kNormalLocation).xyz());
    out.varyings.color = in.attribute(kColorLocation);
    passTexCoords(in, out.varyings);
    return out;
  }
};
using SurfaceVS = SurfaceStage<true>;
using SurfaceUntexturedVS = SurfaceStage<false>;

// Flat: lighting at the world centroid with the world face normal.
template <bool kTexCoords>
struct FlatStage {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  bool shadows = false;
  template <class T> using Varyings = FlatVaryings<T, kTexCoords>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& res) const {
    const FrameUniforms& f = res.uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = res.uniform<ObjectUniforms>(kObjectSet, 0);
    const Vec3<T> p0 = transformPoint(o.model, in.attribute(kCorner0Location).xyz()).xyz();
    const Vec3<T> p1 = transformPoint(o.model, in.attribute(kCorner1Location).xyz()).xyz();
    const Vec3<T> p2 = transformPoint(o.model, in.attribute(kCorner2Location).xyz()).xyz();
    const Vec3<T> c = (p0 + p1 + p2) * (T(1) / T(3));
    const Vec3<T> n = normalize_or(cross(p1 - p0, p2 - p0), Vec3<T>(T(0), T(0), T(1)));
    const SurfaceColors<T> s = surfaceColors(o, in.attribute(kColorLocation));
    const LitColor<T> lit = litColor(res, f, c, n, s, shadows);
    VertexOutput<T, Varyings<T>> out;
    out.position = f.viewProj * transformPoint(o.model, in.attribute(kPositionLocation).xyz());
    passLit(clampLit(lit.base, lit.specular), out.varyings);
    out.varyings.color.w = saturate(s.alpha);
    passTexCoords(in, out.varyings);
    return out;
  }
};
using FlatVS = FlatStage<true>;
using FlatUntexturedVS = FlatStage<false>;

// Constant: unlit, one colour per face (material diffuse, times the
// provoking vertex's colour, which carries the face colour when the mesh has
// one). Points are emission.w pixels wide (1 when it is 0).
template <bool kTexCoords>
struct ConstantStage {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  template <class T> using Varyings = FlatVaryings<T, kTexCoords>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& res) const {
    const FrameUniforms& f = res.uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = res.uniform<ObjectUniforms>(kObjectSet, 0);
    const SurfaceColors<T> s = surfaceColors(o, in.attribute(kColorLocation));
    VertexOutput<T, Varyings<T>> out;
    out.position = f.viewProj * transformPoint(o.model, in.attribute(kPositionLocation).xyz());
    passLit(clampLit(s.diffuse, Vec3<T>(T(0))), out.varyings);
    out.varyings.color.w = saturate(s.alpha);
    passTexCoords(in, out.varyings);
    out.pointSize = T(o.emission.w > 0.0f ? o.emission.w : 1.0f);
    return out;
  }
};
using ConstantVS = ConstantStage<true>;
using ConstantUntexturedVS = ConstantStage<false>;

// Gouraud: lighting per vertex; shadowing lights kept separate.
// kShadowing false: GouraudUnshadowedVaryings, for frames where no light
// casts shadows (a shadowing light's terms then go into base and specular);
// kTexCoords false: without texture coordinates (materials without stages).
template <bool kShadowing, bool kTexCoords>
struct GouraudVertexStage {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  template <class T>
  using Varyings = std::conditional_t<kShadowing, GouraudVaryings<T, kTexCoords>, GouraudUnshadowedVaryings<T, kTexCoords>>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& res) const {
    const FrameUniforms& f = res.uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = res.uniform<ObjectUniforms>(kObjectSet, 0);
    const Vec4<T> world = transformPoint(o.model, in.attribute(kPositionLocation).xyz());
    const Vec3<T> P = world.xyz();
    const Vec3<T> N = worldNormal(o, in.attribute(kNormalLocation).xyz());
    const SurfaceColors<T> s = surfaceColors(o, in.attribute(kColorLocation));
    const Vec3<T> V = normalize_or(toVec3<T>(f.eye.xyz()) - P, N);
    VertexOutput<T, Varyings<T>> out;
    Varyings<T>& v = out.varyings;
    Vec3<T> base = s.emission + s.ambient * rgb<T>(f.ambient), specular(T(0));
    if constexpr (kShadowing && kTexCoords) {
      v.diffuse.fill(Vec3<T>(T(0)));
      v.specularDirect.fill(Vec3<T>(T(0)));
    } else if constexpr (kShadowing) {
      v.direct.fill(Vec3<T>(T(0)));
    }
    const auto count = static_cast<uint32_t>(f.params.x);
    for (uint32_t i = 0; i < count && i < kMaxLights; ++i) {
      const LightTerm<T> t = lightTerm(f.lights[i], P, N, V, s);
      if constexpr (kShadowing) {
        if (f.lights[i].attenuation.w != 0.0f) {
          if constexpr (kTexCoords) {
            v.diffuse[i] = t.diffuse;
            v.specularDirect[i] = t.specular;
          } else {
            v.direct[i] = t.diffuse + t.specular;
          }
          continue;
        }
      }
      base += t.diffuse;
      specular += t.specular;
    }
    if constexpr (kShadowing && kTexCoords) {
      v.base = base;
      v.specular = specular;
    } else if constexpr (kShadowing) {
      v.base = base + specular;
    } else if (mutation::on(mutation::Mutant::GouraudClampLate)) {
      passLit(ClampedLit<T>{base + specular, base}, v);  // clamped by the fragment stage only
    } else {
      passLit(clampLit(base, specular), v);
    }
    out.position = f.viewProj * world;
    if constexpr (kShadowing) v.position = P;
    passTexCoords(in, v);
    v.alpha = s.alpha;
    return out;
  }
};

using GouraudVS = GouraudVertexStage<true, true>;
using GouraudUnshadowedVS = GouraudVertexStage<false, true>;
using GouraudUntexturedVS = GouraudVertexStage<true, false>;
using GouraudUnshadowedUntexturedVS = GouraudVertexStage<false, false>;

// Depth-only pass from a light (shadow maps).
struct ShadowVS {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  template <class T> using Varyings = NoVaryings<T>;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& res) const {
    const auto lightViewProj = res.pushConstants<Mat4<float>>();
    const ObjectUniforms& o = res.uniform<ObjectUniforms>(kObjectSet, 0);
    VertexOutput<T, Varyings<T>> out;
    out.position = lightViewProj * transformPoint(o.model, in.attribute(kPositionLocation).xyz());
    return out;
  }
};

// ----------------------------------------------------------- fragment --
//
// The fragment stages' operator()s are always_inline: the pipeline's
// fragment entry is [[gnu::flatten]], but GCC can still leave a large
// textured stage out of line, and its lanes then go through memory. A user
// functor with a large body can do the same.

// The unit normal for shading: the interpolated one, or (if it vanished) the
// face normal from the quad's position derivatives, facing the eye.
template <class T, bool kTexCoords>
Vec3<T> shadingNormal(const SurfaceVaryings<T, kTexCoords>& v, const FrameUniforms& f) {
  const Vec3<T> face0 = normalize_or(cross(Vec3<T>{dFdx(v.position.x), dFdx(v.position.y), dFdx(v.position.z)},
                                           Vec3<T>{dFdy(v.position.x), dFdy(v.position.y), dFdy(v.position.z)}),
                                     Vec3<T>(T(0), T(0), T(1)));
  const Vec3<T> toEye = toVec3<T>(f.eye.xyz()) - v.position;
  const Vec3<T> face = select(dot(face0, toEye) < T(0), -face0, face0);
  return normalize_or(v.normal, face);
}

// Unlit: material diffuse (times vertex colour), or the texture (B = T).
struct UnlitFS {
  template <class V>
    requires requires(const V& v) { v.uv; }
  bool firstTexture(const V& v, const ShaderResources& r, TextureLookup<QuadPair>& l) const { return firstTextureLookup(r, v.uv, l); }
  template <class T, bool kTexCoords>
  [[gnu::always_inline]] Vec4<T> operator()(const SurfaceVaryings<T, kTexCoords>& v, FragmentContext<T>& ctx) const {
    const ObjectUniforms& o = ctx.template uniform<ObjectUniforms>(kObjectSet, 0);
    const SurfaceColors<T> s = surfaceColors(o, v.color);
    return texturedColor(ctx, o, clampLit(s.diffuse, Vec3<T>(T(0))), s.alpha, v);
  }
};

struct FlatFS {
  template <class V>
    requires requires(const V& v) { v.uv; }
  bool firstTexture(const V& v, const ShaderResources& r, TextureLookup<QuadPair>& l) const { return firstTextureLookup(r, v.uv, l); }
  template <class T, bool kTexCoords>
  [[gnu::always_inline]] Vec4<T> operator()(const FlatVaryings<T, kTexCoords>& v, FragmentContext<T>& ctx) const {
    const ObjectUniforms& o = ctx.template uniform<ObjectUniforms>(kObjectSet, 0);
    ClampedLit<T> lit{{v.color.x, v.color.y, v.color.z}, {}};
    if constexpr (kTexCoords) lit.base = v.base;
    return texturedColor(ctx, o, lit, v.color.w, v);
  }
};

struct GouraudFS {
  bool shadows = false;
  template <class V>
    requires requires(const V& v) { v.uv; }
  bool firstTexture(const V& v, const ShaderResources& r, TextureLookup<QuadPair>& l) const { return firstTextureLookup(r, v.uv, l); }
  template <class T, bool kTexCoords>
  [[gnu::always_inline]] Vec4<T> operator()(const GouraudVaryings<T, kTexCoords>& v, FragmentContext<T>& ctx) const {
    const FrameUniforms& f = ctx.template uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = ctx.template uniform<ObjectUniforms>(kObjectSet, 0);
    Vec3<T> base = v.base;
    Vec3<T> specular(T(0));
    if constexpr (kTexCoords) specular = v.specular;
    const auto count = static_cast<uint32_t>(f.params.x);
    for (uint32_t i = 0; i < count && i < kMaxLights; ++i) {
      if (f.lights[i].attenuation.w == 0.0f) continue;
      const T vis = shadows ? shadowVisibility(ctx, f, i, v.position) : T(1);
      if constexpr (kTexCoords) {
        base += v.diffuse[i] * vis;
        specular += v.specularDirect[i] * vis;
      } else {
        base += v.direct[i] * vis;
      }
    }
    return texturedColor(ctx, o, clampLit(base, specular), v.alpha, v);
  }
  template <class T, bool kTexCoords>
  [[gnu::always_inline]] Vec4<T> operator()(const GouraudUnshadowedVaryings<T, kTexCoords>& v, FragmentContext<T>& ctx) const {
    const ObjectUniforms& o = ctx.template uniform<ObjectUniforms>(kObjectSet, 0);
    ClampedLit<T> lit{v.color, {}};
    if constexpr (kTexCoords) lit.base = v.base;
    return texturedColor(ctx, o, lit, v.alpha, v);
  }
};

struct PhongFS {
  bool shadows = false;
  template <class V>
    requires requires(const V& v) { v.uv; }
  bool firstTexture(const V& v, const ShaderResources& r, TextureLookup<QuadPair>& l) const { return firstTextureLookup(r, v.uv, l); }
  template <class T, bool kTexCoords>
  [[gnu::always_inline]] Vec4<T> operator()(const SurfaceVaryings<T, kTexCoords>& v, FragmentContext<T>& ctx) const {
    const FrameUniforms& f = ctx.template uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = ctx.template uniform<ObjectUniforms>(kObjectSet, 0);
    const SurfaceColors<T> s = surfaceColors(o, v.color);
    const LitColor<T> lit = litColor(ctx, f, v.position, shadingNormal(v, f), s, shadows);
    return texturedColor(ctx, o, clampLit(lit.base, lit.specular), s.alpha, v);
  }
};

// Cel (shading.md §3): two diffuse bands, a binary highlight, dark edges;
// texture stages combine with the banded diffuse part.
struct CelFS {
  bool shadows = false;
  template <class V>
    requires requires(const V& v) { v.uv; }
  bool firstTexture(const V& v, const ShaderResources& r, TextureLookup<QuadPair>& l) const { return firstTextureLookup(r, v.uv, l); }
  template <class T, bool kTexCoords>
  [[gnu::always_inline]] Vec4<T> operator()(const SurfaceVaryings<T, kTexCoords>& v, FragmentContext<T>& ctx) const {
    const FrameUniforms& f = ctx.template uniform<FrameUniforms>(kFrameSet, 0);
    const ObjectUniforms& o = ctx.template uniform<ObjectUniforms>(kObjectSet, 0);
    const SurfaceColors<T> s = surfaceColors(o, v.color);
    const Vec3<T> N = shadingNormal(v, f);
    const Vec3<T> V = normalize_or(toVec3<T>(f.eye.xyz()) - v.position, N);
    Vec3<T> base(T(0)), specular(T(0));
    const auto count = static_cast<uint32_t>(f.params.x);
    for (uint32_t i = 0; i < count && i < kMaxLights; ++i) {
      const LightData& light = f.lights[i];
      const Vec3<T> L = normalize_or(toVec3<T>(light.position.xyz()) - v.position, N);
      const T dif = max(dot(N, L), T(0));
      const T difBand = select(dif < T(0.5), T(0.3f), T(0.7f));
      const Vec3<T> R = N * (T(2) * dot(N, L)) - L;
      const T rv = dot(R, V);
      const T spec = powWhere(!(dif <= T(0) || rv <= T(0)), max(rv, T(0)), s.shininess);
      const T specBand = select(spec < T(0.7f), T(0), T(1));
      const T vis = shadows ? shadowVisibility(ctx, f, i, v.position) : T(1);
      base += rgb<T>(light.color) * s.diffuse * difBand * vis;
      specular += rgb<T>(light.color) * s.specular * specBand * vis;
    }
    const T edgeThreshold(mutation::on(mutation::Mutant::CelEdgeThreshold) ? 0.25f : 0.3f);
    const T edge = select(max(dot(V, N), T(0)) < edgeThreshold, T(0), T(1));
    return texturedColor(ctx, o, clampLit(base * edge, specular * edge), s.alpha, v);
  }
};

// Depth pass: no colour attachment; the value is ignored.
struct ShadowFS {
  template <class T>
  Vec4<T> operator()(const NoVaryings<T>&, FragmentContext<T>&) const { return {}; }
};

}  // namespace softvk::shaders
