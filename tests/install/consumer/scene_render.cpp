// The demo scene through the installed softvk::scene, written as PNG twice:
// with the fragment stages' AVX-512 entries allowed and without. The
// install test compares both, byte for byte, with the in-tree CLI's PNG.
#include <cstdio>
#include <string>

#include <softvk/scene/image_file.hpp>
#include <softvk/scene/plan.hpp>
#include <softvk/scene/scene_file.hpp>

int renderDemo(const std::string& prefix) {
  using namespace softvk;
  const scene::SceneFileResult s = scene::loadSceneArgument("demo");
  if (!s.ok) {
    std::fprintf(stderr, "consumer: %s\n", s.error.c_str());
    return 1;
  }
  const scene::PlanResult plan = scene::buildPlan(s.scene);
  if (!plan.ok) {
    std::fprintf(stderr, "consumer: %s\n", plan.error.c_str());
    return 1;
  }
  for (const bool avx512 : {true, false}) {
    scene::ExecuteOptions eo;
    eo.avx512 = avx512;
    const scene::RenderOutput out = scene::executePlan(plan.plan, eo);
    const std::string path = prefix + (avx512 ? "-avx512.png" : "-avx2.png");
    std::string error;
    if (!out.ok || !scene::writePng(path, out.width, out.height, scene::toRgba8(out.format, out.color, out.width, out.height), &error)) {
      std::fprintf(stderr, "consumer: %s\n", out.ok ? error.c_str() : out.error.c_str());
      return 1;
    }
    std::printf("consumer: wrote %s\n", path.c_str());
  }
  return 0;
}
