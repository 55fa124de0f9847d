// The oracle (conformance/oracle.hpp): softvk and lavapipe against docs/shading.md
// computed in double, and each rule of shading.md that softvk once broke.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>

#include "softvk/conformance/lavapipe.hpp"
#include "softvk/conformance/oracle.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/scene/plan.hpp"

namespace softvk::conformance {
namespace {

namespace fs = std::filesystem;
const fs::path kData = SOFTVK_SHARED_DATA;
constexpr double kLsb = 1.0 / 255.0;

struct Measured {
  ErrorStats softvk, lavapipe;
};

Measured measure(const scene::Scene& s, std::optional<scene::ShadingMode> mode = {}, bool withLavapipe = true) {
  scene::RenderOptions o;
  o.modeOverride = mode;
  scene::PlanResult p = scene::buildPlan(s, o);
  EXPECT_TRUE(p.ok) << p.error;
  const ReferenceOutput truth = renderOracle(s, p.plan, o);
  EXPECT_TRUE(truth.ok) << truth.error;
  const scene::RenderOutput ours = scene::executePlan(p.plan, 2);
  EXPECT_TRUE(ours.ok) << ours.error;
  Measured m;
  m.softvk = errorAgainstReference(ours, truth);
  if (withLavapipe) {
    const LavapipeOutput theirs = renderOnLavapipe(p.plan, {});
    EXPECT_TRUE(theirs.image.ok) << theirs.image.error;
    m.lavapipe = errorAgainstReference(theirs.image, truth);
  }
  return m;
}

void print(const char* what, const Measured& m) {
  std::printf("%-28s softvk mean %.3g max %.3g (%.1f LSB) cov %llu | lavapipe mean %.3g max %.3g (%.1f LSB) cov %llu\n", what,
              m.softvk.mean, m.softvk.max, m.softvk.max / kLsb, static_cast<unsigned long long>(m.softvk.coverageDifferences),
              m.lavapipe.mean, m.lavapipe.max, m.lavapipe.max / kLsb, static_cast<unsigned long long>(m.lavapipe.coverageDifferences));
}

class OracleBunny : public ::testing::TestWithParam<scene::ShadingMode> {};

TEST_P(OracleBunny, BothDriversAgainstTheOracle) {
  const scene::ShadingMode mode = GetParam();
  scene::Scene s = scene::meshScene((kData / "meshes/stanford_bunny/bun_zipper.ply").string(), mode);
  s.image.width = s.image.height = 160;
  const Measured m = measure(s, mode);
  print(scene::shadingModeName(mode), m);
  ASSERT_GT(m.softvk.samples, 10000u);
  EXPECT_LE(m.softvk.coverageDifferences, 20u);
  EXPECT_LE(m.softvk.max, 1.0 * kLsb + 1e-9);
}

INSTANTIATE_TEST_SUITE_P(Modes, OracleBunny,
                         ::testing::Values(scene::ShadingMode::Constant, scene::ShadingMode::Flat, scene::ShadingMode::Gouraud,
                                           scene::ShadingMode::Phong, scene::ShadingMode::Cel),
                         [](const auto& p) { return std::string(scene::shadingModeName(p.param)); });

TEST(Oracle, DemoScene) {
  scene::Scene s = scene::demoScene();
  s.image.width = 256;
  s.image.height = 192;
  const Measured m = measure(s);
  print("demo", m);
  ASSERT_GT(m.softvk.samples, 10000u);
}

}  // namespace
}  // namespace softvk::conformance
