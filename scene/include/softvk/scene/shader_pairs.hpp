// The shader pairs and the shading modes, one table entry each, which every
// consumer reads: the planner (mode -> pair), softvk's renderer and the
// functor reference (visitShaderPair), the lavapipe executor (the GLSL
// twins), the attribution of differences (lights, bands) and the CLI's
// help (shadingModeList).
//
// A new shading mode touches its functors (shaders/include/softvk/shaders/),
// its GLSL twins (shaders/glsl/) and this file: a ShaderPair value and
// entry, a ShadingMode value (scene.hpp) and entry, and its case in
// visitShaderPair. The oracle (conformance/src/oracle.cpp) is written from
// docs/shading.md separately, on purpose, and needs the new mode's rule.
#pragma once

#include <string>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene.hpp"
#include "softvk/shaders/shading.hpp"

namespace softvk::scene {

struct ShaderPairInfo {
  ShaderPair pair;
  const char* name;
  const char* vertexTwin;    // GLSL twins in shaders/glsl/, compiled to SPIR-V under these names
  const char* fragmentTwin;
  // Twins for frames where no light casts shadows (compact varyings, the
  // same image), or null when the pair has one form.
  const char* unshadowedVertexTwin;
  const char* unshadowedFragmentTwin;
  bool lights;  // evaluates lighting (docs/shading.md §2)
  bool bands;   // compares lighting with thresholds (cel's bands, §3)
};

inline constexpr ShaderPairInfo kShaderPairs[] = {
    {ShaderPair::Unlit, "unlit", "surface.vert", "unlit.frag", nullptr, nullptr, false, false},
    {ShaderPair::Constant, "constant", "constant.vert", "flat.frag", nullptr, nullptr, false, false},
    {ShaderPair::Flat, "flat", "flat.vert", "flat.frag", nullptr, nullptr, true, false},
    {ShaderPair::Gouraud, "gouraud", "gouraud.vert", "gouraud.frag", "gouraud_unshadowed.vert", "gouraud_unshadowed.frag", true, false},
    {ShaderPair::Phong, "phong", "surface.vert", "phong.frag", nullptr, nullptr, true, false},
    {ShaderPair::Cel, "cel", "surface.vert", "cel.frag", nullptr, nullptr, true, true},
    {ShaderPair::Shadow, "shadow", "shadow.vert", "shadow.frag", nullptr, nullptr, false, false},
};

inline const ShaderPairInfo& shaderPairInfo(ShaderPair p) {
  for (const ShaderPairInfo& i : kShaderPairs) {
    if (i.pair == p) return i;
  }
  return kShaderPairs[0];
}

struct ShadingModeInfo {
  ShadingMode mode;
  const char* name;
  ShaderPair pair;  // of its colour pass (wireframe and hidden-line draw lines, unlit)
};

inline constexpr ShadingModeInfo kShadingModes[] = {
    {ShadingMode::Wireframe, "wireframe", ShaderPair::Unlit}, {ShadingMode::HiddenLine, "hidden-line", ShaderPair::Unlit},
    {ShadingMode::Constant, "constant", ShaderPair::Constant}, {ShadingMode::Flat, "flat", ShaderPair::Flat},
    {ShadingMode::Gouraud, "gouraud", ShaderPair::Gouraud},   {ShadingMode::Phong, "phong", ShaderPair::Phong},
    {ShadingMode::Cel, "cel", ShaderPair::Cel}};

inline const ShadingModeInfo& shadingModeInfo(ShadingMode m) {
  for (const ShadingModeInfo& i : kShadingModes) {
    if (i.mode == m) return i;
  }
  return kShadingModes[0];
}

// "wireframe, hidden-line, …": the modes' names, for help and error texts.
inline std::string shadingModeList() {
  std::string s;
  for (const ShadingModeInfo& i : kShadingModes) s += (s.empty() ? "" : ", ") + std::string(i.name);
  return s;
}

// Calls f(texturedVS, untexturedVS, fs) with the functors of `pp`'s pair
// (the untextured vertex stage gives the same image for materials without
// texture stages); Gouraud's unshadowed varyings when no light of the frame
// casts shadows. The shadow pair has one vertex stage, passed twice.
template <class F>
decltype(auto) visitShaderPair(const PlanPipeline& pp, bool anyShadowingLight, F&& f) {
  using namespace shaders;
  switch (pp.shaders) {
    case ShaderPair::Unlit: return f(SurfaceVS{}, SurfaceUntexturedVS{}, UnlitFS{});
    case ShaderPair::Constant: return f(ConstantVS{}, ConstantUntexturedVS{}, FlatFS{});
    case ShaderPair::Flat: return f(FlatVS{pp.shadows}, FlatUntexturedVS{pp.shadows}, FlatFS{});
    case ShaderPair::Gouraud:
      if (!anyShadowingLight) return f(GouraudUnshadowedVS{}, GouraudUnshadowedUntexturedVS{}, GouraudFS{pp.shadows});
      return f(GouraudVS{}, GouraudUntexturedVS{}, GouraudFS{pp.shadows});
    case ShaderPair::Phong: return f(SurfaceVS{}, SurfaceUntexturedVS{}, PhongFS{pp.shadows});
    case ShaderPair::Cel: return f(SurfaceVS{}, SurfaceUntexturedVS{}, CelFS{pp.shadows});
    case ShaderPair::Shadow: break;
  }
  return f(ShadowVS{}, ShadowVS{}, ShadowFS{});
}

}  // namespace softvk::scene
