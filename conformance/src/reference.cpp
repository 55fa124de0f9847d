// The functor reference: the double-precision executor of reference.hpp.
#include "softvk/conformance/reference.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "raster_rules.hpp"
#include "softvk/conformance/blend_reference.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/vertex_record.hpp"
#include "softvk/scene/shader_pairs.hpp"
#include "softvk/shaders/shading.hpp"

namespace softvk::conformance {
namespace {

using scene::FramePlan;
using scene::PlanPass;
using scene::PlanPipeline;
using scene::ShaderPair;

class Failed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

constexpr uint32_t kMaxFloats = kVaryingBase + kMaxVaryingFloats;

bool compareOp(VkCompareOp op, double a, double b) {
  switch (op) {
    case VK_COMPARE_OP_NEVER: return false;
    case VK_COMPARE_OP_LESS: return a < b;
    case VK_COMPARE_OP_EQUAL: return a == b;
    case VK_COMPARE_OP_LESS_OR_EQUAL: return a <= b;
    case VK_COMPARE_OP_GREATER: return a > b;
    case VK_COMPARE_OP_NOT_EQUAL: return a != b;
    case VK_COMPARE_OP_GREATER_OR_EQUAL: return a >= b;
    default: return true;
  }
}

struct Target {
  uint32_t width = 0, height = 0;
  std::vector<double> color;  // RGBA (empty for depth-only passes)
  std::vector<double> depth;
  std::vector<uint8_t> covered;  // 1 where a fragment passed the depth test (colour passes)
};

struct Vertex {
  std::array<double, kMaxFloats> v{};  // clip xyzw, (window slots unused), point size, varyings
};

class Reference {
 public:
  explicit Reference(const FramePlan& p) : plan_(p) {}

  ReferenceOutput run() {
    prepareResources();
    ReferenceOutput out;
    for (const PlanPass& pass : plan_.passes) {
      Target t;
      t.width = pass.width;
      t.height = pass.height;
      t.depth.assign(size_t{t.width} * t.height, 1.0);
      if (!pass.shadowPass) {
        t.covered.assign(size_t{t.width} * t.height, 0);
        t.color.resize(size_t{t.width} * t.height * 4);
        for (size_t i = 0; i < size_t{t.width} * t.height; ++i) {
          for (int c = 0; c < 4; ++c) t.color[i * 4 + size_t(c)] = stored(pass.clear[c], c == 3);
        }
      }
      push_ = pass.pushConstants;
      bias_ = {pass.biasConstant, pass.biasClamp, pass.biasSlope};
      for (const scene::PlanDraw& d : pass.draws) draw(pass, d, t);
      if (pass.shadowPass) {
        // The map as a D32 texture for the main pass's lookups.
        std::vector<float>& store = shadowStore_[pass.light];
        store.resize(t.depth.size());
        for (size_t i = 0; i < store.size(); ++i) store[i] = static_cast<float>(t.depth[i]);
        TextureView& v = shadowViews_[pass.light];
        v.format = VK_FORMAT_D32_SFLOAT;
        v.depth = true;
        v.levelCount = v.layerCount = 1;
        v.levels[0] = {reinterpret_cast<const std::byte*>(store.data()), t.width, t.height, size_t{t.width} * 4,
                       size_t{t.width} * t.height * 4};
        frameRes_.sets[shaders::kFrameSet][shaders::kShadowMapBinding + pass.light].image.view = &v;
      } else {
        out.width = t.width;
        out.height = t.height;
        out.color = std::move(t.color);
        out.depth = std::move(t.depth);
        out.covered = std::move(t.covered);
      }
    }
    out.ok = true;
    return out;
  }

