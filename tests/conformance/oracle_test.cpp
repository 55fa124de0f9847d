// The oracle (conformance/oracle.hpp): softvk and lavapipe against docs/shading.md
// computed in double, and each rule of shading.md that softvk once broke.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "softvk/conformance/lavapipe.hpp"
#include "softvk/conformance/oracle.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene_file.hpp"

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
  EXPECT_LE(m.softvk.max, 1.001 * kLsb);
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

// ------------------------------------------------- the rules obeyed --
// Each scene below isolates one rule of docs/shading.md that softvk's
// shaders once broke; the error against the oracle is far over 1 LSB there.

scene::Scene sphereScene(scene::ShadingMode mode) {
  scene::Scene s;
  s.image = {96, 96, VK_FORMAT_R8G8B8A8_UNORM, {0.1f, 0.1f, 0.12f, 1}};
  s.camera.eye = {0, 0.4f, 3.2f};
  scene::Light l;
  l.position = {2, 3, 3};
  s.lights = {l};
  scene::Object o;
  o.name = "sphere";
  o.mesh.generator = "sphere";
  o.mesh.segments = 14;
  o.mesh.rings = 8;
  o.mode = mode;
  o.material.specular = {0.8f, 0.8f, 0.8f};
  o.material.shininess = 12;
  s.objects = {o};
  return s;
}

scene::TextureStage checkerStage(int mode) {
  scene::TextureStage t;
  t.procedural = "checker";
  t.colorA = {1.0f, 0.9f, 0.8f};
  t.colorB = {0.15f, 0.3f, 0.2f};
  t.mode = mode;
  return t;
}

void expectWithinOneLsb(const scene::Scene& s, const char* what) {
  const Measured m = measure(s, {}, false);
  print(what, m);
  ASSERT_GT(m.softvk.samples, 4000u) << what;
  EXPECT_EQ(m.softvk.coverageDifferences, 0u) << what;
  EXPECT_LE(m.softvk.max, 1.001 * kLsb) << what;
  EXPECT_LE(m.softvk.mean, 0.01 * kLsb) << what;
}

TEST(Oracle, GouraudClampsEachVertex) {
  // A light bright enough to saturate the vertices that face it: clamping
  // after interpolation brightens the pixels between them and darker ones.
  scene::Scene s = sphereScene(scene::ShadingMode::Gouraud);
  s.lights[0].color = {2.5f, 2.5f, 2.5f};
  expectWithinOneLsb(s, "gouraud, saturated vertices");
  s.objects[0].material.stages = {checkerStage(2)};
  expectWithinOneLsb(s, "gouraud, saturated, textured");
}

TEST(Oracle, SpecularAfterTextureStages) {
  for (scene::ShadingMode mode : {scene::ShadingMode::Flat, scene::ShadingMode::Gouraud, scene::ShadingMode::Phong}) {
    scene::Scene s = sphereScene(mode);
    s.objects[0].material.specular = {1, 1, 1};
    s.objects[0].material.stages = {checkerStage(2)};
    expectWithinOneLsb(s, scene::shadingModeName(mode));
    s.lights[0].shadows = true;  // Gouraud's per-fragment split
    expectWithinOneLsb(s, scene::shadingModeName(mode));
  }
}

TEST(Oracle, EveryStageMultipliesAlpha) {
  // A texture of alpha 0.5 on an opaque object: the stored alpha shows it.
  const fs::path png = fs::temp_directory_path() / "softvk-oracle-alpha.png";
  std::vector<uint8_t> rgba(16 * 16 * 4);
  for (size_t i = 0; i < 16 * 16; ++i) {
    rgba[i * 4] = uint8_t(40 + 8 * (i % 16));
    rgba[i * 4 + 1] = 200;
    rgba[i * 4 + 2] = uint8_t(10 * (i / 16));
    rgba[i * 4 + 3] = i % 2 ? 128 : 64;
  }
  std::string err;
  ASSERT_TRUE(scene::writePng(png.string(), 16, 16, rgba, &err)) << err;
  for (int mode : {1, 2, 3, 4}) {
    scene::Scene s = sphereScene(scene::ShadingMode::Phong);
    scene::TextureStage t;
    t.file = png.string();
    t.mode = mode;
    s.objects[0].material.stages = {t};
    s.objects[0].blend = scene::BlendMode::Opaque;
    const std::string what = "stage mode " + std::to_string(mode);
    expectWithinOneLsb(s, what.c_str());
  }
}

TEST(Oracle, UnlitModulateShowsTheTexture) {
  scene::Scene s = sphereScene(scene::ShadingMode::Constant);
  s.objects[0].material.diffuse = {0.4f, 0.2f, 0.2f};
  s.objects[0].material.stages = {checkerStage(2)};
  expectWithinOneLsb(s, "constant, modulate");
  s.objects[0].material.stages.push_back(checkerStage(3));  // later stages combine by their mode
  expectWithinOneLsb(s, "constant, modulate then add");
}

