// The GLSL twins (shaders/glsl/), compiled to SPIR-V at build time.
#pragma once

#include <cstdint>
#include <span>
#include <string_view>

namespace softvk::conformance {

// The module of e.g. "phong.frag"; empty if there is none by that name.
std::span<const uint32_t> spirvModule(std::string_view name);

}  // namespace softvk::conformance
