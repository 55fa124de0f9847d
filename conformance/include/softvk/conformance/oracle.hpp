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
struct OracleOptions {
  bool exactShadows = false;
};
ReferenceOutput renderOracle(const scene::Scene& scene, const scene::FramePlan& plan, const scene::RenderOptions& options = {},
                             const OracleOptions& oracle = {});

}  // namespace softvk::conformance
