// Comparing two renders of one scene (softvk and lavapipe): coverage,
// colour and depth statistics, and a difference heatmap.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "softvk/conformance/lavapipe.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene.hpp"

namespace softvk::conformance {

struct Comparison {
  uint32_t width = 0, height = 0;
  uint64_t pixels = 0;
  // Covered: where a fragment passed the per-fragment tests in the driver's
  // coverage pass (coverageFromPass), else where its depth is below 1.
  bool coverageFromPass = false;
  uint64_t coveredBoth = 0;         // covered in both
  uint64_t coverageMismatches = 0;  // covered by one and not the other
  uint64_t identical = 0;           // all four 8-bit channels equal (over all pixels)
  uint64_t overOneLsb = 0;          // some channel differs by more than 1 LSB
  std::array<uint64_t, 256> histogram{};  // max channel difference per pixel, in 8-bit steps
  double maxDifference = 0;         // in 8-bit steps
  double meanDifference = 0;        // mean of the per-channel absolute differences (8-bit steps)
  double psnr = 0;                  // dB over RGB (infinite when equal: reported as 999)
  double maxDepthDifference = 0;    // where both cover
  uint64_t depthUlpsOverOne = 0;    // pixels covered by both whose depths differ by more than 1 ULP
  bool stencilCompared = false;     // both renders carry a stencil aspect
  uint64_t stencilMismatches = 0;   // pixels whose stencil values differ (over all pixels)
  // Both renders R32G32B32A32_SFLOAT: colour channels also compared in float
  // ULPs (the distance between the bit patterns as ordered integers), where
  // both cover, so differences below one 8-bit step show.
  bool ulpsCompared = false;
  uint64_t maxColourUlps = 0;
  uint64_t overOneUlp = 0;          // pixels covered by both with a channel more than 1 ULP apart
  std::vector<uint8_t> heatmap;     // RGBA8: black equal, blue..red growing difference, magenta coverage mismatch
  // Per pixel: the max channel difference (8-bit steps, clamped to 255) and
  // the mismatch kinds below, for attributing each mismatch to a rule.
  std::vector<uint8_t> pixelDifference;
  std::vector<uint8_t> pixelFlags;
  // Per pixel, when the caller set it (featurePixels): the Feature bits of
  // the draw that wrote it last (and, blended, of what shows through); a
  // rule listed under features explains only pixels with one of them.
  std::vector<uint16_t> pixelFeatures;
  std::vector<uint8_t> pixelCovered;  // 1 where both cover
  // Per pixel, when the caller set it (the oracle's atThreshold): 1 where
  // the shading compared a quantity with a threshold it lies at; the
  // at-threshold rules explain only those.
  std::vector<uint8_t> pixelAtThreshold;
  static constexpr uint8_t kCoverageMismatch = 1, kDepthOverOneUlp = 2, kStencilMismatch = 4;

  double identicalShare() const { return pixels ? double(identical) / double(pixels) : 1.0; }
  double withinOneLsbShareOfCovered() const {
    return coveredBoth ? 1.0 - double(overOneLsb) / double(coveredBoth) : 1.0;
  }
};

// Each driver's coverage of a plan's image: 1 where some fragment of the
// main pass passed the per-fragment tests (scissor, depth, stencil),
// whether or not it wrote colour or depth, so lines, depth-only draws and
// scenes that write no depth have their coverage checked too.
struct CoverageImages {
  std::vector<uint8_t> softvk, lavapipe;  // empty when the plan has no pass
  uint32_t validationErrors = 0;          // lavapipe's, under options.validation
  std::string error;
};

// The coverage pass of `plan`: its main pass with every draw drawn by the
// constant pair in white, blending off and all channels written, the
// rasterization, depth and stencil state kept.
scene::FramePlan coveragePlan(const scene::FramePlan& plan);
CoverageImages renderCoverage(const scene::FramePlan& plan, const LavapipeOptions& options = {});

// Both images must have the same size; colours are compared as 8-bit RGBA
// (float formats are quantized first), and float targets also in ULPs.
// With `coverage` (a = softvk, b = lavapipe) coverage comes from it, else
// from depth < 1.
Comparison compareRenders(const scene::RenderOutput& a, const scene::RenderOutput& b, const CoverageImages* coverage = nullptr);

// The plan features that accepted differences name in brackets, as bits.
enum Feature : uint16_t {
  kFeatureBlend = 1 << 0,          // [blend]: blending on an 8-bit UNORM or sRGB target
  kFeatureLinearFilter = 1 << 1,   // [linear-filter]: a texture filtered linearly
  kFeatureMipmaps = 1 << 2,        // [mipmaps]: linear between mip levels
  kFeatureSrgbTexture = 1 << 3,    // [srgb-texture]
  kFeatureLighting = 1 << 4,       // [lighting]: a shader pair that lights
  kFeatureCel = 1 << 5,            // [cel]
  kFeatureShadows = 1 << 6,        // [shadows]: shadow-map lookups in the colour pass
  kFeatureUnorm8 = 1 << 8,         // [unorm8]: the image is 8-bit UNORM or sRGB (every pixel)
  kFeatureD24 = 1 << 9,            // [d24]: the main depth is D24 (every pixel)
};
struct FeatureName {
  uint16_t bit;
  const char* name;
};
inline constexpr FeatureName kFeatureNames[] = {
    {kFeatureBlend, "[blend]"},         {kFeatureLinearFilter, "[linear-filter]"}, {kFeatureMipmaps, "[mipmaps]"},
    {kFeatureSrgbTexture, "[srgb-texture]"}, {kFeatureUnorm8, "[unorm8]"},     {kFeatureD24, "[d24]"},
    {kFeatureLighting, "[lighting]"},   {kFeatureCel, "[cel]"},                    {kFeatureShadows, "[shadows]"}};

// The features of the whole frame (its image and depth formats), and of one
// draw of its main pass (with the frame's).
uint16_t frameFeatures(const scene::FramePlan& plan);
uint16_t drawFeatures(const scene::FramePlan& plan, const scene::PlanDraw& draw);

// Per pixel of `plan`'s image, the features of the draw that wrote it last,
// ORed with those of what a blended draw shows through, and the frame's:
// the main pass drawn twice more on softvk, each draw in a colour whose
// channels are four of its feature bits, blended draws with MAX, the write
// masks and the depth state kept. Empty when the plan has no pass.
std::vector<uint16_t> featurePixels(const scene::FramePlan& plan);

}  // namespace softvk::conformance
