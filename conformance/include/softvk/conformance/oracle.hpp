// The oracle: a scene rendered in double from docs/shading.md alone. It
// shares no code with what it judges: it calls neither the functor shaders
// nor the float sampler, and takes from the frame plan only its inputs (the
// meshes' vertices and the textures' decoded base levels). It computes
// itself, in double: the model, normal, camera and light matrices; per-mode
// lighting (flat at the centroid, Gouraud per vertex, Phong and cel per
// fragment); its own shadow maps and their lookups (nearest or 2×2 PCF);
// its own mip chains and sampling (filters, exact LOD from the quad's
// derivatives, every address mode, sRGB decode); texture stages, alpha,
// blending and the draw order. Coverage follows the same rules as the
// drivers (raster_rules.hpp), from double positions. Slow and plain: a test
// oracle, not a product path.
//
// Not covered: wireframe and hidden-line objects (lines), stencil.
#pragma once

#include "softvk/conformance/reference.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene.hpp"

namespace softvk::conformance {

// Renders `scene` as planned by buildPlan(scene, options) into `plan`, whose
// main pass format it takes (the image format may be changed in `plan`).
// The output is compared with errorAgainstReference like the functor
// reference's.
// exactShadows: shadow visibility by casting a ray from the shaded point to
// the light against every caster's triangles, instead of shading.md §5's
// shadow map (for testing that the map and its bias show no acne).
// thresholdPixels: also mark, in ReferenceOutput::atThreshold, the pixels
// whose last fragment (or one a blend shows through) compared a quantity
// with a threshold it lies within `margins` of: a cel band or edge
// (shading.md §3), a shadow-map depth, or a nearest lookup beside a texel
// edge whose neighbour decides otherwise (§5). Two float evaluations of
// such a quantity, each within the margin of the exact one, can fall on
// either side; anywhere else they cannot.
struct ThresholdMargins {
  double cel = 1e-4;           // N·L, R·V and V·N (unit vectors)
  double shadowDepth = 1e-5;   // the light's depth against the stored depth
  double shadowTexels = 1e-2;  // lookup coordinates, in texels
};
struct OracleOptions {
  bool exactShadows = false;
  bool thresholdPixels = false;
  ThresholdMargins margins;
};
ReferenceOutput renderOracle(const scene::Scene& scene, const scene::FramePlan& plan, const scene::RenderOptions& options = {},
                             const OracleOptions& oracle = {});

// The oracle's atThreshold pixels for `scene` (empty when it cannot render
// the scene: lines, stencil, a D24 main pass), for Comparison::pixelAtThreshold.
std::vector<uint8_t> thresholdPixels(const scene::Scene& scene, const scene::FramePlan& plan, const scene::RenderOptions& options = {});

}  // namespace softvk::conformance
