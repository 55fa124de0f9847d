// The shader interface: what a vertex or fragment stage functor receives and
// returns, and the concepts that check a functor at pipeline creation.
//
// A vertex stage is a type with
//   template <class T> using Varyings = S<T>;          // plain struct of T
//   template <class T> VertexOutput<T, Varyings<T>>
//       operator()(const VertexInput<T>&, const ShaderResources&) const;
// A fragment stage is a type with
//   template <class T> Vec4<T> operator()(const Varyings<T>&, FragmentContext<T>&) const;
// and optionally `static constexpr bool kMayDiscard = true` when it calls
// ctx.discard() (the pipeline then tests depth after shading, not before),
// and optionally
//   bool firstTexture(const Varyings<QuadPair>&, const ShaderResources&,
//                     TextureLookup<QuadPair>&) const;
// naming, from the varyings and resources alone, a ctx.texture lookup the
// stage will make: the rasterizer then samples it for several pairs at once
// before shading them (texture prefetch, which hides each lookup's latency
// behind the others'). A named lookup is only a hint: ctx.texture returns
// the prefetched value for the same set, binding, coordinates and bias, bit
// for bit, and samples anything else itself, so a wrong hint costs time,
// never a different image.
//
// Varyings are structs whose members are all T (or Vec2/3/4<T>). Each float
// is interpolated "smooth" (perspective-correct) unless the struct declares
//   static constexpr std::array<Interpolation, N> interpolation = {...};
// with one entry per float. The fragment stage runs on QuadPair (two 2x2
// quads, lanes TL, TR, BL, BR of each) in the rasterizer, on Quad, on float
// in unit tests and on double in the accuracy reference; lanes never see
// each other except through dFdx/dFdy, which stay within a quad.
#pragma once

#include <array>
#include <concepts>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <type_traits>

#include "softvk/pipeline/math.hpp"
#include "softvk/pipeline/sampler.hpp"
#include "softvk/pipeline/state.hpp"

namespace softvk {

enum class Interpolation : uint8_t { Smooth, NoPerspective, Flat };

// ------------------------------------------------------------ resources ---

struct UniformBinding {
  const std::byte* data = nullptr;
  size_t size = 0;
};
struct SampledImageBinding {
  const TextureView* view = nullptr;
  const SamplerState* sampler = nullptr;
  SamplePlan plan;  // planSampling(*view, *sampler), or not ready
};
struct DescriptorBinding {
  enum class Kind : uint8_t { Empty, UniformBuffer, CombinedImageSampler } kind = Kind::Empty;
  UniformBinding uniform;
  SampledImageBinding image;
};

// A ctx.texture lookup as a fragment stage names it ahead (firstTexture):
// the combined image sampler at (set, binding), the coordinates, the bias.
template <class T>
struct TextureLookup {
  uint32_t set = 0, binding = 0;
  Vec2<T> uv;
  Element<T> bias = 0;
};

// Lookups of one combined image sampler with one bias, sampled ahead for a
// batch of pairs (the rasterizer's texture prefetch): pair k's coordinates
// (s[k], t[k]) and its value.
struct PrefetchedTextures {
  uint32_t set = 0, binding = 0;
  float bias = 0.0f;
  QuadPair s[kMaxPairsPerBatch], t[kMaxPairsPerBatch];
  Vec4<QuadPair> value[kMaxPairsPerBatch];
  // Whether ctx.texture(set, binding, uv, bias) is pair k's lookup (the same bits).
  bool matches(uint32_t k, uint32_t set_, uint32_t binding_, const Vec2<QuadPair>& uv, float bias_) const {
    return set_ == set && binding_ == binding && std::memcmp(&bias_, &bias, sizeof(float)) == 0 &&
           std::memcmp(&uv.x, &s[k], sizeof(QuadPair)) == 0 && std::memcmp(&uv.y, &t[k], sizeof(QuadPair)) == 0;
  }
};

// The descriptor sets and push constants bound for a draw, resolved to
// memory. Reads outside what is bound return zeros (robust access).
class ShaderResources {
 public:
  std::array<std::array<DescriptorBinding, kMaxBindingsPerSet>, kMaxDescriptorSets> sets{};
  std::array<std::byte, kMaxPushConstantBytes> pushConstantData{};