 private:
  void prepareResources() {
    whiteTexel_ = {1.0f, 1.0f, 1.0f, 1.0f};
    white_.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    white_.levelCount = white_.layerCount = 1;
    white_.levels[0] = {reinterpret_cast<const std::byte*>(whiteTexel_.data()), 1, 1, 16, 16};
    oneDepth_ = 1.0f;
    noShadow_.format = VK_FORMAT_D32_SFLOAT;
    noShadow_.depth = true;
    noShadow_.levelCount = noShadow_.layerCount = 1;
    noShadow_.levels[0] = {reinterpret_cast<const std::byte*>(&oneDepth_), 1, 1, 4, 4};
    shadowSampler_.compareEnable = true;
    shadowSampler_.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    shadowSampler_.addressModeU = shadowSampler_.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    shadowSampler_.magFilter = shadowSampler_.minFilter = plan_.pcf ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    // Textures from the plan's mip chains.
    textureViews_.resize(plan_.textures.size());
    samplers_.resize(plan_.textures.size());
    for (size_t i = 0; i < plan_.textures.size(); ++i) {
      const scene::PlanTexture& t = plan_.textures[i];
      TextureView& v = textureViews_[i];
      v.format = t.image.format;
      v.levelCount = static_cast<uint32_t>(t.image.levels.size());
      v.layerCount = 1;
      const uint32_t bytes = formatInfo(t.image.format).texelBytes;
      for (uint32_t l = 0; l < v.levelCount && l < kMaxMipLevels; ++l) {
        const uint32_t w = std::max(1u, t.image.width >> l), h = std::max(1u, t.image.height >> l);
        v.levels[l] = {t.image.levels[l].data(), w, h, size_t{w} * bytes, size_t{w} * h * bytes};
      }
      samplers_[i] = samplerState(t.sampler);
      samplers_[i].lodPrecision = LodPrecision::Exact;  // this is the reference
    }
    frameRes_.sets[shaders::kFrameSet][0] = {DescriptorBinding::Kind::UniformBuffer,
                                             {reinterpret_cast<const std::byte*>(&plan_.frame), sizeof(plan_.frame)}, {}};
    for (uint32_t i = 0; i < shaders::kMaxLights; ++i) {
      frameRes_.sets[shaders::kFrameSet][shaders::kShadowMapBinding + i] = {DescriptorBinding::Kind::CombinedImageSampler, {},
                                                                             {&noShadow_, &shadowSampler_, {}}};
    }
  }

  ShaderResources resourcesFor(const scene::PlanObject& o, bool shadowPass) const {
    ShaderResources r = frameRes_;
    if (shadowPass) {
      for (uint32_t i = 0; i < shaders::kMaxLights; ++i) r.sets[shaders::kFrameSet][shaders::kShadowMapBinding + i].image.view = &noShadow_;
    }
    r.sets[shaders::kObjectSet][0] = {DescriptorBinding::Kind::UniformBuffer,
                                      {reinterpret_cast<const std::byte*>(&o.uniforms), sizeof(o.uniforms)}, {}};
    for (uint32_t k = 0; k < 2; ++k) {
      const int t = o.textures[k];
      r.sets[shaders::kObjectSet][shaders::kTextureBinding + k] = {
          DescriptorBinding::Kind::CombinedImageSampler, {},
          {t >= 0 ? &textureViews_[size_t(t)] : &white_, t >= 0 ? &samplers_[size_t(t)] : &plainSampler_, {}}};
    }
    std::memcpy(r.pushConstantData.data(), &push_, sizeof(push_));
    return r;
  }

  template <class F>
  void withShaders(const PlanPipeline& pp, F f) {  // the renderer's functors (textured vertex stage)
    scene::visitShaderPair(pp, scene::anyShadowingLight(plan_), [&](auto vs, auto, auto fs) { f(vs, fs); });
  }

  void draw(const PlanPass& pass, const scene::PlanDraw& d, Target& t) {
    const PlanPipeline& pp = plan_.pipelines[d.pipeline];
    const scene::PlanObject& o = plan_.objects[d.object];
    if (pp.info.inputAssembly.topology != VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST || pp.info.rasterization.polygonMode != VK_POLYGON_MODE_FILL) {
      throw Failed("functor reference: only filled triangle lists are supported (draw of object '" + o.name + "')");
    }
    if (pp.info.depthStencil.stencilTestEnable) {
      throw Failed("functor reference: the stencil test is not supported (draw of object '" + o.name + "')");
    }
    const ShaderResources res = resourcesFor(o, pass.shadowPass);
    withShaders(pp, [&](const auto& vs, const auto& fs) { drawWith(vs, fs, pp, o, res, t); });
  }

