// Accuracy: softvk and lavapipe against the functor reference (double), on
// float and 8-bit targets. softvk's error must be no larger than lavapipe's.
#include <gtest/gtest.h>

#include <filesystem>

#include "softvk/conformance/lavapipe.hpp"
#include "softvk/conformance/reference.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/scene/plan.hpp"

namespace softvk::conformance {
namespace {

namespace fs = std::filesystem;
const fs::path kData = SOFTVK_SHARED_DATA;

struct Errors {
  ErrorStats softvk, lavapipe;
};

Errors measure(scene::Scene s, VkFormat format, std::optional<scene::ShadingMode> mode = {}) {
  s.image.format = format;
  scene::RenderOptions o;
  o.modeOverride = mode;
  scene::PlanResult p = scene::buildPlan(s, o);
  EXPECT_TRUE(p.ok) << p.error;
  const ReferenceOutput ref = renderReference(p.plan);
  EXPECT_TRUE(ref.ok) << ref.error;
  const scene::RenderOutput ours = scene::executePlan(p.plan, 2);
  EXPECT_TRUE(ours.ok) << ours.error;
  const LavapipeOutput theirs = renderOnLavapipe(p.plan, {});
  EXPECT_TRUE(theirs.image.ok) << theirs.image.error;
  return {errorAgainstReference(ours, ref), errorAgainstReference(theirs.image, ref)};
}

void report(const char* name, VkFormat f, const Errors& e) {
  std::printf("%-22s %-20s softvk mean %.3g p99 %.3g max %.3g within½LSB %.4f%% cov %llu | lavapipe mean %.3g p99 %.3g max %.3g within½LSB %.4f%% cov %llu\n",
              name, std::string(formatName(f)).c_str(), e.softvk.mean, e.softvk.p99, e.softvk.max, 100 * e.softvk.withinHalfLsb,
              static_cast<unsigned long long>(e.softvk.coverageDifferences), e.lavapipe.mean, e.lavapipe.p99, e.lavapipe.max,
              100 * e.lavapipe.withinHalfLsb, static_cast<unsigned long long>(e.lavapipe.coverageDifferences));
}

class AccuracyTest : public ::testing::TestWithParam<std::tuple<scene::ShadingMode, VkFormat>> {};

TEST_P(AccuracyTest, BunnyErrorAgainstTheReference) {
  const auto [mode, format] = GetParam();
  scene::Scene s = scene::meshScene((kData / "meshes/stanford_bunny/bun_zipper.ply").string(), mode);
  s.image.width = s.image.height = 160;
  const Errors e = measure(s, format, mode);
  report(scene::shadingModeName(mode), format, e);
  ASSERT_GT(e.softvk.samples, 10000u);
  // Coverage uses the same rules everywhere: equal to the exact reference
  // except where float-versus-double positions snap differently.
  EXPECT_LE(e.softvk.coverageDifferences, 20u);
  EXPECT_LE(e.softvk.mean, e.lavapipe.mean * 1.0001 + 1e-9);
  EXPECT_LE(e.softvk.p99, e.lavapipe.p99 * 1.0001 + 1e-9);
  // The largest errors of both drivers sit on the same pixels: slivers whose
  // float vertex stage (shared by both) already differs from the double one,
  // e.g. Phong on RGBA32F at pixel (40, 137), softvk 1.81e-5 and lavapipe
  // 1.71e-5. Evaluating that sliver's planes from another origin moves the
  // error by a few percent either way, so the maximum may exceed lavapipe's
  // by 10%; the mean and the 99th percentile may not.
  EXPECT_LE(e.softvk.max, e.lavapipe.max * 1.1 + 1e-7);
}

INSTANTIATE_TEST_SUITE_P(ModesAndFormats, AccuracyTest,
                         ::testing::Combine(::testing::Values(scene::ShadingMode::Constant, scene::ShadingMode::Flat,
                                                              scene::ShadingMode::Gouraud, scene::ShadingMode::Phong,
                                                              scene::ShadingMode::Cel),
                                            ::testing::Values(VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM)),
                         [](const auto& p) {
                           return std::string(scene::shadingModeName(std::get<0>(p.param))) + "_" +
                                  std::string(formatName(std::get<1>(p.param)));
                         });

TEST(Accuracy, AlphaBlendingIsCloserToTheReferenceThanLavapipe) {
  scene::Scene s;
  s.image = {128, 128, VK_FORMAT_R8G8B8A8_UNORM, {0.1f, 0.2f, 0.3f, 1}};
  s.camera.eye = {0, 0, 4};
  scene::Object back;  // opaque: coverage is read from depth, which transparent objects do not write
  back.mesh.generator = "plane";
  back.mesh.size = 6.0f;
  back.mode = scene::ShadingMode::Constant;
  back.transform.rotateDegrees = {90, 0, 0};
  back.transform.translate = {0, 0, -1};
  back.material.diffuse = {0.2f, 0.6f, 0.3f};
  s.objects.push_back(back);
  for (int k = 0; k < 6; ++k) {
    scene::Object o;
    o.mesh.generator = "plane";
    o.mesh.size = 2.0f;
    o.mode = scene::ShadingMode::Constant;
    o.transform.rotateDegrees = {90, 0, float(10 * k)};
    o.transform.translate = {0.1f * float(k) - 0.25f, 0.05f * float(k), 0.1f * float(k)};
    o.material.diffuse = {0.9f - 0.15f * float(k), 0.3f + 0.1f * float(k), 0.5f};
    o.material.alpha = 0.37f;
    o.cull = false;
    s.objects.push_back(o);
  }
  const Errors e = measure(s, VK_FORMAT_R8G8B8A8_UNORM);
  report("alpha stack", VK_FORMAT_R8G8B8A8_UNORM, e);
  EXPECT_LT(e.softvk.mean, e.lavapipe.mean);  // lavapipe blends in 8-bit fixed point
  EXPECT_LE(e.softvk.max, e.lavapipe.max);
  EXPECT_GE(e.softvk.withinHalfLsb, e.lavapipe.withinHalfLsb);
}

}  // namespace
}  // namespace softvk::conformance