  // The uniform buffer at (set, binding) viewed as U, or zeros if the binding
  // is not a uniform buffer or its range is smaller than U.
  template <class U>
  const U& uniform(uint32_t set, uint32_t binding) const {
    static_assert(std::is_trivially_copyable_v<U> && alignof(U) <= 16);
    const DescriptorBinding* b = find(set, binding);
    if (b == nullptr || b->kind != DescriptorBinding::Kind::UniformBuffer || b->uniform.size < sizeof(U) ||
        reinterpret_cast<uintptr_t>(b->uniform.data) % alignof(U) != 0) {
      return zeros<U>();
    }
    return *reinterpret_cast<const U*>(b->uniform.data);
  }
  template <class P>
  P pushConstants() const {
    static_assert(std::is_trivially_copyable_v<P> && sizeof(P) <= kMaxPushConstantBytes);
    P p;
    std::memcpy(&p, pushConstantData.data(), sizeof(P));
    return p;
  }
  // Sample the combined image sampler at (set, binding); unbound gives zeros.
  template <class T>
  Vec4<T> texture(uint32_t set, uint32_t binding, const Vec2<T>& uv, Element<T> lodBias = 0) const {
    const DescriptorBinding* b = find(set, binding);
    if (b == nullptr || b->kind != DescriptorBinding::Kind::CombinedImageSampler) return {};
    if constexpr (std::is_same_v<T, QuadPair>) {
      return samplePairImplicit(*b->image.view, *b->image.sampler, b->image.plan, uv.x, uv.y, lodBias);
    } else {
      return sampleTexture(*b->image.view, *b->image.sampler, uv, lodBias);
    }
  }
  // texture() on `count` pairs' coordinates (at most kMaxPairsPerBatch) at
  // once: out[k] is texture(set, binding, {s[k], t[k]}, bias). kWide: the
  // caller runs only on a CPU with x86-64-v4 (samplePairsImplicitAvx512).
  template <bool kWide = false>
  void texturePairs(uint32_t set, uint32_t binding, const QuadPair* s, const QuadPair* t, float bias, uint32_t count,
                    Vec4<QuadPair>* out) const {
    const DescriptorBinding* b = find(set, binding);
    if (b == nullptr || b->kind != DescriptorBinding::Kind::CombinedImageSampler) {
      for (uint32_t k = 0; k < count; ++k) out[k] = {};
      return;
    }
#if SOFTVK_SAMPLER_AVX512
    if constexpr (kWide) {
      samplePairsImplicitAvx512(*b->image.view, *b->image.sampler, b->image.plan, s, t, bias, count, out);
      return;
    }
#endif
    samplePairsImplicit(*b->image.view, *b->image.sampler, b->image.plan, s, t, bias, count, out);
  }
  // Depth-compare lookup (shadow maps): 1 where dref passes the compare op.
  template <class T>
  T textureCompare(uint32_t set, uint32_t binding, const Vec2<T>& uv, const T& dref) const {
    const DescriptorBinding* b = find(set, binding);
    if (b == nullptr || b->kind != DescriptorBinding::Kind::CombinedImageSampler) return T(1);
    if constexpr (std::is_same_v<T, Quad>) {
      return sampleCompareQuad(*b->image.view, *b->image.sampler, uv.x, uv.y, dref);
    } else if constexpr (std::is_same_v<T, QuadPair>) {
      return sampleComparePair(*b->image.view, *b->image.sampler, uv.x, uv.y, dref);
    } else if constexpr (is_lanes_v<T>) {
      T r;
      for (int i = 0; i < T::kWidth; ++i) {
        r[i] = sampleCompareLod(*b->image.view, *b->image.sampler, float(uv.x[i]), float(uv.y[i]), float(dref[i]), 0.0f);
      }
      return r;
    } else {
      return T(sampleCompareLod(*b->image.view, *b->image.sampler, float(uv.x), float(uv.y), float(dref), 0.0f));
    }
  }

