// The lean calibration pairs (bench/glsl): hand-written GLSL for one light,
// with no loop and no output the next stage does not read, for the bench
// scenes without textures. `softvk bench` times lavapipe with them as well
// as with the specialized GLSL twins and divides softvk's time by the
// faster of the two: the peer at its best.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "softvk/conformance/lavapipe.hpp"
#include "softvk/scene/plan.hpp"

namespace softvk::bench {

// The module of e.g. "lean_phong.frag"; empty if there is none by that name.
std::span<const uint32_t> leanSpirvModule(std::string_view name);

// Why the plan's frame has no lean pairs, or empty when it has them: one
// light, every object untextured and without vertex colours, in a pair
// that has a lean form (constant, flat, Gouraud without shadows, Phong with
// or without, cel without).
std::string leanUnavailable(const scene::FramePlan& plan);

// The lean modules of a pipeline of such a plan; nullopt for the shadow
// passes' pair, which is lean already.
std::optional<conformance::LavapipeOptions::Modules> leanModules(const scene::FramePlan& plan, const scene::PlanPipeline& pp);

}  // namespace softvk::bench
