// Mutation testing: planted bugs that a build with -DSOFTVK_MUTANTS=ON can
// switch on at run time (SOFTVK_MUTANT=name), one at a time, so that
// scripts/mutate can check that the test suites notice each. In every other
// build on() is a constant false and the mutants compile away.
#pragma once

#include <cstdint>

namespace softvk::mutation {

// The values are also the GLSL twins' MUTANT specialization constant
// (shaders/glsl/common.glsl): keep them stable.
enum class Mutant : int32_t {
  None = 0,
  TopLeftRule = 1,         // the bottom edges inclusive instead of the top ones
  SnapTruncates = 2,       // snapping to 1/256 pixel truncates instead of rounding to even
  FrontFaceFlipped = 3,    // culling compares the winding with the other front face
  ClipOtherEndpoint = 4,   // the clipper interpolates varyings from the wrong endpoint
  SpecularGatedByNL = 5,   // specular only where N·L > 0 (C++ only)
  CelEdgeThreshold = 6,    // cel's edge at V·N < 0.25 instead of 0.3, in both twins
  GouraudClampLate = 7,    // Gouraud clamps after interpolation, in both twins
  PerspectiveOff = 8,      // the first smooth varying interpolated without perspective
  ShadowTexelOff = 9,      // the shadow lookup one texel (of a 1024 map) to the right (C++ only)
  LodBiasUp = 10,          // λ + 0.1
  LodBiasDown = 11,        // λ − 0.1
  SrgbEncodeOff = 12,      // sRGB stores write the linear value
  BlendFactorSwapped = 13, // ONE_MINUS_SRC_ALPHA taken as ONE_MINUS_DST_ALPHA
  DepthCompareSwapped = 14,  // LESS taken as LESS_OR_EQUAL and the reverse
  D24Truncates = 15,       // D24 depth stored truncated instead of rounded
  Count
};

const char* name(Mutant m);

#if defined(SOFTVK_MUTANTS)
// The mutant named by SOFTVK_MUTANT (read once); an unknown name aborts.
Mutant active();
inline bool on(Mutant m) { return active() == m; }
inline constexpr bool kBuilt = true;
#else
constexpr Mutant active() { return Mutant::None; }
constexpr bool on(Mutant) { return false; }
inline constexpr bool kBuilt = false;
#endif

}  // namespace softvk::mutation
