// The accuracy reference: a frame plan rendered with the same functor
// shaders instantiated on double (fragments on Lanes<double, 4> quads, so
// derivatives exist), through a plain scalar rasterizer with the same rules
// as softvk and lavapipe (pixel centres, snapping to 1/256 pixel with ties to
// even, int64 edge functions, the top-left rule), but everything else exact:
// clipping, the viewport, perspective-correct barycentrics from the unsnapped
// positions, depth and blending in double; each store rounds exactly to the
// target's format (so an 8-bit target's next blend reads the stored value,
// as Vulkan's does). It is slow and obviously
// correct: a test oracle, not a product path. Texture and shadow-map reads go
// through the float sampler (the one softvk uses).
#pragma once

#include "softvk/scene/plan.hpp"

namespace softvk::conformance {

struct ReferenceOutput {
  bool ok = false;
  std::string error;
  uint32_t width = 0, height = 0;
  std::vector<double> color;  // RGBA per pixel, unclamped (targets are float), row 0 at the top
  std::vector<double> depth;  // 1.0 where nothing was drawn
  std::vector<uint8_t> covered;  // 1 where a fragment passed the depth test
  std::vector<uint8_t> atThreshold;  // the oracle's, with OracleOptions::thresholdPixels
};

ReferenceOutput renderReference(const scene::FramePlan& plan);

// Error of an image (as float RGBA or decoded 8-bit) against the reference.
struct ErrorStats {
  double mean = 0, p99 = 0, max = 0;   // absolute error per channel, in [0,1] units
  double withinHalfLsb = 0;            // share of channel values within 0.5/255 of the reference
  uint64_t coverageDifferences = 0;    // pixels covered by one and not the other
  uint64_t samples = 0;                // channel values compared (pixels covered by both × 4; see errorAgainstReference)
};

// Compares `image` (any format; decoded to float) and its depth with the reference.
ErrorStats errorAgainstReference(const scene::RenderOutput& image, const ReferenceOutput& ref);

}  // namespace softvk::conformance
