#include "softvk/conformance/compare.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "softvk/scene/image_file.hpp"
#include "softvk/scene/shader_pairs.hpp"

namespace softvk::conformance {
namespace {

// Floats as integers in the order of their values (-0 and +0 alike).
int64_t orderedBits(float f) {
  const auto b = std::bit_cast<int32_t>(f);
  return b < 0 ? -int64_t(b & 0x7fffffff) : int64_t(b);
}

void compareUlps(const scene::RenderOutput& a, const scene::RenderOutput& b, Comparison& c) {
  if (a.format != VK_FORMAT_R32G32B32A32_SFLOAT || b.format != VK_FORMAT_R32G32B32A32_SFLOAT ||
      a.color.size() != c.pixels * 16 || b.color.size() != c.pixels * 16) {
    return;
  }
  c.ulpsCompared = true;
  for (uint64_t i = 0; i < c.pixels; ++i) {
    if (!c.pixelCovered[i]) continue;
    float fa[4], fb[4];
    std::memcpy(fa, a.color.data() + i * 16, 16);
    std::memcpy(fb, b.color.data() + i * 16, 16);
    uint64_t worst = 0;
    for (int k = 0; k < 4; ++k) worst = std::max<uint64_t>(worst, uint64_t(std::llabs(orderedBits(fa[k]) - orderedBits(fb[k]))));
    c.maxColourUlps = std::max(c.maxColourUlps, worst);
    c.overOneUlp += worst > 1 ? 1 : 0;
  }
}

}  // namespace

Comparison compareRenders(const scene::RenderOutput& a, const scene::RenderOutput& b, const CoverageImages* coverage) {
  Comparison c;
  if (a.width != b.width || a.height != b.height) return c;
  c.width = a.width;
  c.height = a.height;
  c.pixels = uint64_t{a.width} * a.height;
  const std::vector<uint8_t> pa = scene::toRgba8(a.format, a.color, a.width, a.height);
  const std::vector<uint8_t> pb = scene::toRgba8(b.format, b.color, b.width, b.height);
  c.heatmap.assign(c.pixels * 4, 0);
  c.pixelDifference.assign(c.pixels, 0);
  c.pixelFlags.assign(c.pixels, 0);
  c.stencilCompared = a.stencil.size() == c.pixels && b.stencil.size() == c.pixels;
  c.coverageFromPass = coverage != nullptr && coverage->softvk.size() == c.pixels && coverage->lavapipe.size() == c.pixels;
  c.pixelCovered.assign(c.pixels, 0);
  double sumAbs = 0, sumSq = 0;
  for (uint64_t i = 0; i < c.pixels; ++i) {
    const bool ca = c.coverageFromPass ? coverage->softvk[i] != 0 : i < a.depth.size() && a.depth[i] < 1.0f;
    const bool cb = c.coverageFromPass ? coverage->lavapipe[i] != 0 : i < b.depth.size() && b.depth[i] < 1.0f;
    c.pixelCovered[i] = ca && cb ? 1 : 0;
    uint8_t* h = &c.heatmap[i * 4];
    h[3] = 255;
    if (ca != cb) {
      ++c.coverageMismatches;
      c.pixelFlags[i] |= Comparison::kCoverageMismatch;
      h[0] = 255;
      h[2] = 255;
    }
    if (ca && cb) ++c.coveredBoth;
    if (ca && cb && i < a.depth.size() && i < b.depth.size()) {
      const double dz = std::fabs(double(a.depth[i]) - double(b.depth[i]));
      c.maxDepthDifference = std::max(c.maxDepthDifference, dz);
      const auto ua = std::bit_cast<int32_t>(a.depth[i]), ub = std::bit_cast<int32_t>(b.depth[i]);
      if (std::abs(int64_t{ua} - ub) > 1) {
        ++c.depthUlpsOverOne;
        c.pixelFlags[i] |= Comparison::kDepthOverOneUlp;
      }
    }
    int maxd = 0;
    for (int k = 0; k < 4; ++k) {
      const int d = std::abs(int(pa[i * 4 + k]) - int(pb[i * 4 + k]));
      maxd = std::max(maxd, d);
      sumAbs += d;
      if (k < 3) sumSq += double(d) * d;
    }
    if (c.stencilCompared && a.stencil[i] != b.stencil[i]) {
      ++c.stencilMismatches;
      c.pixelFlags[i] |= Comparison::kStencilMismatch;
      h[0] = h[1] = 255;  // yellow: stencil differs
    }
    c.pixelDifference[i] = uint8_t(maxd);
    ++c.histogram[size_t(maxd)];
    c.maxDifference = std::max(c.maxDifference, double(maxd));
    if (maxd == 0) ++c.identical;
    if (maxd > 1 && ca && cb) ++c.overOneLsb;
    if (ca == cb && maxd > 0) {  // blue (1 LSB) to red (>= 16 LSB)
      const double t = std::min(1.0, std::log2(double(maxd)) / 4.0);
      h[0] = uint8_t(64 + 191 * t);
      h[1] = uint8_t(64 * (1 - t));
      h[2] = uint8_t(255 * (1 - t));
    }
  }
  c.meanDifference = c.pixels ? sumAbs / (4.0 * double(c.pixels)) : 0;
  const double mse = c.pixels ? sumSq / (3.0 * double(c.pixels)) : 0;
  c.psnr = mse > 0 ? 10.0 * std::log10(255.0 * 255.0 / mse) : 999.0;
  compareUlps(a, b, c);
  return c;
}

namespace {

// `plan`'s main pass with each draw drawn by the constant pair in the
// colour colourOf(draw), no lights, no textures; the rasterization, depth
// and stencil state kept. A draw that writes colour writes all four
// channels (allChannels: every draw does, a depth-only one too). Blended
// draws blend with MAX (maxBlended) or not at all.
scene::FramePlan constantColourPass(const scene::FramePlan& plan, const std::function<Vec4<float>(const scene::PlanDraw&)>& colourOf,
                                    bool allChannels, bool maxBlended) {
  scene::FramePlan p;
  p.image = plan.image;
  p.image.clear = {0, 0, 0, 0};
  p.depthFormat = plan.depthFormat;
  p.frame = plan.frame;
  p.frame.params.x = 0;  // no lights: nothing reads a shadow map
  scene::PlanPass pass = plan.passes.back();
  pass.clear = {0, 0, 0, 0};
  for (scene::PlanDraw& d : pass.draws) {
    scene::PlanPipeline pp = plan.pipelines[d.pipeline];
    for (VkPipelineColorBlendAttachmentState& a : pp.info.colorBlendAttachments) {
      const bool max = maxBlended && a.blendEnable;
      a.blendEnable = max;
      a.srcColorBlendFactor = a.dstColorBlendFactor = a.srcAlphaBlendFactor = a.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      a.colorBlendOp = a.alphaBlendOp = VK_BLEND_OP_MAX;
      if (allChannels || a.colorWriteMask != 0) a.colorWriteMask = 0xf;
    }
    if (allChannels && pp.info.colorBlendAttachments.empty()) {
      VkPipelineColorBlendAttachmentState a{};
      a.colorWriteMask = 0xf;
      pp.info.colorBlendAttachments.assign(pp.info.rendering.colorAttachmentFormats.size(), a);
    }
    pp.shaders = scene::ShaderPair::Constant;
    pp.shadows = pp.texCoords = false;
    scene::PlanObject o = plan.objects[d.object];
    o.uniforms.diffuse = colourOf(d);
    o.uniforms.params = {0, 0, 0, 0};
    o.textures = {-1, -1};
    p.objects.push_back(std::move(o));
    p.pipelines.push_back(std::move(pp));
    d = {static_cast<uint32_t>(p.objects.size() - 1), static_cast<uint32_t>(p.pipelines.size() - 1)};
  }
  p.passes = {pass};
  p.triangles = plan.triangles;
  return p;
}

// Per pixel, the channels of `r` over half their range, as bits 0..3.
std::vector<uint8_t> litChannels(const scene::RenderOutput& r) {
  const std::vector<uint8_t> rgba = scene::toRgba8(r.format, r.color, r.width, r.height);
  std::vector<uint8_t> out(size_t{r.width} * r.height);
  for (size_t i = 0; i < out.size(); ++i) {
    for (size_t c = 0; c < 4; ++c) out[i] |= rgba[i * 4 + c] > 127 ? uint8_t(1u << c) : uint8_t(0);
  }
  return out;
}

bool unorm8(VkFormat f) {
  return f == VK_FORMAT_R8G8B8A8_UNORM || f == VK_FORMAT_B8G8R8A8_UNORM || f == VK_FORMAT_R8G8B8A8_SRGB || f == VK_FORMAT_B8G8R8A8_SRGB;
}

}  // namespace

uint16_t frameFeatures(const scene::FramePlan& plan) {
  uint16_t f = 0;
  if (unorm8(plan.image.format)) f |= kFeatureUnorm8;
  if (plan.depthFormat == VK_FORMAT_D24_UNORM_S8_UINT) f |= kFeatureD24;
  return f;
}

uint16_t drawFeatures(const scene::FramePlan& plan, const scene::PlanDraw& d) {
  const scene::PlanPipeline& p = plan.pipelines[d.pipeline];
  uint16_t f = 0;
  for (const VkPipelineColorBlendAttachmentState& a : p.info.colorBlendAttachments) {
    if (a.blendEnable && unorm8(plan.image.format)) f |= kFeatureBlend;
  }
  if (scene::shaderPairInfo(p.shaders).lights) f |= kFeatureLighting;
  if (scene::shaderPairInfo(p.shaders).bands) f |= kFeatureCel;
  if (p.shadows && p.shaders != scene::ShaderPair::Shadow) f |= kFeatureShadows;
  for (int t : plan.objects[d.object].textures) {
    if (t < 0 || size_t(t) >= plan.textures.size()) continue;
    const scene::PlanTexture& tex = plan.textures[size_t(t)];
    if (tex.sampler.magFilter == VK_FILTER_LINEAR || tex.sampler.minFilter == VK_FILTER_LINEAR) f |= kFeatureLinearFilter;
    if (tex.sampler.mipmapMode == VK_SAMPLER_MIPMAP_MODE_LINEAR && tex.image.levels.size() > 1) f |= kFeatureMipmaps;
    if (tex.image.format == VK_FORMAT_R8G8B8A8_SRGB) f |= kFeatureSrgbTexture;
  }
  return f;
}

std::vector<uint16_t> featurePixels(const scene::FramePlan& plan) {
  if (plan.passes.empty()) return {};
  std::vector<uint16_t> out;
  for (uint32_t group = 0; group < 2; ++group) {  // four feature bits per pass, one per channel
    auto colourOf = [&](const scene::PlanDraw& d) {
      const uint16_t bits = uint16_t(drawFeatures(plan, d) >> (4 * group));
      return Vec4<float>{bits & 1 ? 1.0f : 0.0f, bits & 2 ? 1.0f : 0.0f, bits & 4 ? 1.0f : 0.0f, bits & 8 ? 1.0f : 0.0f};
    };
    scene::FramePlan p = constantColourPass(plan, colourOf, false, true);
    p.image.format = VK_FORMAT_R8G8B8A8_UNORM;
    for (scene::PlanPipeline& pp : p.pipelines) pp.info.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
    const scene::RenderOutput r = scene::executePlan(p, 2);
    if (!r.ok) return {};
    const std::vector<uint8_t> lit = litChannels(r);
    out.resize(lit.size(), frameFeatures(plan));
    for (size_t i = 0; i < lit.size(); ++i) out[i] |= uint16_t(lit[i] << (4 * group));
  }
  return out;
}

scene::FramePlan coveragePlan(const scene::FramePlan& plan) {
  if (plan.passes.empty()) return plan;
  return constantColourPass(plan, [](const scene::PlanDraw&) { return Vec4<float>{1, 1, 1, 1}; }, true, false);
}

CoverageImages renderCoverage(const scene::FramePlan& plan, const LavapipeOptions& options) {
  CoverageImages c;
  if (plan.passes.empty()) return c;
  const scene::FramePlan p = coveragePlan(plan);
  const scene::RenderOutput ours = scene::executePlan(p, options.threads);
  if (!ours.ok) {
    c.error = "softvk's coverage pass: " + ours.error;
    return c;
  }
  LavapipeOptions o = options;
  o.warmupFrames = 0;
  o.frames = 1;
  const LavapipeOutput theirs = renderOnLavapipe(p, o);
  if (!theirs.image.ok) {
    c.error = "lavapipe's coverage pass: " + theirs.image.error;
    return c;
  }
  c.validationErrors = theirs.validationErrors;
  c.softvk = litChannels(ours);
  c.lavapipe = litChannels(theirs.image);
  for (auto* image : {&c.softvk, &c.lavapipe}) {
    for (uint8_t& v : *image) v = v != 0 ? 1 : 0;
  }
  return c;
}

}  // namespace softvk::conformance
