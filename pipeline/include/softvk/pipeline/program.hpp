// Shader programs: a vertex/fragment functor pair compiled into the two
// entry points the draw executor calls. This is where the functors' call
// operators are instantiated and inlined (on float and Quad for vertices, on
// QuadPair for fragments); everything around them is ordinary compiled code.
//
// Per quad the fragment entry point interpolates z, 1/w and the varyings
// (a = fma(dady, y, fma(dadx, x, A0)), x and y from each plane's origin,
// setup.hpp; smooth values multiplied by 1/(interpolated 1/w),
// docs/lavapipe-rules.md §3.6), runs the depth/stencil test
// before the shader unless the shader may discard, runs the shader on the
// whole quad (helper lanes included), and hands covered lanes to the output
// merger. The shader runs on two quads at once (QuadPair: 8 lanes, one
// 256-bit register per value); every lane's result is the one a quad on its
// own gives. When nothing would be written (no colour writes, no discard) it
// stops after the depth/stencil test.
#pragma once

#include "softvk/pipeline/mutation.hpp"
#include <algorithm>
#include <array>
#include <cstring>
#include <memory>

#include "softvk/pipeline/depth_stencil.hpp"
#include "softvk/pipeline/fast_paths.hpp"
#include "softvk/pipeline/output_merger.hpp"
#include "softvk/pipeline/rasterizer.hpp"
#include "softvk/pipeline/setup.hpp"
#include "softvk/pipeline/shader.hpp"
#include "softvk/pipeline/vertex_record.hpp"

namespace softvk {

struct FragmentJob {
  const PrimitiveSetup* primitive = nullptr;
  const Plane* planes = nullptr;
  const QuadCoverage* quads = nullptr;
  uint32_t quadCount = 0;
  const ShaderResources* resources = nullptr;
  const DepthStencilOps* depthStencil = nullptr;
  const OutputMergerOps* output = nullptr;
};

struct ShaderProgram {
  uint32_t varyingCount = 0;
  std::array<Interpolation, kMaxVaryingFloats> interpolation{};
  bool mayDiscard = false;
  // Runs the vertex stage on one vertex and writes its record (clip position,
  // point size, varyings; see vertex_record.hpp).
  void (*vertex)(const void* vs, const VertexInput<float>& in, const ShaderResources& res, float* record) = nullptr;
  // The same on four vertices at once (lanes), when the stage offers it
  // (vertexStageOnQuads); null otherwise.
  void (*vertex4)(const void* vs, const VertexInput<float>* in, const ShaderResources& res, float* const* records) = nullptr;
  void (*fragment)(const void* fs, const FragmentJob& job) = nullptr;
  // The same fragment entry compiled for x86-64-v4 (AVX-512: 32 vector
  // registers, masked and wider conversions), for the renderer to pick on
  // CPUs that have it (cpuHasX86_64V4); null where the compiler cannot
  // target it. Its results are the same bit for bit.
  void (*fragmentAvx512)(const void* fs, const FragmentJob& job) = nullptr;
  std::shared_ptr<const void> vertexShader;
  std::shared_ptr<const void> fragmentShader;
};

namespace detail {

// flatten: the functors and every lane helper they call are inlined into
// these entry points, so the quad's lanes stay in vector registers (out of
// line, Lanes<float, 4> travels through memory at each call).
template <class VS>
[[gnu::flatten]] void runVertex(const void* vsp, const VertexInput<float>& in, const ShaderResources& res, float* rec) {
  using V = typename VS::template Varyings<float>;
  const auto out = (*static_cast<const VS*>(vsp))(in, res);
  rec[0] = out.position.x;
  rec[1] = out.position.y;
  rec[2] = out.position.z;
  rec[3] = out.position.w;
  rec[kPointSize] = out.pointSize;
  if constexpr (floatCount<V>() > 0) std::memcpy(rec + kVaryingBase, &out.varyings, floatCount<V>() * sizeof(float));
}

template <class VS>
[[gnu::flatten]] void runVertex4(const void* vsp, const VertexInput<float>* in, const ShaderResources& res, float* const* rec) {
  using V = typename VS::template Varyings<Quad>;
  constexpr uint32_t kN = floatCount<typename VS::template Varyings<float>>();
  VertexInput<Quad> quad;
  for (size_t l = 0; l < 4; ++l) quad.vertices[l] = &in[l];
  const auto out = (*static_cast<const VS*>(vsp))(quad, res);
  typename Quad::Vector varyings[kN > 0 ? kN : 1];
  if constexpr (kN > 0) {
    static_assert(sizeof(V) == kN * sizeof(Quad));
    std::memcpy(varyings, &out.varyings, sizeof(V));
  }
  for (int l = 0; l < 4; ++l) {
    float* r = rec[l];
    r[0] = out.position.x[l];
    r[1] = out.position.y[l];
    r[2] = out.position.z[l];
    r[3] = out.position.w[l];
    r[kPointSize] = out.pointSize[l];
    for (uint32_t k = 0; k < kN; ++k) r[kVaryingBase + k] = varyings[k][l];
  }
}

// Offsets of a quad's lanes from its top-left pixel, for both quads of a pair.
inline constexpr QuadPair::Vector kLaneX = {0, 1, 0, 1, 0, 1, 0, 1};
inline constexpr QuadPair::Vector kLaneY = {0, 0, 1, 1, 0, 0, 1, 1};

// N values of T whose storage is left uninitialized: T's default member
// initializers (the lane types zero themselves) would otherwise write every
// value before the code that fills it.
template <class T, size_t N>
union UninitializedArray {
  UninitializedArray() {}
  T at[N];
};

// One fragment job's quads, two at a time: the steps of the fragment
// stage's body below, every one inlined into it.
template <class VS, class FS, bool kWide>
class FragmentPairs {
 public:
  using VP = typename VS::template Varyings<QuadPair>;
  static constexpr uint32_t kN = floatCount<typename VS::template Varyings<float>>();
  static constexpr bool kMayDiscard = fragmentMayDiscard<FS>();
  static constexpr auto kInterp = interpolationOf<typename VS::template Varyings<float>>();
  // Texture prefetch, for a stage that names a lookup ahead (firstTexture).
  static constexpr bool kPrefetch = fragmentNamesTexture<FS, VP>();
  static constexpr uint32_t kBatch = kMaxPairsPerBatch;

