// Uniform blocks and the lighting model shared by every lit shader
// (docs/shading.md §2, §5, §6). Blocks use std140 layout so the GLSL twins read
// the same bytes: every member is a vec4 or mat4 (16-byte aligned).
//
// Descriptor layout of the renderer's pipelines:
//   set 0 binding 0: FrameUniforms       bindings 1..8: shadow maps (compare samplers)
//   set 1 binding 0: ObjectUniforms      bindings 1..2: texture stages 0 and 1
#pragma once

#include "softvk/pipeline/mutation.hpp"
#include <array>
#include <cstdint>

#include "softvk/pipeline/shader.hpp"

namespace softvk::shaders {

inline constexpr uint32_t kMaxLights = 8;
inline constexpr uint32_t kFrameSet = 0, kObjectSet = 1;
inline constexpr uint32_t kShadowMapBinding = 1;  // + light index
inline constexpr uint32_t kTextureBinding = 1;    // + stage index

struct LightData {
  Vec4<float> position;        // xyz: world position
  Vec4<float> color;           // rgb: Ci
  Vec4<float> attenuation;     // a0, a1, a2; w: 1 when the light casts shadows
  Mat4<float> shadowViewProj;  // Plight·Vlight (when it casts shadows)
};

struct FrameUniforms {
  Mat4<float> viewProj;
  Vec4<float> eye;      // xyz
  Vec4<float> ambient;  // rgb: La
  Vec4<float> params;   // x: light count, y: 1 for 2x2 PCF
  std::array<LightData, kMaxLights> lights;
};

// Texture stage modes (shading.md §6).
enum class TextureMode : int { Off = 0, Replace = 1, Modulate = 2, Add = 3, Decal = 4 };

struct ObjectUniforms {
  Mat4<float> model;
  Mat4<float> normalMatrix;  // inverse-transpose of mat3(model), in the upper 3x3
  Vec4<float> emission;      // Le; w: the constant pair's point size (0: 1 pixel)
  Vec4<float> ambient;       // Ca
  Vec4<float> diffuse;       // Cd; w: material alpha
  Vec4<float> specular;      // Cs; w: shininess ns
  Vec4<float> params;        // x: use vertex colours, y: stage 0 mode, z: stage 1 mode, w: unlit (1: the first stage gives B = T)
};

static_assert(sizeof(LightData) == 112 && sizeof(FrameUniforms) == 64 + 3 * 16 + 8 * 112);
static_assert(sizeof(ObjectUniforms) == 2 * 64 + 5 * 16);

// Vertex attributes of scene meshes (locations).
inline constexpr uint32_t kPositionLocation = 0, kNormalLocation = 1, kColorLocation = 2, kUvLocation = 3;
// Flat shading: the triangle's three object-space corners (binding 1).
inline constexpr uint32_t kCorner0Location = 4, kCorner1Location = 5, kCorner2Location = 6;

// ------------------------------------------------------------- helpers --

template <class T> Vec3<T> rgb(const Vec4<float>& c) { return {T(c.x), T(c.y), T(c.z)}; }
template <class T> Vec3<T> toVec3(const Vec3<float>& v) { return {T(v.x), T(v.y), T(v.z)}; }

template <class T> Vec4<T> transformPoint(const Mat4<float>& m, const Vec3<T>& p) { return m * Vec4<T>(p, T(1)); }
template <class T> Vec3<T> transformNormal(const Mat4<float>& m, const Vec3<T>& n) { return (m * Vec4<T>(n, T(0))).xyz(); }

// Material colours after the per-vertex colour modulation (shading.md §2).
template <class T>
struct SurfaceColors {
  Vec3<T> emission, ambient, diffuse, specular;
  T alpha, shininess;
};

template <class T>
SurfaceColors<T> surfaceColors(const ObjectUniforms& o, const Vec4<T>& vertexColor) {
  SurfaceColors<T> s;
  s.emission = rgb<T>(o.emission);
  s.ambient = rgb<T>(o.ambient);
  s.diffuse = rgb<T>(o.diffuse);
  s.specular = rgb<T>(o.specular);
  s.alpha = T(o.diffuse.w);
  s.shininess = T(o.specular.w);
  if (o.params.x != 0.0f) {
    const Vec3<T> vc{vertexColor.x, vertexColor.y, vertexColor.z};
    s.ambient = s.ambient * vc;
    s.diffuse = s.diffuse * vc;
    s.alpha = s.alpha * vertexColor.w;
  }
  return s;
}

// One light's contribution before visibility: diffuse and specular parts.
template <class T>
struct LightTerm {
  Vec3<T> diffuse, specular;
};

// att·Ci∘(Cd·max(N·L,0)) and att·Ci∘(Cs·max(R·V,0)^ns). A light at the
// surface point (d = 0) shines along N; an attenuation denominator that is
// not positive gives no light; max(x,0)^ns is 0 for x ≤ 0 (also for ns = 0).
template <class T>
LightTerm<T> lightTerm(const LightData& light, const Vec3<T>& P, const Vec3<T>& N, const Vec3<T>& V,
                       const SurfaceColors<T>& s) {
  const Vec3<T> toLight = toVec3<T>(light.position.xyz()) - P;
  const T d = length(toLight);
  const Vec3<T> L = normalize_or(toLight, N);
  const T den = T(light.attenuation.x) + T(light.attenuation.y) * d + T(light.attenuation.z) * d * d;
  const T att = select(den > T(0), T(1) / select(den > T(0), den, T(1)), T(0));
  const T nl = dot(N, L);
  const T diff = max(nl, T(0));
  const Vec3<T> R = N * (T(2) * nl) - L;
  const T rv = dot(R, V);
  auto lit = rv > T(0);
  if (mutation::on(mutation::Mutant::SpecularGatedByNL)) lit = lit && nl > T(0);
  const T spec = powWhere(lit, rv, s.shininess);  // max(rv, 0)^ns where rv > 0, else 0
  const Vec3<T> c = rgb<T>(light.color) * att;
  return {c * s.diffuse * diff, c * s.specular * spec};
}

// Shadow visibility of light i at world position P (shading.md §5). `res`
// (here and below) is the ShaderResources, or a fragment stage's
// FragmentContext, which skips the lookups of a quad with nothing to write.
template <class T, class R>
T shadowVisibility(const R& res, const FrameUniforms& f, uint32_t i, const Vec3<T>& P) {
  const LightData& light = f.lights[i];
  if (light.attenuation.w == 0.0f) return T(1);
  const Vec4<T> q = transformPoint(light.shadowViewProj, P);
  const auto inFront = q.w > T(0);
  const T w = select(inFront, q.w, T(1));
  const Vec3<T> ndc{q.x / w, q.y / w, q.z / w};
  const T planted(mutation::on(mutation::Mutant::ShadowTexelOff) ? 1.0f / 1024.0f : 0.0f);
  const Vec2<T> uv{ndc.x * T(0.5) + T(0.5) + planted, ndc.y * T(0.5) + T(0.5)};
  const auto inside = inFront && uv.x >= T(0) && uv.x <= T(1) && uv.y >= T(0) && uv.y <= T(1);
  const T vis = res.textureCompare(kFrameSet, kShadowMapBinding + i, uv, ndc.z);
  return select(inside, vis, T(1));
}

// The lit colour as computed: base = Le + Ca∘La + Σ vis·att·Ci∘Cd·max(N·L,0),
// specular = Σ vis·att·Ci∘Cs·max(R·V,0)^ns (shading.md §2), unclamped.
template <class T>
struct LitColor {
  Vec3<T> base, specular;
};

template <class T, class R>
LitColor<T> litColor(const R& res, const FrameUniforms& f, const Vec3<T>& P, const Vec3<T>& N,
                     const SurfaceColors<T>& s, bool shadows) {
  const Vec3<T> V = normalize_or(toVec3<T>(f.eye.xyz()) - P, N);
  LitColor<T> c{s.emission + s.ambient * rgb<T>(f.ambient), Vec3<T>(T(0))};
  const auto count = static_cast<uint32_t>(f.params.x);
  for (uint32_t i = 0; i < count && i < kMaxLights; ++i) {
    const LightTerm<T> t = lightTerm(f.lights[i], P, N, V, s);
    const T vis = shadows ? shadowVisibility(res, f, i, P) : T(1);
    c.base += t.diffuse * vis;
    c.specular += t.specular * vis;
  }
  return c;
}

template <class T> Vec4<T> clampColor(const Vec3<T>& c, T alpha) {
  const Vec3<T> s = saturate(c);
  return {s.x, s.y, s.z, saturate(alpha)};
}

// The lit colour clamped where it is computed (shading.md §2): C =
// clamp(base + specular), and B = clamp(base), which the texture stages
// combine with; C − B is the highlight added after them.
template <class T>
struct ClampedLit {
  Vec3<T> color, base;  // C, B
};
template <class T> ClampedLit<T> clampLit(const Vec3<T>& base, const Vec3<T>& specular) {
  return {saturate(base + specular), saturate(base)};
}

// Texture stages combined with B (shading.md §6). Mesh coordinates have a
// bottom-left origin: sampled at (u, 1 - v). Every stage multiplies alpha by
// the texel's alpha (shading.md §4); decal also mixes by it. On an unlit
// object (params.w) the first stage gives B = T whatever its mode.
template <class T>
[[gnu::always_inline]] inline Vec2<T> textureCoordinates(const Vec2<T>& uv) { return {uv.x, T(1) - uv.y}; }
inline TextureMode textureStageMode(const ObjectUniforms& o, uint32_t stage) {
  return static_cast<TextureMode>(static_cast<int>(stage == 0 ? o.params.y : o.params.z));
}
inline bool anyTextureStage(const ObjectUniforms& o) { return o.params.y != 0.0f || o.params.z != 0.0f; }

template <class T, class R>
[[gnu::always_inline]] inline Vec4<T> applyTextures(const R& res, const ObjectUniforms& o, Vec3<T> base, T alpha, const Vec2<T>& uv) {
  const Vec2<T> st = textureCoordinates(uv);
  bool first = o.params.w != 0.0f;
  for (uint32_t stage = 0; stage < 2; ++stage) {
    TextureMode mode = textureStageMode(o, stage);
    if (mode == TextureMode::Off) continue;
    if (first) mode = TextureMode::Replace;
    first = false;
    const Vec4<T> t = res.texture(kObjectSet, kTextureBinding + stage, st);
    const Vec3<T> trgb{t.x, t.y, t.z};
    switch (mode) {
      case TextureMode::Replace: base = trgb; break;
      case TextureMode::Modulate: base = base * trgb; break;
      case TextureMode::Add: base = base + trgb; break;
      case TextureMode::Decal: base = base + (trgb - base) * t.w; break;
      default: break;
    }
    alpha = alpha * t.w;
  }
  return {base.x, base.y, base.z, alpha};
}

// The fragment's colour from C and B: clamp(stages(B) + (C − B)) with the
// texture stages on, C itself without them (shading.md §2, §6).
template <class T, class R>
[[gnu::always_inline]] inline Vec4<T> texturedLit(const R& res, const ObjectUniforms& o, const ClampedLit<T>& lit, T alpha,
                                                  const Vec2<T>& uv) {
  if (!anyTextureStage(o)) return clampColor(lit.color, alpha);
  const Vec4<T> b = applyTextures(res, o, lit.base, alpha, uv);
  return {saturate(b.x + (lit.color.x - lit.base.x)), saturate(b.y + (lit.color.y - lit.base.y)),
          saturate(b.z + (lit.color.z - lit.base.z)), saturate(b.w)};
}

// The first lookup applyTextures makes (its first stage that is not Off),
// for the stages' firstTexture: the same coordinates, bit for bit.
template <class T>
[[gnu::always_inline]] inline bool firstTextureLookup(const ShaderResources& res, const Vec2<T>& uv, TextureLookup<T>& l) {
  const ObjectUniforms& o = res.uniform<ObjectUniforms>(kObjectSet, 0);
  for (uint32_t stage = 0; stage < 2; ++stage) {
    if (textureStageMode(o, stage) == TextureMode::Off) continue;
    l.set = kObjectSet;
    l.binding = kTextureBinding + stage;
    l.uv = textureCoordinates(uv);
    l.bias = 0;
    return true;
  }
  return false;
}


}  // namespace softvk::shaders