 private:
  const DescriptorBinding* find(uint32_t set, uint32_t binding) const {
    if (set >= kMaxDescriptorSets || binding >= kMaxBindingsPerSet) return nullptr;
    return &sets[set][binding];
  }
  template <class U> static const U& zeros() {
    alignas(16) static const std::array<std::byte, sizeof(U)> storage{};
    return *reinterpret_cast<const U*>(storage.data());
  }
};

// ---------------------------------------------------------- vertex stage ---

inline constexpr uint32_t kMaxAttributeLocations = kMaxVertexAttributes;

template <class T>
struct VertexInput {
  std::array<Vec4<float>, kMaxAttributeLocations> attributes{};  // by location; unbound: (0,0,0,1)
  uint32_t vertexIndex = 0;    // gl_VertexIndex (includes vertexOffset / firstVertex)
  uint32_t instanceIndex = 0;  // gl_InstanceIndex (includes firstInstance)

  Vec4<T> attribute(uint32_t location) const {
    return location < kMaxAttributeLocations ? Vec4<T>(attributes[location]) : Vec4<T>(T(0), T(0), T(0), T(1));
  }
};

// Four vertices at once, one per lane, for vertex stages that declare
// `static constexpr bool kQuadVertices = true` (they are then also run on
// Quad; the results are the same as one by one, lane for lane). Such a stage
// reads only attributes: the vertex and instance indices differ per lane and
// are not offered.
template <>
struct VertexInput<Quad> {
  std::array<const VertexInput<float>*, 4> vertices{};

  Vec4<Quad> attribute(uint32_t location) const {
    Vec4<Quad> r;
    for (int l = 0; l < 4; ++l) {
      const Vec4<float> a = vertices[static_cast<size_t>(l)]->attribute(location);
      r.x[l] = a.x;
      r.y[l] = a.y;
      r.z[l] = a.z;
      r.w[l] = a.w;
    }
    return r;
  }
};

template <class VS> constexpr bool vertexStageOnQuads() {
  if constexpr (requires { VS::kQuadVertices; }) return VS::kQuadVertices;
  else return false;
}

template <class T, class V>
struct VertexOutput {
  Vec4<T> position{};  // clip space
  V varyings{};
  T pointSize = T(1);
};

// ---------------------------------------------------------- fragment stage --

template <class T>
class FragmentContext {
 public:
  // liveQuads (QuadPair only): bit h set when quad h of the pair has
  // fragments to write; the texture lookups of the other quad are skipped
  // (they read as zero), since nothing of it is kept.
  FragmentContext(const ShaderResources& r, const Vec4<T>& fragCoord, bool frontFacing, uint32_t liveQuads = 0x3)
      : resources_(&r), fragCoord_(fragCoord), frontFacing_(frontFacing), liveQuads_(liveQuads) {}

  const ShaderResources& resources() const { return *resources_; }
  // gl_FragCoord: pixel centre (x+0.5, y+0.5), window depth z, and 1/w_clip.
  const Vec4<T>& fragCoord() const { return fragCoord_; }
  bool frontFacing() const { return frontFacing_; }

  // Discard the fragments where `where` holds (scalars: a bool).
  void discard(const Mask<T>& where) {
    if constexpr (is_lanes_v<T>) discarded_ = discarded_ || where;
    else discarded_ = discarded_ || where;
  }
  const Mask<T>& discarded() const { return discarded_; }