  [[gnu::always_inline]] FragmentPairs(const void* fsp, const FragmentJob& fragmentJob)
      : fs(*static_cast<const FS*>(fsp)), job(fragmentJob), p(*fragmentJob.primitive), originX(static_cast<float>(p.bounds.x0)),
        originY(static_cast<float>(p.bounds.y0)), depthTarget(fragmentJob.depthStencil->target.data != nullptr),
        depthPath(depthTarget ? depthFastPath(*fragmentJob.depthStencil) : DepthFastPath::None),
        outputPath(outputFastPath(*fragmentJob.output)), depthOnly(!kMayDiscard && writesNoColor(*fragmentJob.output)) {}

  // Quads side by side in a row (most pairs of a larger primitive) are
  // depth-tested and written together, else one at a time.
  [[gnu::always_inline]] void depthTest(const QuadCoverage* const* qs, bool adjacent, uint32_t* m, const float* z) const {
    if (!depthTarget) return;
    if (adjacent) {
      const uint32_t pass = depthTestPair(depthPath, *job.depthStencil, qs[0]->x, qs[0]->y, m[0] | m[1] << 4, z, p.frontFacing);
      m[0] = pass & 0xf;
      m[1] = pass >> 4;
      return;
    }
    for (int h = 0; h < 2; ++h) {
      if (m[h] != 0) m[h] = depthTestQuad(depthPath, *job.depthStencil, qs[h]->x, qs[h]->y, m[h], z + 4 * h, p.frontFacing);
    }
  }
  // Pixel coordinates of a pair's lanes (exact: integers below 2^24), lanes
  // TL, TR, BL, BR of each quad.
  [[gnu::always_inline]] static void pixelLanes(const QuadCoverage* const* qs, QuadPair& pxs, QuadPair& pys) {
    pxs = pairOf(Quad(static_cast<float>(qs[0]->x)), Quad(static_cast<float>(qs[1]->x)));
    pys = pairOf(Quad(static_cast<float>(qs[0]->y)), Quad(static_cast<float>(qs[1]->y)));
    pxs.v += kLaneX;
    pys.v += kLaneY;
  }
  // The same from the primitive's origin pixel, for 1/w and the varyings
  // (setup.hpp; exact too).
  [[gnu::always_inline]] void originLanes(const QuadPair& pxs, const QuadPair& pys, QuadPair& oxs, QuadPair& oys) const {
    oxs = pxs - originX;
    oys = pys - originY;
  }
  // The varyings at a pair's lanes.
  [[gnu::always_inline]] void interpolate(const QuadPair& pxs, const QuadPair& pys, const QuadPair& invW, VP& v) const {
    if constexpr (kN > 0) {
      typename QuadPair::Vector values[kN];  // a vector type: not zeroed either
      for (uint32_t k = 0; k < kN; ++k) {
        // A flat varying is its plane's a0 (the provoking vertex's value;
        // evaluating the plane would also turn -0 into +0).
        const QuadPair a = kInterp[k] == Interpolation::Flat ? QuadPair(job.planes[k].a0) : evalPlane(job.planes[k], pxs, pys);
        const bool perspective = kInterp[k] == Interpolation::Smooth && !(k == 0 && mutation::on(mutation::Mutant::PerspectiveOff));
        values[k] = (perspective ? a * invW : a).v;
      }
      static_assert(sizeof(VP) == sizeof(values));
      std::memcpy(static_cast<void*>(&v), values, sizeof(VP));
    }
  }
  // Before the pairs from quad qi on are shaded, the lookups they name are
  // sampled for kBatch of them in one call, which hides each pair's
  // sampling latency behind the others'. A batch is made when each pair
  // has two quads with coverage and all name the same sampler and bias; a
  // pair uses its value only if both quads are still live after the depth
  // test (a live quad's lanes are then the ones sampled). The varyings are
  // interpolated twice for it: once here, once for shading.
  [[gnu::always_inline]] bool prefetch(uint32_t qi, PrefetchedTextures& pre) const {
    if constexpr (kPrefetch) {
      if (qi + 2 * kBatch > job.quadCount) return false;
      for (uint32_t k = 0; k < kBatch; ++k) {
        const QuadCoverage* qs[2] = {&job.quads[qi + 2 * k], &job.quads[qi + 2 * k + 1]};
        if (qs[0]->mask == 0 || qs[1]->mask == 0) return false;
        QuadPair pxs, pys, oxs, oys;
        pixelLanes(qs, pxs, pys);
        originLanes(pxs, pys, oxs, oys);
        const QuadPair invW = QuadPair(1.0f) / evalPlane(p.w, oxs, oys);
        VP v;
        interpolate(oxs, oys, invW, v);
        TextureLookup<QuadPair> l;
        if (!fs.firstTexture(v, *job.resources, l)) return false;
        // In registers: compared as one 8-byte load, the two 4-byte fields
        // just stored would stall store-to-load forwarding.
        uint32_t set = l.set, binding = l.binding;
        asm("" : "+r"(set), "+r"(binding));
        if (k > 0 && (set != pre.set || binding != pre.binding || std::memcmp(&l.bias, &pre.bias, sizeof(float)) != 0)) return false;
        pre.set = set;
        pre.binding = binding;
        pre.bias = l.bias;
        pre.s[k] = l.uv.x;
        pre.t[k] = l.uv.y;
      }
      job.resources->template texturePairs<kWide>(pre.set, pre.binding, pre.s, pre.t, pre.bias, kBatch, pre.value);
      return true;
    } else {
      (void)qi;
      (void)pre;
      return false;
    }
  }
  // The pair's colours to the attachments, where mask says.
  [[gnu::always_inline]] void write(const QuadCoverage* const* qs, uint32_t count, bool adjacent, const uint32_t* mask,
                                    const Vec4<QuadPair>& color0, const FragmentContext<QuadPair>& ctx) const {
    if (adjacent && job.output->colorCount <= 1) {
      if ((mask[0] | mask[1]) != 0) writePairWith<kWide>(outputPath, *job.output, qs[0]->x, qs[0]->y, mask[0] | mask[1] << 4, color0);
      return;
    }
    for (uint32_t h = 0; h < count; ++h) {
      const QuadCoverage& q = *qs[h];
      const uint32_t m = mask[h];
      if (m == 0) continue;
      const Vec4<Quad> c = quadOf(color0, static_cast<int>(h));
      if (job.output->colorCount <= 1) {
        writeQuadWith(outputPath, *job.output, q.x, q.y, m, &c);
      } else {
        std::array<Vec4<Quad>, kMaxColorAttachments> colors;
        colors[0] = c;
        for (uint32_t i = 1; i < job.output->colorCount; ++i) colors[i] = quadOf(ctx.extraOutput(i), static_cast<int>(h));
        writeQuad(*job.output, q.x, q.y, m, colors.data());
      }
    }
  }

