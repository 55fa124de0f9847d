// Texture sampling with Vulkan's semantics ("Texel Filtering",
// "Texel Coordinate Systems", "Wrapping Operation", "Level-of-Detail
// Operation"): NEAREST/LINEAR filters, NEAREST/LINEAR mipmap modes, the four
// core address modes, border colours, LOD bias and clamps, depth compare.
//
// Coordinates are normalized (s, t) with the origin at the top-left texel
// corner. The implicit LOD is computed from a 2x2 quad's derivatives, one
// LOD per quad (top-left-based differences, as lavapipe does), with the exact
// λ = log2(ρmax), ρ = the length of the scaled derivative vector.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/math.hpp"
#include "softvk/pipeline/state.hpp"

namespace softvk {

// A level's sizes and masks as eight lanes, for the vectorized path with a
// decoded copy: loaded whole where the path would otherwise broadcast each
// from a scalar on every call (a broadcast from a general register takes a
// slot on the shuffle ports, which the bilinear filter already fills).
struct LevelLanes {
  alignas(32) float width[8];
  alignas(32) float height[8];
  alignas(32) int32_t maskU[8];       // width - 1 (REPEAT on power-of-two sizes)
  alignas(32) int32_t maskV[8];       // height - 1
  alignas(32) int32_t pitch[8];       // floats per row of the decoded copy
  alignas(32) int32_t lastColumn[8];  // float offset of the last column, 4·(width - 1)
};

struct TextureLevel {
  const std::byte* data = nullptr;  // layer 0 of this level
  uint32_t width = 0, height = 0;
  size_t rowPitch = 0;              // bytes
  size_t layerPitch = 0;            // bytes between array layers
  const float* decoded = nullptr;   // the level's DecodedTexels (layer 0), or null
  const LevelLanes* lanes = nullptr;  // the same level's LevelLanes, set with `decoded` by DecodedTexels, or null
};

// What an image view plus its image give the sampler.
struct TextureView {
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t levelCount = 0;  // levels visible through the view, starting at its base
  uint32_t layerCount = 0;
  std::array<TextureLevel, kMaxMipLevels> levels{};
  bool depth = false;       // a depth aspect view (values from loadDepth)
};

struct SamplerState;

// A float copy of a colour view's texels: layer 0 of each level, four
// floats per texel (the values fetchTexel decodes, whatever the format),
// rows packed, so texel (i, j) of a level is at float 4·(j·width + i). With
// it the vectorized path loads each texel's four channels at once, for
// every sampleable colour format, instead of gathering 8-bit texels and
// then their sRGB channels from the decode table; the samples are the same
// bit for bit. The owner keeps the copy coherent: decode again whenever
// the texels change.
class DecodedTexels {
 public:
  static constexpr size_t kMaxTexels = size_t{1} << 22;  // 64 MiB of floats
  // Whether `view` can have a copy: a sampleable colour format (not an
  // integer one), levels at most 2^20 texels wide and high, at most
  // kMaxTexels in all.
  static bool applies(const TextureView& view);
  // Whether the vectorized path would read a copy through `sampler`: every
  // colour sampler (NEAREST or LINEAR, any core address mode); not a depth
  // compare one.
  static bool servesSampler(const SamplerState& sampler);
  // Decodes `view`'s texels into this copy and points its levels at it
  // (decoded and lanes); clears the pointers of a view it does not apply to.
  void decode(TextureView& view);

