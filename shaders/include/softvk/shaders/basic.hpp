// Basic functor shaders: positions already in clip space, with a colour or
// texture coordinates. They are the smallest complete stages and what the
// driver-core examples and tests draw with. (The lit shading models of
// shading.md live beside them in this folder.)
//
// Vertex input: location 0 = clip-space position (vec4, or vec2/vec3 with the
// missing components filled (0,0,0,1)), location 1 = colour (vec4) or
// texture coordinates (vec2).
#pragma once

#include <array>

#include "softvk/pipeline/shader.hpp"

namespace softvk::shaders {

template <class T>
struct ColorVaryings {
  Vec4<T> color;
};

template <class T>
struct FlatColorVaryings {
  Vec4<T> color;
  static constexpr std::array<Interpolation, 4> interpolation = {Interpolation::Flat, Interpolation::Flat,
                                                                 Interpolation::Flat, Interpolation::Flat};
};

template <class T>
struct NoPerspectiveColorVaryings {
  Vec4<T> color;
  static constexpr std::array<Interpolation, 4> interpolation = {
      Interpolation::NoPerspective, Interpolation::NoPerspective, Interpolation::NoPerspective,
      Interpolation::NoPerspective};
};

// No varyings at all (depth-only passes): nothing to set up or interpolate.
template <class T>
struct NoVaryings {};

template <class T>
struct UvVaryings {
  Vec2<T> uv;
};

// Position and colour straight through. `V` picks the interpolation.
template <template <class> class V = ColorVaryings>
struct ClipSpaceColorVS {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  template <class T> using Varyings = V<T>;
  template <class T>
  VertexOutput<T, V<T>> operator()(const VertexInput<T>& in, const ShaderResources&) const {
    VertexOutput<T, V<T>> out;
    out.position = in.attribute(0);
    out.varyings.color = in.attribute(1);
    return out;
  }
};

struct ColorFS {
  template <class T, class V>
  Vec4<T> operator()(const V& v, FragmentContext<T>&) const { return v.color; }
};

// Position and texture coordinates; the fragment stage samples set 0, binding 0.
struct ClipSpaceUvVS {
  static constexpr bool kQuadVertices = true;  // also runs four vertices at once
  template <class T> using Varyings = UvVaryings<T>;
  template <class T>
  VertexOutput<T, UvVaryings<T>> operator()(const VertexInput<T>& in, const ShaderResources&) const {
    VertexOutput<T, UvVaryings<T>> out;
    out.position = in.attribute(0);
    const Vec4<T> uv = in.attribute(1);
    out.varyings.uv = {uv.x, uv.y};
    return out;
  }
};

struct TextureFS {
  template <class T>
  Vec4<T> operator()(const UvVaryings<T>& v, FragmentContext<T>& ctx) const { return ctx.texture(0, 0, v.uv); }
  // Its lookup, for the rasterizer's texture prefetch.
  bool firstTexture(const UvVaryings<QuadPair>& v, const ShaderResources&, TextureLookup<QuadPair>& l) const {
    l.set = 0;
    l.binding = 0;
    l.uv = v.uv;
    l.bias = 0;
    return true;
  }
};

}  // namespace softvk::shaders