  // Outputs to colour attachments 1..7 (attachment 0 is the return value).
  // Unwritten ones read as zero. The storage is left uninitialized (a quad's
  // context is made per quad; zeroing eight Vec4<Quad> each time showed in
  // profiles), so extraOutput copies out only what output() wrote.
  void output(uint32_t attachment, const Vec4<T>& color) {
    if (attachment > 0 && attachment < kMaxColorAttachments) {
      std::memcpy(extra_ + attachment * sizeof(Vec4<T>), &color, sizeof(Vec4<T>));
      written_ |= 1u << attachment;
    }
  }
  Vec4<T> extraOutput(uint32_t attachment) const {
    Vec4<T> r{};
    if (attachment < kMaxColorAttachments && (written_ & (1u << attachment))) {
      std::memcpy(&r, extra_ + attachment * sizeof(Vec4<T>), sizeof(Vec4<T>));
    }
    return r;
  }
  uint32_t extraWritten() const { return written_; }

  template <class U> const U& uniform(uint32_t set, uint32_t binding) const { return resources_->uniform<U>(set, binding); }
  template <class P> P pushConstants() const { return resources_->pushConstants<P>(); }
  // The lookups the rasterizer sampled ahead, this pair's at `index`
  // (QuadPair only, both quads live), or null.
  void usePrefetched(const PrefetchedTextures* p, uint32_t index) {
    prefetched_ = p;
    prefetchIndex_ = index;
  }
  // Whether this pair came with lookups sampled ahead (tests and diagnostics).
  bool prefetched() const { return prefetched_ != nullptr; }
  Vec4<T> texture(uint32_t set, uint32_t binding, const Vec2<T>& uv, Element<T> bias = 0) const {
    if constexpr (std::is_same_v<T, QuadPair>) {
      if (prefetched_ != nullptr && prefetched_->matches(prefetchIndex_, set, binding, uv, bias)) {
        // Channel by channel: copied whole, the value went through a
        // 64-byte copy on the stack and came back in 32-byte halves.
        const Vec4<QuadPair>& v = prefetched_->value[prefetchIndex_];
        return {v.x, v.y, v.z, v.w};
      }
      if (liveQuads_ == 0x3) return resources_->texture(set, binding, uv, bias);  // both quads at once
      Vec4<Quad> q[2]{};
      for (int h = 0; h < 2; ++h) {
        if (liveQuads_ & (1u << h)) q[h] = resources_->texture(set, binding, quadOf(uv, h), bias);
      }
      return pairOf(q[0], q[1]);
    } else {
      return resources_->texture(set, binding, uv, bias);
    }
  }
  T textureCompare(uint32_t set, uint32_t binding, const Vec2<T>& uv, const T& dref) const {
    if constexpr (std::is_same_v<T, QuadPair>) {
      if (liveQuads_ == 0x3) return resources_->textureCompare(set, binding, uv, dref);  // both quads at once
      Quad q[2]{};
      for (int h = 0; h < 2; ++h) {
        if (liveQuads_ & (1u << h)) {
          q[h] = resources_->textureCompare(set, binding, quadOf(uv, h), quadOf(dref, h));
        }
      }
      return pairOf(q[0], q[1]);
    } else {
      return resources_->textureCompare(set, binding, uv, dref);
    }
  }

