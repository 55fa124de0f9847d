#include "softvk/conformance/compare.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdlib>
#include <cstring>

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
    if (!(i < a.depth.size() && a.depth[i] < 1.0f && i < b.depth.size() && b.depth[i] < 1.0f)) continue;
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

Comparison compareRenders(const scene::RenderOutput& a, const scene::RenderOutput& b) {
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
  double sumAbs = 0, sumSq = 0;
  for (uint64_t i = 0; i < c.pixels; ++i) {
    const bool ca = i < a.depth.size() && a.depth[i] < 1.0f, cb = i < b.depth.size() && b.depth[i] < 1.0f;
    uint8_t* h = &c.heatmap[i * 4];
    h[3] = 255;
    if (ca != cb) {
      ++c.coverageMismatches;
      c.pixelFlags[i] |= Comparison::kCoverageMismatch;
      h[0] = 255;
      h[2] = 255;
    }
    if (ca && cb) {
      ++c.coveredBoth;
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

std::vector<uint8_t> blendedPixels(const scene::FramePlan& plan) {
  bool any = false;
  for (const scene::PlanPipeline& pp : plan.pipelines) {
    for (const VkPipelineColorBlendAttachmentState& a : pp.info.colorBlendAttachments) any = any || a.blendEnable;
  }
  if (!any || plan.passes.empty()) return {};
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
    bool blended = false;
    for (VkPipelineColorBlendAttachmentState& a : pp.info.colorBlendAttachments) {
      blended = blended || a.blendEnable;
      a.blendEnable = VK_FALSE;
    }
    pp.shaders = scene::ShaderPair::Constant;
    pp.shadows = pp.texCoords = false;
    scene::PlanObject o = plan.objects[d.object];
    const float f = blended ? 1.0f : 0.0f;  // in every channel the draw writes
    o.uniforms.diffuse = {f, f, f, f};
    o.uniforms.params = {0, 0, 0, 0};
    o.textures = {-1, -1};
    p.objects.push_back(std::move(o));
    p.pipelines.push_back(std::move(pp));
    d = {static_cast<uint32_t>(p.objects.size() - 1), static_cast<uint32_t>(p.pipelines.size() - 1)};
  }
  p.passes = {pass};
  const scene::RenderOutput r = scene::executePlan(p, 2);
  if (!r.ok) return {};
  const std::vector<uint8_t> rgba = scene::toRgba8(r.format, r.color, r.width, r.height);
  std::vector<uint8_t> out(size_t{r.width} * r.height);
  for (size_t i = 0; i < out.size(); ++i) {
    out[i] = (rgba[i * 4] | rgba[i * 4 + 1] | rgba[i * 4 + 2] | rgba[i * 4 + 3]) > 127 ? 1 : 0;
  }
  return out;
}

}  // namespace softvk::conformance
