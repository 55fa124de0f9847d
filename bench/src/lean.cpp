// The lean calibration pairs (lean.hpp).
#include "lean.hpp"

#include "softvk/scene/shader_pairs.hpp"

namespace softvk::bench {
namespace {

using scene::ShaderPair;

// The pair's lean (vertex, fragment) module names, or nulls when it has none.
std::pair<const char*, const char*> leanNames(const scene::PlanPipeline& pp) {
  switch (pp.shaders) {
    case ShaderPair::Constant:
    case ShaderPair::Unlit: return {"lean_position.vert", "lean_flat_color.frag"};
    case ShaderPair::Flat: return pp.shadows ? std::pair<const char*, const char*>{} : std::pair{"lean_flat.vert", "lean_flat_color.frag"};
    case ShaderPair::Gouraud: return pp.shadows ? std::pair<const char*, const char*>{} : std::pair{"lean_gouraud.vert", "lean_color.frag"};
    case ShaderPair::Phong: return {"lean_surface.vert", pp.shadows ? "lean_phong_shadow.frag" : "lean_phong.frag"};
    case ShaderPair::Cel: return pp.shadows ? std::pair<const char*, const char*>{} : std::pair{"lean_surface.vert", "lean_cel.frag"};
    default: return {};
  }
}

// Whether vertex colours change nothing: off, or every vertex white.
bool colorsInert(const scene::PlanObject& o) {
  if (o.uniforms.params.x == 0.0f) return true;
  for (const scene::PlanVertex& v : o.vertices) {
    if (v.color[0] != 1.0f || v.color[1] != 1.0f || v.color[2] != 1.0f || v.color[3] != 1.0f) return false;
  }
  return true;
}

}  // namespace

std::string leanUnavailable(const scene::FramePlan& plan) {
  for (const scene::PlanPass& pass : plan.passes) {
    if (pass.shadowPass) continue;
    for (const scene::PlanDraw& d : pass.draws) {
      const scene::PlanPipeline& pp = plan.pipelines[d.pipeline];
      const scene::PlanObject& o = plan.objects[d.object];
      if (o.uniforms.params.y != 0.0f || o.uniforms.params.z != 0.0f) return "textures";
      if (!colorsInert(o)) return "vertex colours";
      if (leanNames(pp).first == nullptr) return std::string("no lean form of ") + scene::shaderPairInfo(pp.shaders).name;
      if (!scene::shaderPairInfo(pp.shaders).lights) continue;
      if (plan.frame.params.x != 1.0f) return "not one light";
      if (pp.shadows != (plan.frame.lights[0].attenuation.w != 0.0f)) return "shadows on some objects only";
    }
  }
  return {};
}

std::optional<conformance::LavapipeOptions::Modules> leanModules(const scene::FramePlan&, const scene::PlanPipeline& pp) {
  if (pp.shaders == ShaderPair::Shadow) return std::nullopt;
  const auto [vs, fs] = leanNames(pp);
  if (vs == nullptr) return std::nullopt;
  return conformance::LavapipeOptions::Modules{leanSpirvModule(vs), leanSpirvModule(fs)};
}

}  // namespace softvk::bench
