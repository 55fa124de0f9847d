// The lavapipe driver: a Vulkan 1.3 application that runs a frame plan
// through the real Vulkan loader on Mesa's lavapipe, with the GLSL twins of
// the plan's shaders, specialized to each draw's frame and object
// (docs/conformance.md). Pipeline state is mapped one to one from the plan's
// softvk create-infos. It selects lavapipe explicitly (its ICD manifest
// through VK_DRIVER_FILES, then the CPU device whose driver is llvmpipe) and
// fails with a message saying what to install when it is missing.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <utility>

#include "softvk/scene/plan.hpp"

namespace softvk::conformance {

struct LavapipeOptions {
  bool validation = false;  // run under VK_LAYER_KHRONOS_validation and count its errors
  uint32_t threads = 2;     // LP_NUM_THREADS
  // Benchmarking: the frame's command buffer is recorded once and submitted
  // warmupFrames times untimed, then `frames` times timed (submit to fence
  // wait); image.frameMs has the timed ones.
  uint32_t warmupFrames = 0;
  uint32_t frames = 1;
  // As scene::ExecuteOptions::timedFramesStoreDepth: false records the
  // warm-up and timed frames' main passes with depth/stencil storeOp
  // DONT_CARE and renders the frame once more, storing them, for the output.
  bool timedFramesStoreDepth = true;
  // Benchmark calibration: the SPIR-V (vertex, fragment) to run instead of
  // a pipeline's GLSL twins, or nullopt for the twins.
  using Modules = std::pair<std::span<const uint32_t>, std::span<const uint32_t>>;
  std::function<std::optional<Modules>(const scene::FramePlan&, const scene::PlanPipeline&)> shaders;
};

struct LavapipeOutput {
  scene::RenderOutput image;
  std::string deviceName, driverName, driverInfo;
  uint32_t validationErrors = 0;
  std::string firstValidationError;
};

LavapipeOutput renderOnLavapipe(const scene::FramePlan& plan, const LavapipeOptions& options = {});

}  // namespace softvk::conformance