  template <class VS, class FS>
  void drawWith(const VS& vs, const FS& fs, const PlanPipeline& pp, const scene::PlanObject& o, const ShaderResources& res, Target& t) {
    using V = typename VS::template Varyings<double>;
    constexpr uint32_t kN = detail::floatCount<typename VS::template Varyings<float>>();
    static constexpr auto kInterp = interpolationOf<typename VS::template Varyings<float>>();
    const size_t count = o.indices.empty() ? o.vertices.size() : o.indices.size();
    std::vector<Vertex> verts(count);
    for (size_t i = 0; i < count; ++i) {
      const uint32_t idx = o.indices.empty() ? uint32_t(i) : o.indices[i];
      const scene::PlanVertex& pv = o.vertices[idx];
      VertexInput<double> in;
      in.attributes[shaders::kPositionLocation] = {pv.position[0], pv.position[1], pv.position[2], 1.0f};
      in.attributes[shaders::kNormalLocation] = {pv.normal[0], pv.normal[1], pv.normal[2], 1.0f};
      in.attributes[shaders::kColorLocation] = {pv.color[0], pv.color[1], pv.color[2], pv.color[3]};
      in.attributes[shaders::kUvLocation] = {pv.uv[0], pv.uv[1], 0.0f, 1.0f};
      if (!o.corners.empty()) {
        const scene::PlanCorners& c = o.corners[idx];
        for (uint32_t k = 0; k < 3; ++k) in.attributes[shaders::kCorner0Location + k] = {c.p[3 * k], c.p[3 * k + 1], c.p[3 * k + 2], 1.0f};
      }
      in.vertexIndex = idx;
      const auto out = vs(in, res);
      Vertex& v = verts[i];
      v.v[0] = out.position.x;
      v.v[1] = out.position.y;
      v.v[2] = out.position.z;
      v.v[3] = out.position.w;
      if constexpr (kN > 0) std::memcpy(v.v.data() + kVaryingBase, &out.varyings, kN * sizeof(double));
    }
    for (size_t tri = 0; tri + 2 < count; tri += 3) {
      std::vector<Vertex> poly = clip({verts[tri], verts[tri + 1], verts[tri + 2]}, kN, kInterp);
      for (size_t k = 2; k < poly.size(); ++k) {
        rasterize<VS, FS, V, kN>(fs, pp, res, {poly[0], poly[k - 1], poly[k]}, kInterp, t);
      }
    }
  }

  // Sutherland-Hodgman in double against the six planes of the view volume.
  static std::vector<Vertex> clip(std::vector<Vertex> poly, uint32_t n, const std::array<Interpolation, kMaxVaryingFloats>& interp) {
    // Flat varyings from the provoking vertex.
    for (uint32_t j = 0; j < n; ++j) {
      if (interp[j] == Interpolation::Flat) {
        for (Vertex& v : poly) v.v[kVaryingBase + j] = poly[0].v[kVaryingBase + j];
      }
    }
    return rules::clipToViewVolume(
        std::move(poly), [](const Vertex& v) -> const std::array<double, kMaxFloats>& { return v.v; },
        [&](const Vertex& a, const Vertex& b, double s) {
          Vertex c;
          for (uint32_t k = 0; k < kVaryingBase + n; ++k) c.v[k] = a.v[k] + s * (b.v[k] - a.v[k]);
          // noperspective varyings: the screen-space parameter.
          const double ax = a.v[0] / a.v[3], bx = b.v[0] / b.v[3], cx = c.v[0] / c.v[3];
          const double ay = a.v[1] / a.v[3], by = b.v[1] / b.v[3], cy = c.v[1] / c.v[3];
          const double ss = std::fabs(bx - ax) > std::fabs(by - ay) ? (cx - ax) / (bx - ax) : (by != ay ? (cy - ay) / (by - ay) : s);
          for (uint32_t j = 0; j < n; ++j) {
            if (interp[j] == Interpolation::NoPerspective) {
              c.v[kVaryingBase + j] = a.v[kVaryingBase + j] + ss * (b.v[kVaryingBase + j] - a.v[kVaryingBase + j]);
            }
          }
          return c;
        });
  }