  const FS& fs;
  const FragmentJob& job;
  const PrimitiveSetup& p;
  const QuadPair originX, originY;
  const bool depthTarget;
  const DepthFastPath depthPath;
  const OutputFastPath outputPath;
  const bool depthOnly;  // after the depth/stencil test there is nothing left to do
};

// The fragment stage's body, inlined into both entry points below (kWide:
// into the one compiled for x86-64-v4).
template <class VS, class FS, bool kWide = false>
[[gnu::always_inline]] inline void shadeFragmentsBody(const void* fsp, const FragmentJob& job) {
  using Pairs = FragmentPairs<VS, FS, kWide>;
  const Pairs f(fsp, job);
  const PrimitiveSetup& p = *job.primitive;
  [[maybe_unused]] UninitializedArray<PrefetchedTextures, 1> lookups;
  uint32_t batchFirst = 0, batchEnd = 0;  // the quads the last prefetch covered
  bool batched = false;
  // Two quads at a time (a primitive's quads are distinct pixels, so their
  // order does not matter); a lone last quad fills both halves, the second
  // with nothing to write.
  for (uint32_t qi = 0; qi < job.quadCount; qi += 2) {
    if constexpr (Pairs::kPrefetch) {
      if (qi >= batchEnd) {
        batched = f.prefetch(qi, lookups.at[0]);
        batchFirst = qi;
        batchEnd = qi + 2 * Pairs::kBatch;
      }
    }
    const uint32_t count = std::min<uint32_t>(2, job.quadCount - qi);
    const QuadCoverage* qs[2] = {&job.quads[qi], &job.quads[qi + count - 1]};
    QuadPair pxs, pys;
    Pairs::pixelLanes(qs, pxs, pys);
    const QuadPair zq = evalPlane(p.z, pxs, pys) + QuadPair(p.depthOffset);
    alignas(32) float z[8];  // quad h's depths at z + 4h, for the depth tests
    std::memcpy(z, &zq, sizeof(z));
    const bool adjacent = count == 2 && qs[1]->y == qs[0]->y && qs[1]->x == qs[0]->x + 2;
    uint32_t mask[2] = {qs[0]->mask, count == 2 ? qs[1]->mask : 0u};
    if constexpr (!Pairs::kMayDiscard) {
      f.depthTest(qs, adjacent, mask, z);
      if ((mask[0] | mask[1]) == 0 || f.depthOnly) continue;
    }
    const uint32_t live = (mask[0] != 0 ? 1u : 0u) | (mask[1] != 0 ? 2u : 0u);
    QuadPair oxs, oys;
    f.originLanes(pxs, pys, oxs, oys);
    const QuadPair w = evalPlane(p.w, oxs, oys);
    const QuadPair invW = QuadPair(1.0f) / w;
    typename Pairs::VP v;  // every float is written by interpolate (zeroing it showed in profiles as rep stos)
    f.interpolate(oxs, oys, invW, v);
    const Vec4<QuadPair> fragCoord{pxs + QuadPair(0.5f), pys + QuadPair(0.5f), zq, w};
    FragmentContext<QuadPair> ctx(*job.resources, fragCoord, p.frontFacing, live);
    if constexpr (Pairs::kPrefetch) {
      if (batched && live == 0x3) ctx.usePrefetched(&lookups.at[0], (qi - batchFirst) / 2);
    }
    const Vec4<QuadPair> color0 = f.fs(v, ctx);
    if constexpr (Pairs::kMayDiscard) {
      for (int l = 0; l < 8; ++l) {
        if (ctx.discarded()[l]) mask[l >> 2] &= ~(1u << (l & 3));
      }
      f.depthTest(qs, adjacent, mask, z);
    }
    f.write(qs, count, adjacent, mask, color0, ctx);
  }
}

template <class VS, class FS>
[[gnu::flatten]] void shadeFragments(const void* fsp, const FragmentJob& job) {
  shadeFragmentsBody<VS, FS>(fsp, job);
}

#if defined(__GNUC__) && defined(__x86_64__)
#define SOFTVK_FRAGMENT_AVX512 1
// The same body compiled for x86-64-v4: everything it inlines (the
// functors, the lane types, the fast paths) is generated with AVX-512.
template <class VS, class FS>
[[gnu::flatten, gnu::target("arch=x86-64-v4")]] void shadeFragmentsAvx512(const void* fsp, const FragmentJob& job) {
  shadeFragmentsBody<VS, FS, true>(fsp, job);
}
#endif

}  // namespace detail

template <VertexShader VS, FragmentShaderFor<VS> FS>
  requires VaryingsTemplate<VS::template Varyings>
ShaderProgram makeShaderProgram(VS vs, FS fs) {
  using V = typename VS::template Varyings<float>;
  ShaderProgram p;
  p.varyingCount = detail::floatCount<V>();
  p.interpolation = interpolationOf<V>();
  p.mayDiscard = fragmentMayDiscard<FS>();
  p.vertex = &detail::runVertex<VS>;
  if constexpr (vertexStageOnQuads<VS>()) p.vertex4 = &detail::runVertex4<VS>;
  p.fragment = &detail::shadeFragments<VS, FS>;
#if defined(SOFTVK_FRAGMENT_AVX512)
  p.fragmentAvx512 = &detail::shadeFragmentsAvx512<VS, FS>;
#endif
  p.vertexShader = std::make_shared<const VS>(std::move(vs));
  p.fragmentShader = std::make_shared<const FS>(std::move(fs));
  return p;
}

}  // namespace softvk
