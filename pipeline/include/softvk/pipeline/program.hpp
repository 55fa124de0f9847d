// Shader programs: a vertex/fragment functor pair compiled into the two
// entry points the draw executor calls. This is where the functors' call
// operators are instantiated and inlined (on float for vertices, on Quad for
// fragments); everything around them is ordinary compiled code.
//
// Per quad the fragment entry point interpolates z, 1/w and the varyings
// (a = fma(dady, py, fma(dadx, px, A0)); smooth values multiplied by
// 1/(interpolated 1/w), LAVAPIPE-RULES.md §3.6), runs the depth/stencil test
// before the shader unless the shader may discard, runs the shader on the
// whole quad (helper lanes included), and hands covered lanes to the output
// merger. When nothing would be written (no colour writes, no discard) it
// stops after the depth/stencil test.
#pragma once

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

template <class VS, class FS>
[[gnu::flatten]] void shadeFragments(const void* fsp, const FragmentJob& job) {
  using VQ = typename VS::template Varyings<Quad>;
  constexpr uint32_t kN = floatCount<typename VS::template Varyings<float>>();
  constexpr bool kMayDiscard = fragmentMayDiscard<FS>();
  static constexpr auto kInterp = interpolationOf<typename VS::template Varyings<float>>();
  const FS& fs = *static_cast<const FS*>(fsp);
  const PrimitiveSetup& p = *job.primitive;
  const DepthFastPath depthPath = job.depthStencil->target.data != nullptr ? depthFastPath(*job.depthStencil) : DepthFastPath::None;
  const OutputFastPath outputPath = outputFastPath(*job.output);
  // Depth only: after the depth/stencil test there is nothing left to do.
  const bool depthOnly = !kMayDiscard && writesNoColor(*job.output);
  auto depthTest = [&](const QuadCoverage& q, uint32_t m, const float* z) {
    if (job.depthStencil->target.data == nullptr) return m;
    return depthTestQuad(depthPath, *job.depthStencil, q.x, q.y, m, z, p.frontFacing);
  };
  for (uint32_t qi = 0; qi < job.quadCount; ++qi) {
    const QuadCoverage& q = job.quads[qi];
    Quad px, py;
    for (int l = 0; l < 4; ++l) {
      px[l] = static_cast<float>(q.x + (l & 1));
      py[l] = static_cast<float>(q.y + (l >> 1));
    }
    alignas(16) float z[4];
    {
      const Quad zl = evalPlane(p.z, px, py) + Quad(p.depthOffset);
      std::memcpy(z, &zl, sizeof(z));
    }
    uint32_t mask = q.mask;
    if constexpr (!kMayDiscard) {
      mask = depthTest(q, mask, z);
      if (mask == 0 || depthOnly) continue;
    }
    const Quad w = evalPlane(p.w, px, py);
    const Quad invW = Quad(1.0f) / w;
    VQ v;  // every float is written below (zeroing it showed in profiles as rep stos)
    if constexpr (kN > 0) {
      typename Quad::Vector values[kN];  // a vector type: not zeroed either
      for (uint32_t k = 0; k < kN; ++k) {
        const Quad a = evalPlane(job.planes[k], px, py);
        values[k] = (kInterp[k] == Interpolation::Smooth ? a * invW : a).v;
      }
      static_assert(sizeof(VQ) == sizeof(values));
      std::memcpy(static_cast<void*>(&v), values, sizeof(VQ));
    }
    Quad zq;
    for (int l = 0; l < 4; ++l) zq[l] = z[l];
    const Vec4<Quad> fragCoord{px + Quad(0.5f), py + Quad(0.5f), zq, w};
    FragmentContext<Quad> ctx(*job.resources, fragCoord, p.frontFacing);
    const Vec4<Quad> color0 = fs(v, ctx);
    if constexpr (kMayDiscard) {
      for (int l = 0; l < 4; ++l) {
        if (ctx.discarded()[l]) mask &= ~(1u << l);
      }
      mask = depthTest(q, mask, z);
      if (mask == 0) continue;
    }
    if (job.output->colorCount <= 1) {
      writeQuadWith(outputPath, *job.output, q.x, q.y, mask, &color0);
    } else {
      std::array<Vec4<Quad>, kMaxColorAttachments> colors;
      colors[0] = color0;
      for (uint32_t i = 1; i < job.output->colorCount; ++i) colors[i] = ctx.extraOutput(i);
      writeQuad(*job.output, q.x, q.y, mask, colors.data());
    }
  }
}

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
  p.vertexShader = std::make_shared<const VS>(std::move(vs));
  p.fragmentShader = std::make_shared<const FS>(std::move(fs));
  return p;
}

}  // namespace softvk