 private:
  std::vector<float> texels_;
  std::vector<LevelLanes> lanes_;
};

struct SamplerState {
  VkFilter magFilter = VK_FILTER_NEAREST;
  VkFilter minFilter = VK_FILTER_NEAREST;
  VkSamplerMipmapMode mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  VkSamplerAddressMode addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  VkSamplerAddressMode addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  float mipLodBias = 0.0f;
  float minLod = 0.0f;
  float maxLod = VK_LOD_CLAMP_NONE;
  bool compareEnable = false;
  VkCompareOp compareOp = VK_COMPARE_OP_NEVER;
  VkBorderColor borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
  LodPrecision lodPrecision = LodPrecision::Exact;
};

// The level choice for one λ ("Level-of-Detail Operation"): the filter, the
// level `hi` and, for a LINEAR mipmap mode, the level `lo` mixed in with
// weight `delta`.
struct LevelChoice {
  VkFilter filter = VK_FILTER_NEAREST;
  uint32_t hi = 0, lo = 0;
  float delta = 0.0f;
};

// What the pair path decides once for a view and a sampler, not for every
// pair: a driver's sampler specialization, made when a draw binds the two
// (the ICD plans every combined image sampler of a draw). A default plan is
// not ready, and a call given one plans for itself; either way the samples
// are the same bit for bit.
struct SamplePlan {
  bool ready = false;
  bool empty = true;          // no level or no layer: every sample is zero
  bool noRaise = false;       // the sampler's clamped bias is at most 0
  uint16_t fastLevels = 0;    // bit l: the vectorized path serves level l
  uint16_t repeatLevels = 0;  // bit l: REPEAT on both axes, level l's sizes powers of two
  LevelChoice atZero;         // the choice at λ = 0 (a magnified quad, without a shader bias)
};
static_assert(kMaxMipLevels <= 16, "SamplePlan's level masks");
SamplePlan planSampling(const TextureView& view, const SamplerState& sampler);

// Sample at an explicit LOD λ (before sampler bias and clamps are applied).
Vec4<float> sampleLod(const TextureView& view, const SamplerState& sampler, float s, float t, float layer, float lambda);
// Depth-compare sample: the filtered result of (dref op texel) ? 1 : 0.
float sampleCompareLod(const TextureView& view, const SamplerState& sampler, float s, float t, float dref, float lambda);
// sampleCompareLod on the four lanes of a quad with λ = 0 (shadow maps):
// each lane's value is the one sampleCompareLod gives.
Quad sampleCompareQuad(const TextureView& view, const SamplerState& sampler, const Quad& s, const Quad& t, const Quad& dref);
// The same on both quads of a pair at once (each lane as sampleCompareLod).
QuadPair sampleComparePair(const TextureView& view, const SamplerState& sampler, const QuadPair& s, const QuadPair& t, const QuadPair& dref);
// sampleLod on the four lanes of a quad (layer 0) with one λ: the level
// choice is made once; each lane's value is the one sampleLod gives.
Vec4<Quad> sampleQuadLod(const TextureView& view, const SamplerState& sampler, const Quad& s, const Quad& t, float lambda);
// sampleQuadLod on both quads of a pair, quad h with λ_h: each lane's value
// is the one sampleQuadLod gives.
Vec4<QuadPair> samplePairLod(const TextureView& view, const SamplerState& sampler, const QuadPair& s, const QuadPair& t, float lambda0,
                             float lambda1);
// samplePairLod with each quad's implicit λ (quadLod, in the sampler's
// precision) plus `bias`: the LOD computed next to the sampling, so that the
// fragment code calling it makes one call per pair.
Vec4<QuadPair> samplePairImplicit(const TextureView& view, const SamplerState& sampler, const QuadPair& s, const QuadPair& t, float bias);
// The same with the plan of (view, sampler) made beforehand (planSampling).
Vec4<QuadPair> samplePairImplicit(const TextureView& view, const SamplerState& sampler, const SamplePlan& plan, const QuadPair& s,
                                  const QuadPair& t, float bias);
// samplePairImplicit on `count` pairs (at most kMaxPairsPerBatch): out[k]
// is samplePairImplicit(view, sampler, plan, s[k], t[k], bias) bit for bit.
// A full batch whose quads all filter (LINEAR) the same one or two REPEAT
// levels runs its pairs interleaved: each pair is one long chain of
// dependent steps, and interleaved they hide each other's latency.
inline constexpr uint32_t kMaxPairsPerBatch = 4;
void samplePairsImplicit(const TextureView& view, const SamplerState& sampler, const SamplePlan& plan, const QuadPair* s, const QuadPair* t,
                         float bias, uint32_t count, Vec4<QuadPair>* out);
#if defined(__GNUC__) && defined(__x86_64__)
#define SOFTVK_SAMPLER_AVX512 1
// The same compiled for x86-64-v4 (AVX-512), the same values: for code
// that runs only on a CPU with it (the AVX-512 fragment entries).
void samplePairsImplicitAvx512(const TextureView& view, const SamplerState& sampler, const SamplePlan& plan, const QuadPair* s,
                               const QuadPair* t, float bias, uint32_t count, Vec4<QuadPair>* out);
#endif
// λ for one quad from its coordinates (lane order TL, TR, BL, BR).
float quadLod(const TextureView& view, const Quad& s, const Quad& t, LodPrecision precision = LodPrecision::Exact);
// The piecewise-linear log2 of LodPrecision::FastLog2 (x > 0, finite).
float fastLog2(float x);

// Typed entry points the fragment context forwards to.
inline Vec4<float> sampleTexture(const TextureView& v, const SamplerState& smp, const Vec2<float>& uv, float bias = 0.0f) {
  return sampleLod(v, smp, uv.x, uv.y, 0.0f, bias);  // no neighbours: λ = bias
}
inline Vec4<double> sampleTexture(const TextureView& v, const SamplerState& smp, const Vec2<double>& uv, double bias = 0.0) {
  return Vec4<double>(sampleLod(v, smp, static_cast<float>(uv.x), static_cast<float>(uv.y), 0.0f, static_cast<float>(bias)));
}
template <class E>
Vec4<Lanes<E, 4>> sampleTexture(const TextureView& v, const SamplerState& smp, const Vec2<Lanes<E, 4>>& uv, E bias = E(0)) {
  Quad s, t;
  for (int i = 0; i < 4; ++i) { s[i] = static_cast<float>(uv.x[i]); t[i] = static_cast<float>(uv.y[i]); }
  const float lambda = quadLod(v, s, t, smp.lodPrecision) + static_cast<float>(bias);
  if constexpr (std::is_same_v<E, float>) {
    return sampleQuadLod(v, smp, s, t, lambda);
  } else {
    Vec4<Lanes<E, 4>> r;
    for (int i = 0; i < 4; ++i) {
      const Vec4<float> c = sampleLod(v, smp, s[i], t[i], 0.0f, lambda);
      r.x[i] = c.x; r.y[i] = c.y; r.z[i] = c.z; r.w[i] = c.w;
    }
    return r;
  }
}

// Two quads (QuadPair lanes): each quad sampled as above, with its own λ.
template <class E>
Vec4<Lanes<E, 8>> sampleTexture(const TextureView& v, const SamplerState& smp, const Vec2<Lanes<E, 8>>& uv, E bias = E(0)) {
  if constexpr (std::is_same_v<E, float>) {
    return samplePairImplicit(v, smp, uv.x, uv.y, bias);
  } else {
    return pairOf(sampleTexture(v, smp, quadOf(uv, 0), bias), sampleTexture(v, smp, quadOf(uv, 1), bias));
  }
}

}  // namespace softvk
