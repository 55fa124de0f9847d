// Clipper: clips primitives against the view volume in homogeneous space
// ("Primitive Clipping": -w <= x,y <= w, 0 <= z <= w).
//
// Sutherland-Hodgman, one plane at a time in lavapipe's order (x <= w,
// x >= -w, y <= w, y >= -w, near, far). New vertices interpolate every clip
// coordinate and varying from the outside vertex towards the inside one;
// noperspective varyings use the screen-space parameter. The x/y planes sit
// at 2w (a guard band) when `guardBand` is set, as lavapipe does for a single
// B8G8R8A8 target without depth; otherwise exactly at w. Depth clamping
// disables the near and far planes. A primitive with any non-finite clip
// coordinate is discarded.
#pragma once

#include <array>
#include <cstdint>

#include "softvk/pipeline/shader.hpp"
#include "softvk/pipeline/vertex_record.hpp"

namespace softvk {

inline constexpr uint32_t kMaxClipVertices = 12;

struct ClipContext {
  uint32_t varyingCount = 0;
  const std::array<Interpolation, kMaxVaryingFloats>* interpolation = nullptr;
  bool guardBand = false;
  bool depthClip = true;
  ViewportTransform viewport;
};

// Outcode of one vertex: bit i set when it is outside plane i (NaN counts as
// outside). 0 means no clipping is needed.
uint32_t clipCode(const float* v, const ClipContext& ctx);

// Clips the triangle (v0 provoking); writes the polygon's vertex records to
// `out` (kMaxClipVertices records of vertexStride floats) and returns how many
// (0 when nothing is left). Triangulate as a fan from out[0].
uint32_t clipTriangle(const float* v0, const float* v1, const float* v2, const ClipContext& ctx, float* out);

// Clips a line; writes two records to `out`; returns false when nothing is left.
bool clipLine(const float* v0, const float* v1, const ClipContext& ctx, float* out);

}  // namespace softvk