 private:
  const ShaderResources* resources_;
  Vec4<T> fragCoord_;
  bool frontFacing_;
  uint32_t liveQuads_;
  const PrefetchedTextures* prefetched_ = nullptr;
  uint32_t prefetchIndex_ = 0;
  Mask<T> discarded_{};
  static_assert(std::is_trivially_copyable_v<Vec4<T>>);
  alignas(Vec4<T>) unsigned char extra_[sizeof(Vec4<T>) * kMaxColorAttachments];
  uint32_t written_ = 0;
};

// --------------------------------------------------------------- concepts ---

namespace detail {
template <class V> constexpr uint32_t floatCount() {
  if constexpr (std::is_empty_v<V>) return 0;
  else return static_cast<uint32_t>(sizeof(V) / sizeof(float));
}
template <class V> concept HasInterpolation = requires { V::interpolation; };
// A number type of 20 bytes used only to measure a varyings template: a
// member that is not built from T keeps its size when T is this, so the
// struct is no longer N values of T (padding can hide such a member for
// float, double, Quad and QuadPair, whose sizes are powers of two).
struct VaryingsProbe {
  float bytes[5];
  constexpr VaryingsProbe() : bytes{} {}
  constexpr VaryingsProbe(float) : bytes{} {}
};
}  // namespace detail

// Every member of V<T> is made of T (T, Vec3<T>, arrays of them, ...): an
// int, a bool or a float that stays float whatever T is would not be
// interpolated or moved as one value per lane.
template <template <class> class V>
concept VaryingsHoldOnlyT =
    std::is_empty_v<V<float>> ||
    (sizeof(V<float>) % sizeof(float) == 0 && sizeof(V<double>) == detail::floatCount<V<float>>() * sizeof(double) &&
     sizeof(V<Quad>) == detail::floatCount<V<float>>() * sizeof(Quad) &&
     sizeof(V<QuadPair>) == detail::floatCount<V<float>>() * sizeof(QuadPair) &&
     sizeof(V<detail::VaryingsProbe>) == detail::floatCount<V<float>>() * sizeof(detail::VaryingsProbe));

// A varyings template: a plain struct of T whose layout is N values of T for
// every number type (so the pipeline can move it as an array), at most
// kMaxVaryingFloats of them.
template <template <class> class V>
concept VaryingsTemplate = std::is_trivially_copyable_v<V<float>> && std::is_standard_layout_v<V<float>> &&
                           VaryingsHoldOnlyT<V> && detail::floatCount<V<float>>() <= kMaxVaryingFloats;

template <class VS>
concept VertexShader = requires { typename VS::template Varyings<float>; } &&
    requires(const VS& vs, const VertexInput<float>& in, const ShaderResources& r) {
      { vs(in, r) } -> std::same_as<VertexOutput<float, typename VS::template Varyings<float>>>;
    };

template <class FS, class VS>
concept FragmentShaderFor = VertexShader<VS> &&
    requires(const FS& fs, const typename VS::template Varyings<Quad>& v, FragmentContext<Quad>& ctx,
             const typename VS::template Varyings<QuadPair>& v2, FragmentContext<QuadPair>& ctx2) {
      { fs(v, ctx) } -> std::same_as<Vec4<Quad>>;
      { fs(v2, ctx2) } -> std::same_as<Vec4<QuadPair>>;
    };

// Whether FS names a lookup ahead (firstTexture) for varyings V.
template <class FS, class V> constexpr bool fragmentNamesTexture() {
  return requires(const FS& fs, const V& v, const ShaderResources& r, TextureLookup<QuadPair>& l) {
    { fs.firstTexture(v, r, l) } -> std::same_as<bool>;
  };
}

template <class FS> constexpr bool fragmentMayDiscard() {
  if constexpr (requires { FS::kMayDiscard; }) return FS::kMayDiscard;
  else return false;
}

// The interpolation of each varying float of V.
// ctx.uniform<U>(set, binding) and ctx.pushConstants<P>() as free functions,
// for stages that are templates themselves (where the member form needs
// `ctx.template uniform<U>`); ctx is a FragmentContext or ShaderResources.
template <class U, class Context>
const U& uniform(const Context& ctx, uint32_t set, uint32_t binding) {
  return ctx.template uniform<U>(set, binding);
}
template <class P, class Context>
P pushConstants(const Context& ctx) {
  return ctx.template pushConstants<P>();
}

template <class V>
constexpr std::array<Interpolation, kMaxVaryingFloats> interpolationOf() {
  std::array<Interpolation, kMaxVaryingFloats> r{};
  if constexpr (detail::HasInterpolation<V>) {
    static_assert(V::interpolation.size() == detail::floatCount<V>(), "one Interpolation entry per varying float");
    for (size_t i = 0; i < V::interpolation.size(); ++i) r[i] = V::interpolation[i];
  }
  return r;
}

}  // namespace softvk
