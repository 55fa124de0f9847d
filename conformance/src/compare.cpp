#include "softvk/conformance/compare.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <functional>

#include "softvk/scene/image_file.hpp"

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

// `plan`'s main pass with each draw drawn by the constant pair in the grey
// colourOf(its pipeline), blending off, no lights, no textures; the
// rasterization, depth and stencil state kept. allChannels: every draw
// writes all four channels (a depth-only draw too).
scene::FramePlan constantColourPass(const scene::FramePlan& plan, const std::function<float(const scene::PlanPipeline&)>& colourOf,
                                    bool allChannels) {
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
    const float f = colourOf(pp);
    for (VkPipelineColorBlendAttachmentState& a : pp.info.colorBlendAttachments) {
      a.blendEnable = VK_FALSE;
      if (allChannels) a.colorWriteMask = 0xf;
    }
    if (allChannels && pp.info.colorBlendAttachments.empty()) {
      VkPipelineColorBlendAttachmentState a{};
      a.colorWriteMask = 0xf;
      pp.info.colorBlendAttachments.assign(pp.info.rendering.colorAttachmentFormats.size(), a);
    }
    pp.shaders = scene::ShaderPair::Constant;
    pp.shadows = pp.texCoords = false;
    scene::PlanObject o = plan.objects[d.object];
    o.uniforms.diffuse = {f, f, f, f};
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

// 1 where some channel of `r` is over half its range.
std::vector<uint8_t> litPixels(const scene::RenderOutput& r) {
  const std::vector<uint8_t> rgba = scene::toRgba8(r.format, r.color, r.width, r.height);
  std::vector<uint8_t> out(size_t{r.width} * r.height);
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = (rgba[i * 4] | rgba[i * 4 + 1] | rgba[i * 4 + 2] | rgba[i * 4 + 3]) > 127 ? 1 : 0;
  }
  return out;
}

bool blends(const scene::PlanPipeline& pp) {
  for (const VkPipelineColorBlendAttachmentState& a : pp.info.colorBlendAttachments) {
    if (a.blendEnable) return true;
  }
  return false;
}

}  // namespace

std::vector<uint8_t> blendedPixels(const scene::FramePlan& plan) {
  bool any = false;
  for (const scene::PlanPipeline& pp : plan.pipelines) any = any || blends(pp);
  if (!any || plan.passes.empty()) return {};
  const scene::RenderOutput r =
      scene::executePlan(constantColourPass(plan, [](const scene::PlanPipeline& pp) { return blends(pp) ? 1.0f : 0.0f; }, false), 2);
  if (!r.ok) return {};
  return litPixels(r);
}

scene::FramePlan coveragePlan(const scene::FramePlan& plan) {
  if (plan.passes.empty()) return plan;
  return constantColourPass(plan, [](const scene::PlanPipeline&) { return 1.0f; }, true);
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
  c.softvk = litPixels(ours);
  c.lavapipe = litPixels(theirs.image);
  return c;
}

}  // namespace softvk::conformance
