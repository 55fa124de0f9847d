// Comparing two renders of one scene (softvk and lavapipe): coverage,
// colour and depth statistics, and a difference heatmap.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene.hpp"

namespace softvk::conformance {

struct Comparison {
  uint32_t width = 0, height = 0;
  uint64_t pixels = 0;
  uint64_t coveredBoth = 0;         // depth < 1 in both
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
  // Per pixel, when the caller set it (blendedPixels): 1 where the final
  // colour came from a blended draw; the [blend] rules explain only those.
  std::vector<uint8_t> pixelBlended;
  static constexpr uint8_t kCoverageMismatch = 1, kDepthOverOneUlp = 2, kStencilMismatch = 4;

  double identicalShare() const { return pixels ? double(identical) / double(pixels) : 1.0; }
  double withinOneLsbShareOfCovered() const {
    return coveredBoth ? 1.0 - double(overOneLsb) / double(coveredBoth) : 1.0;
  }
};

// Both images must have the same size; colours are compared as 8-bit RGBA
// (float formats are quantized first), and float targets also in ULPs.
Comparison compareRenders(const scene::RenderOutput& a, const scene::RenderOutput& b);

// Which pixels of `plan`'s image a blended draw wrote last, in some
// channel: the main pass drawn on softvk with each draw's colour replaced
// by 1 (blended) or 0 in every channel, blending off, the write masks and
// the depth state kept. Empty when the plan blends nothing.
std::vector<uint8_t> blendedPixels(const scene::FramePlan& plan);

}  // namespace softvk::conformance