  template <class VS, class FS, class V, uint32_t kN>
  void rasterize(const FS& fs, const PlanPipeline& pp, const ShaderResources& res, std::array<Vertex, 3> tri,
                 const std::array<Interpolation, kMaxVaryingFloats>& interp, Target& t) {
    const double W = t.width, H = t.height;
    std::array<rules::WindowVertex, 3> w;
    for (int i = 0; i < 3; ++i) {
      const auto& c = tri[size_t(i)].v;
      if (!(c[3] != 0) || !std::isfinite(c[0] / c[3])) return;
      const double oow = 1.0 / c[3];
      w[size_t(i)] = {(c[0] * oow + 1) * W / 2, (c[1] * oow + 1) * H / 2, c[2] * oow, oow};
    }
    rules::Edges edges = rules::Edges::snap(w);
    if (edges.area == 0) return;
    const bool front = (edges.area > 0) == (pp.info.rasterization.frontFace == VK_FRONT_FACE_COUNTER_CLOCKWISE);
    const VkCullModeFlags cull = pp.info.rasterization.cullMode;
    if (((cull & VK_CULL_MODE_FRONT_BIT) && front) || ((cull & VK_CULL_MODE_BACK_BIT) && !front)) return;
    if (edges.area < 0) {  // ccw, provoking vertex first
      std::swap(tri[1], tri[2]);
      std::swap(w[1], w[2]);
      edges.swap12();
    }
    edges.setUp();
    // Exact screen-space barycentrics from the unsnapped positions.
    const double A = rules::screenArea(w);
    if (A == 0) return;
    double offset = 0;
    if (pp.info.rasterization.depthBiasEnable) {
      const bool dynamic = std::find(pp.info.dynamicStates.begin(), pp.info.dynamicStates.end(), VK_DYNAMIC_STATE_DEPTH_BIAS) !=
                           pp.info.dynamicStates.end();
      const double constant = dynamic ? bias_[0] : pp.info.rasterization.depthBiasConstantFactor;
      const double clampV = dynamic ? bias_[1] : pp.info.rasterization.depthBiasClamp;
      const double slope = dynamic ? bias_[2] : pp.info.rasterization.depthBiasSlopeFactor;
      offset = rules::depthBias(w, A, constant, clampV, slope);
    }
    int64_t minX, maxX, minY, maxY;
    edges.bounds(t.width, t.height, minX, maxX, minY, maxY);
    const auto& depthState = pp.info.depthStencil;
    for (int64_t qy = minY & ~int64_t{1}; qy <= maxY; qy += 2) {
      for (int64_t qx = minX & ~int64_t{1}; qx <= maxX; qx += 2) {
        bool mask[4];
        bool any = false;
        std::array<double, 4> z{};
        std::array<std::array<double, kN + 1>, 4> vals{};
        for (int l = 0; l < 4; ++l) {
          const int64_t px = qx + (l & 1), py = qy + (l >> 1);
          mask[l] = px < t.width && py < t.height && px >= 0 && py >= 0 && edges.covers(px, py);
          const auto b = rules::barycentrics(w, A, double(px) + 0.5, double(py) + 0.5);
          z[size_t(l)] = b[0] * w[0].z + b[1] * w[1].z + b[2] * w[2].z + offset;
          const double invW = b[0] * w[0].oow + b[1] * w[1].oow + b[2] * w[2].oow;
          for (uint32_t k = 0; k < kN; ++k) {
            const double a0 = tri[0].v[kVaryingBase + k], a1 = tri[1].v[kVaryingBase + k], a2 = tri[2].v[kVaryingBase + k];
            double a;
            if (interp[k] == Interpolation::Flat) a = a0;
            else if (interp[k] == Interpolation::NoPerspective) a = b[0] * a0 + b[1] * a1 + b[2] * a2;
            else a = (b[0] * a0 * w[0].oow + b[1] * a1 * w[1].oow + b[2] * a2 * w[2].oow) / invW;
            vals[size_t(l)][k] = a;
          }
          vals[size_t(l)][kN] = invW;
          any = any || mask[l];
        }
        if (!any) continue;
        // Depth test (early: the plan's shaders do not discard).
        for (int l = 0; l < 4; ++l) {
          if (!mask[l]) continue;
          const size_t i = size_t((qy + (l >> 1)) * t.width + qx + (l & 1));
          const double zc = std::clamp(z[size_t(l)], 0.0, 1.0);
          if (depthState.depthTestEnable && !compareOp(depthState.depthCompareOp, zc, t.depth[i])) {
            mask[l] = false;
            continue;
          }
          if (depthState.depthTestEnable && depthState.depthWriteEnable) t.depth[i] = zc;
          if (!t.covered.empty()) t.covered[i] = 1;
        }
        if (t.color.empty()) continue;
        QuadD px, py;
        for (int l = 0; l < 4; ++l) {
          px[l] = double(qx + (l & 1));
          py[l] = double(qy + (l >> 1));
        }
        typename VS::template Varyings<QuadD> vq{};
        if constexpr (kN > 0) {
          std::array<QuadD, kN> lanes;
          for (uint32_t k = 0; k < kN; ++k) {
            for (int l = 0; l < 4; ++l) lanes[k][l] = vals[size_t(l)][k];
          }
          std::memcpy(static_cast<void*>(&vq), lanes.data(), sizeof(vq));
        }
        QuadD zq, wq;
        for (int l = 0; l < 4; ++l) {
          zq[l] = z[size_t(l)];
          wq[l] = vals[size_t(l)][kN];
        }
        FragmentContext<QuadD> ctx(res, {px + QuadD(0.5), py + QuadD(0.5), zq, wq}, true);
        const Vec4<QuadD> color = fs(vq, ctx);
        const VkPipelineColorBlendAttachmentState& bs = pp.info.colorBlendAttachments.empty()
                                                            ? VkPipelineColorBlendAttachmentState{}
                                                            : pp.info.colorBlendAttachments[0];
        const bool defaultMask = pp.info.colorBlendAttachments.empty();
        for (int l = 0; l < 4; ++l) {
          if (!mask[l]) continue;
          const size_t i = size_t((qy + (l >> 1)) * t.width + qx + (l & 1));
          std::array<double, 4> s{color.x[l], color.y[l], color.z[l], color.w[l]};
          std::array<double, 4> d{t.color[i * 4], t.color[i * 4 + 1], t.color[i * 4 + 2], t.color[i * 4 + 3]};
          std::array<double, 4> r = s;
          const bool unorm = formatInfo(plan_.image.format).numeric != NumericType::Sfloat;
          if (bs.blendEnable) {
            if (unorm) {
              for (double& x : s) x = std::clamp(x, 0.0, 1.0);
            }
            const std::array<float, 4>& k = pp.info.blendConstants;
            r = reference::blend(bs.srcColorBlendFactor, bs.dstColorBlendFactor, bs.colorBlendOp, bs.srcAlphaBlendFactor,
                                 bs.dstAlphaBlendFactor, bs.alphaBlendOp, s, d, {k[0], k[1], k[2], k[3]});
          }
          const uint32_t writeMask = defaultMask ? 0xfu : bs.colorWriteMask;
          for (int ch = 0; ch < 4; ++ch) {
            if (writeMask & (1u << ch)) t.color[i * 4 + size_t(ch)] = stored(r[size_t(ch)], ch == 3);
          }
        }
      }
    }
  }

