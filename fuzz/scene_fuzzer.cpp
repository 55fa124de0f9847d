// libFuzzer target: the JSON scene-file parser (parseSceneJson) on arbitrary
// text, then the frame-plan builder on whatever parses (meshes from
// generators only: file references resolve into an empty folder).
#include <cstddef>
#include <cstdint>
#include <string>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene_file.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const softvk::scene::SceneFileResult r = softvk::scene::parseSceneJson(text, "fuzz.json", "/nonexistent-softvk-fuzz");
  if (!r.ok) {
    if (r.error.empty()) __builtin_trap();
    return 0;
  }
  // Keep plans small: the fuzzer explores the parser, not big renders.
  const softvk::scene::Scene& s = r.scene;
  if (uint64_t{s.image.width} * s.image.height > 256 * 256) return 0;
  for (const auto& o : s.objects) {
    if (o.mesh.segments > 256 || o.mesh.rings > 256) return 0;
  }
  const softvk::scene::PlanResult p = softvk::scene::buildPlan(s);
  if (!p.ok && p.error.empty()) __builtin_trap();
  return 0;
}