// Clamp-to-border texels take the sampler's border colour: texture
// coordinates from -0.5 to 1.5 on a replace stage, the border opaque white.
TEST(Oracle, ClampToBorderTakesTheBorderColour) {
  scene::Scene s = sphereScene(scene::ShadingMode::Constant);
  scene::TextureStage t = checkerStage(1);
  t.addressU = t.addressV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER;
  s.objects[0].material.stages = {t};
  scene::PlanResult p = scene::buildPlan(s, {});
  ASSERT_TRUE(p.ok) << p.error;
  for (scene::PlanVertex& v : p.plan.objects[0].vertices) {
    for (float& c : v.uv) c = 2 * c - 0.5f;
  }
  ASSERT_EQ(p.plan.textures.size(), 1u);
  p.plan.textures[0].sampler.borderColor = VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE;
  const ReferenceOutput truth = renderOracle(s, p.plan);
  ASSERT_TRUE(truth.ok) << truth.error;
  const scene::RenderOutput ours = scene::executePlan(p.plan, 2);
  ASSERT_TRUE(ours.ok) << ours.error;
  const ErrorStats e = errorAgainstReference(ours, truth);
  EXPECT_EQ(e.coverageDifferences, 0u);
  EXPECT_LE(e.max, 1.001 * kLsb);
  size_t white = 0;
  for (size_t i = 0; i + 3 < ours.color.size(); i += 4) {
    white += ours.color[i] == std::byte{255} && ours.color[i + 1] == std::byte{255} && ours.color[i + 2] == std::byte{255} ? 1 : 0;
  }
  EXPECT_GT(white, 200u);  // the border shows
}

TEST(Oracle, CelTakesTextureStages) {
  scene::Scene s = sphereScene(scene::ShadingMode::Cel);
  s.objects[0].material.stages = {checkerStage(2)};
  expectWithinOneLsb(s, "cel, modulate");
}

TEST(Oracle, TransparentObjectsBlendBackToFront) {
  // Every filled mode as a transparent layer over an opaque back plane,
  // given in front-to-back order: drawn back to front, blended (shading.md §4).
  scene::Scene s = sphereScene(scene::ShadingMode::Constant);
  s.objects[0].mesh = {};
  s.objects[0].mesh.generator = "plane";
  s.objects[0].mesh.size = 6;
  s.objects[0].transform.rotateDegrees = {90, 0, 0};
  s.objects[0].transform.translate = {0, 0, -1};
  const scene::ShadingMode modes[] = {scene::ShadingMode::Cel, scene::ShadingMode::Phong, scene::ShadingMode::Gouraud,
                                      scene::ShadingMode::Flat, scene::ShadingMode::Constant};
  for (size_t k = 0; k < std::size(modes); ++k) {
    scene::Object o = sphereScene(modes[k]).objects[0];
    o.material.alpha = 0.4f;
    o.material.diffuse = {0.9f - 0.15f * float(k), 0.3f + 0.1f * float(k), 0.5f};
    o.transform.scale = {0.6f, 0.6f, 0.6f};
    o.transform.translate = {-0.5f + 0.25f * float(k), 0.1f * float(k), 0.4f - 0.2f * float(k)};
    s.objects.push_back(o);
  }
  expectWithinOneLsb(s, "transparent layers");
}

// Acne: pixels the shadow map darkens although nothing lies between them and
// the light. Against the oracle with exact visibility (a ray to the light),
// count the pixels more than 8 LSB darker in softvk's image.
uint64_t acnePixels(const scene::Scene& s, uint64_t& covered) {
  const scene::PlanResult p = scene::buildPlan(s);
  EXPECT_TRUE(p.ok) << p.error;
  OracleOptions exact;
  exact.exactShadows = true;
  const ReferenceOutput truth = renderOracle(s, p.plan, {}, exact);
  EXPECT_TRUE(truth.ok) << truth.error;
  const scene::RenderOutput ours = scene::executePlan(p.plan, 2);
  EXPECT_TRUE(ours.ok) << ours.error;
  uint64_t darker = 0;
  covered = 0;
  for (size_t i = 0; i < size_t{ours.width} * ours.height && truth.ok && ours.ok; ++i) {
    if (!(ours.depth[i] < 1 && truth.depth[i] < 1)) continue;
    ++covered;
    const Vec4<float> c = loadColor(ours.format, ours.color.data() + i * 4);
    double d = 0;
    for (int k = 0; k < 3; ++k) d = std::max(d, truth.color[i * 4 + size_t(k)] - double(c[k]));
    darker += d > 8 * kLsb ? 1 : 0;
  }
  return darker;
}