  double stored(double c, bool alpha) const { return rules::storedValue(plan_.image.format, c, alpha); }

  const FramePlan& plan_;
  ShaderResources frameRes_;
  std::vector<TextureView> textureViews_;
  std::vector<SamplerState> samplers_;
  SamplerState plainSampler_, shadowSampler_;
  std::array<float, 4> whiteTexel_{};
  float oneDepth_ = 1.0f;
  TextureView white_, noShadow_;
  std::array<std::vector<float>, shaders::kMaxLights> shadowStore_;
  std::array<TextureView, shaders::kMaxLights> shadowViews_;
  Mat4<float> push_ = Mat4<float>::identity();
  std::array<double, 3> bias_{};
};

}  // namespace

ReferenceOutput renderReference(const FramePlan& plan) {
  try {
    return Reference(plan).run();
  } catch (const std::exception& e) {
    ReferenceOutput out;
    out.error = e.what();
    return out;
  }
}

ErrorStats errorAgainstReference(const scene::RenderOutput& image, const ReferenceOutput& ref) {
  ErrorStats s;
  if (image.width != ref.width || image.height != ref.height) return s;
  const FormatInfo& info = formatInfo(image.format);
  const size_t n = size_t{image.width} * image.height;
  std::vector<double> errors;
  errors.reserve(n * 4);
  // The pixels compared: those with depth in both images (an edge pixel one
  // side leaves empty is a coverage difference, not an error). A scene that
  // writes no depth at all (blended layers) is compared instead wherever
  // the reference drew a fragment.
  const bool depthWritten = std::any_of(ref.depth.begin(), ref.depth.end(), [](double d) { return d < 1.0; });
  for (size_t i = 0; i < n; ++i) {
    if (depthWritten) {
      const bool a = i < image.depth.size() && image.depth[i] < 1.0f, b = ref.depth[i] < 1.0;
      if (a != b) ++s.coverageDifferences;
      if (!(a && b)) continue;
    } else if (i >= ref.covered.size() || ref.covered[i] == 0) {
      continue;
    }
    const Vec4<float> c = loadColor(image.format, image.color.data() + i * info.texelBytes);
    for (int k = 0; k < 4; ++k) errors.push_back(std::fabs(double(c[k]) - ref.color[i * 4 + size_t(k)]));
  }
  s.samples = errors.size();
  if (errors.empty()) return s;
  double sum = 0;
  size_t within = 0;
  for (double e : errors) {
    sum += e;
    within += e <= 0.5 / 255.0 + 1e-12 ? 1 : 0;
  }
  s.mean = sum / double(errors.size());
  s.withinHalfLsb = double(within) / double(errors.size());
  std::sort(errors.begin(), errors.end());
  s.max = errors.back();
  s.p99 = errors[std::min(errors.size() - 1, size_t(double(errors.size()) * 0.99))];
  return s;
}

}  // namespace softvk::conformance