TEST(Oracle, DefaultBiasShowsNoAcne) {
  scene::SceneFileResult bunny = scene::loadSceneFile(std::string(SOFTVK_CONFORMANCE_SCENES) + "/bunny.json");
  ASSERT_TRUE(bunny.ok) << bunny.error;
  const std::pair<const char*, scene::Scene> scenes[] = {{"demo", scene::demoScene()}, {"bunny", bunny.scene}};
  for (auto [name, s] : scenes) {
    s.image.width = 256;
    s.image.height = 192;
    for (scene::Light& l : s.lights) l.biasConstant = 2, l.biasSlope = 2.5f, l.biasClamp = 0;  // the defaults
    uint64_t covered = 0;
    const uint64_t acne = acnePixels(s, covered);
    for (scene::Light& l : s.lights) l.biasConstant = l.biasSlope = 0;
    uint64_t unbiasedCovered = 0;
    const uint64_t unbiased = acnePixels(s, unbiasedCovered);
    std::printf("%-6s darker than exact visibility: default bias %llu of %llu covered, no bias %llu\n", name,
                static_cast<unsigned long long>(acne), static_cast<unsigned long long>(covered),
                static_cast<unsigned long long>(unbiased));
    ASSERT_GT(covered, 10000u) << name;
    EXPECT_LE(acne, covered / 200) << name;  // shadow-map edges only
    EXPECT_GE(unbiased, covered / 20) << name << ": without bias the test should see acne";
  }
}

TEST(Oracle, ShadowCasters) {
  // shading.md §5: opaque objects that draw surfaces cast; wireframe and
  // transparent ones do not; hidden-line ones do.
  scene::Scene s = sphereScene(scene::ShadingMode::Phong);
  s.lights[0].shadows = true;
  for (scene::ShadingMode m : {scene::ShadingMode::Wireframe, scene::ShadingMode::HiddenLine}) {
    scene::Object o = s.objects[0];
    o.mode = m;
    s.objects.push_back(o);
  }
  scene::Object glass = s.objects[0];
  glass.material.alpha = 0.5f;
  s.objects.push_back(glass);
  const scene::PlanResult p = scene::buildPlan(s);
  ASSERT_TRUE(p.ok) << p.error;
  std::vector<uint32_t> casters;
  for (const scene::PlanDraw& d : p.plan.passes.front().draws) casters.push_back(d.object);
  ASSERT_TRUE(p.plan.passes.front().shadowPass);
  EXPECT_EQ(casters, (std::vector<uint32_t>{0, 2}));
}

// The pixels the oracle shows at a threshold are few, and lie on the edges
// of what the threshold decides: a cel bunny's band and outline edges, where
// a 4-neighbour's colour differs by a band (over 8 LSB). A Phong bunny
// without shadows compares nothing with a threshold.
TEST(Oracle, ThresholdPixelsLieOnBandEdges) {
  scene::Scene s = scene::meshScene((kData / "meshes/stanford_bunny/bun_zipper.ply").string(), scene::ShadingMode::Cel);
  s.image.width = s.image.height = 256;
  scene::PlanResult p = scene::buildPlan(s, {});
  ASSERT_TRUE(p.ok) << p.error;
  OracleOptions oo;
  oo.thresholdPixels = true;
  const ReferenceOutput r = renderOracle(s, p.plan, {}, oo);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.atThreshold.size(), r.covered.size());
  const uint32_t w = r.width, h = r.height;
  uint64_t marked = 0, onEdge = 0, covered = 0;
  for (uint32_t y = 1; y + 1 < h; ++y) {
    for (uint32_t x = 1; x + 1 < w; ++x) {
      const size_t i = size_t{y} * w + x;
      covered += r.covered[i];
      if (!r.atThreshold[i]) continue;
      ++marked;
      double worst = 0;
      for (size_t j : {i - 1, i + 1, i - w, i + w}) {
        for (size_t c = 0; c < 3; ++c) worst = std::max(worst, std::fabs(r.color[i * 4 + c] - r.color[j * 4 + c]));
      }
      onEdge += worst > 8 * kLsb ? 1 : 0;
    }
  }
  std::printf("cel bunny: %llu of %llu covered px at a threshold, %llu beside a band edge\n", static_cast<unsigned long long>(marked),
              static_cast<unsigned long long>(covered), static_cast<unsigned long long>(onEdge));
  EXPECT_GT(marked, 0u);
  EXPECT_LT(double(marked), 0.005 * double(covered));
  EXPECT_GE(double(onEdge), 0.8 * double(marked));
  scene::Scene phong = scene::meshScene((kData / "meshes/stanford_bunny/bun_zipper.ply").string(), scene::ShadingMode::Phong);
  phong.image.width = phong.image.height = 128;
  scene::PlanResult pp = scene::buildPlan(phong, {});
  ASSERT_TRUE(pp.ok) << pp.error;
  const std::vector<uint8_t> none = thresholdPixels(phong, pp.plan);
  ASSERT_FALSE(none.empty());
  EXPECT_EQ(std::count(none.begin(), none.end(), 1), 0);
}

}  // namespace
}  // namespace softvk::conformance
