// Conformance suites: the same frame plan on softvk and on lavapipe (under
// the Khronos validation layer), compared with declared tolerances. These
// tests need lavapipe; without it they fail with what to install.
#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <cstring>
#include <algorithm>
#include <functional>
#include <optional>
#include <random>
#include <tuple>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/lavapipe.hpp"
#include "softvk/conformance/oracle.hpp"
#include "softvk/conformance/reference.hpp"
#include "softvk/conformance/report.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/scene/mesh.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene_file.hpp"

namespace softvk::conformance {
namespace {

namespace fs = std::filesystem;
const fs::path kData = SOFTVK_SHARED_DATA;
const fs::path kReportDir = SOFTVK_CONFORMANCE_REPORT_DIR;

struct DriverPair {
  Comparison c;
  uint32_t validationErrors = 0;
  scene::RenderOutput ours, theirs;  // the two renders, for invariants on each
  Attribution attribution;           // the mismatches by accepted rule
};

// conformance/expected_diffs.txt, read once.
const std::vector<AcceptedDifference>& acceptedDifferences() {
  static const std::vector<AcceptedDifference> rules = [] {
    std::vector<AcceptedDifference> out;
    std::string error;
    if (!loadAcceptedDifferences(SOFTVK_EXPECTED_DIFFS, out, error)) ADD_FAILURE() << error;
    return out;
  }();
  return rules;
}

// softvk's render of `plan` with 0, 1 and 7 workers must be bit-identical
// (colour, depth, stencil) to `withTwo`, its render with 2: each tile is
// written by one worker and sees its primitives in API order.
void expectSameForEveryWorkerCount(const scene::FramePlan& plan, const std::string& name, const scene::RenderOutput& withTwo) {
  for (uint32_t workers : {0u, 1u, 7u}) {
    const scene::RenderOutput r = scene::executePlan(plan, workers);
    ASSERT_TRUE(r.ok) << name << " with " << workers << " workers: " << r.error;
    EXPECT_TRUE(r.color == withTwo.color) << name << ": colour differs between 2 and " << workers << " workers";
    EXPECT_TRUE(r.depth.size() == withTwo.depth.size() &&
                std::memcmp(r.depth.data(), withTwo.depth.data(), r.depth.size() * sizeof(float)) == 0)  // bits, NaN included
        << name << ": depth differs between 2 and " << workers << " workers";
    EXPECT_TRUE(r.stencil == withTwo.stencil) << name << ": stencil differs between 2 and " << workers << " workers";
  }
}

// Runs `plan` on both drivers, writes the images into the report folder,
// prints the figures and attributes each mismatch to an accepted rule. Also
// checks that softvk's image does not depend on its worker count.
// atThreshold: the oracle's thresholdPixels for a plan built from a scene
// (the at-threshold rules explain only those pixels; none without it).
DriverPair runBoth(const scene::FramePlan& plan, const std::string& name, std::vector<uint8_t> atThreshold = {}) {
  const scene::RenderOutput ours = scene::executePlan(plan, 2);
  EXPECT_TRUE(ours.ok) << ours.error;
  if (ours.ok) expectSameForEveryWorkerCount(plan, name, ours);
  LavapipeOptions o;
  o.validation = true;
  const LavapipeOutput theirs = renderOnLavapipe(plan, o);
  EXPECT_TRUE(theirs.image.ok) << theirs.image.error;
  EXPECT_EQ(theirs.driverName, "llvmpipe");
  EXPECT_EQ(theirs.validationErrors, 0u) << theirs.firstValidationError;
  DriverPair r;
  r.validationErrors = theirs.validationErrors;
  if (!ours.ok || !theirs.image.ok) return r;
  const CoverageImages coverage = renderCoverage(plan, o);
  EXPECT_TRUE(coverage.error.empty()) << name << ": " << coverage.error;
  EXPECT_EQ(coverage.validationErrors, 0u) << name << "'s coverage pass";
  r.c = compareRenders(ours, theirs.image, &coverage);
  EXPECT_TRUE(r.c.coverageFromPass) << name;
  r.ours = ours;
  r.theirs = theirs.image;
  fs::create_directories(kReportDir);
  const std::string stem = (kReportDir / name).string();
  scene::writePng(stem + "-softvk.png", ours.width, ours.height, scene::toRgba8(ours.format, ours.color, ours.width, ours.height));
  scene::writePng(stem + "-lavapipe.png", ours.width, ours.height,
                  scene::toRgba8(theirs.image.format, theirs.image.color, ours.width, ours.height));
  scene::writePng(stem + "-difference.png", ours.width, ours.height, r.c.heatmap);
  std::printf("%-28s covered %7llu  coverage mismatches %5llu  identical %8.4f%%  within 1 LSB %8.4f%%  max %3.0f  depth>1ulp %6llu\n",
              name.c_str(), static_cast<unsigned long long>(r.c.coveredBoth), static_cast<unsigned long long>(r.c.coverageMismatches),
              100 * r.c.identicalShare(), 100 * r.c.withinOneLsbShareOfCovered(), r.c.maxDifference,
              static_cast<unsigned long long>(r.c.depthUlpsOverOne));
  // Every mismatch beyond 1 LSB (and every coverage, depth or stencil one)
  // must fall under a rule of conformance/expected_diffs.txt.
  r.c.pixelFeatures = featurePixels(plan);
  r.c.pixelAtThreshold = std::move(atThreshold);
  if (!r.c.pixelAtThreshold.empty()) {
    std::printf("%-28s oracle: %lld px at a threshold\n", "",
                static_cast<long long>(std::count(r.c.pixelAtThreshold.begin(), r.c.pixelAtThreshold.end(), 1)));
  }
  r.attribution = attribute(r.c, rulesFor(acceptedDifferences(), name, planFeatures(plan)));
  std::printf("%-28s %s\n", "", describe(r.attribution).c_str());
  EXPECT_EQ(r.attribution.unexplainedBeyondTolerance(), 0u) << name << ": " << describe(r.attribution);
  return r;
}

scene::FramePlan planOf(const scene::Scene& s, std::optional<scene::ShadingMode> mode = {}) {
  scene::RenderOptions o;
  o.modeOverride = mode;
  scene::PlanResult p = scene::buildPlan(s, o);
  EXPECT_TRUE(p.ok) << p.error;
  return std::move(p.plan);
}

// runBoth on a scene's plan, with the oracle's threshold pixels.
DriverPair runScene(const scene::Scene& s, const std::string& name, std::optional<scene::ShadingMode> mode = {}) {
  scene::RenderOptions o;
  o.modeOverride = mode;
  const scene::FramePlan plan = planOf(s, mode);
  return runBoth(plan, name, thresholdPixels(s, plan, o));
}

struct Primitive {
  std::vector<Vec3<float>> vertices;  // world positions (clip space with the identity view-projection)
  Vec4<float> color{1, 1, 1, 1};
};

// A plan drawing `draws` (each with its own pipeline state) in order with the
// constant shader pair; `viewProj` maps the positions to clip space.
struct DrawSpec {
  std::vector<Primitive> primitives;
  std::function<void(GraphicsPipelineCreateInfo&)> state;
};
scene::FramePlan customPlan(uint32_t size, const std::vector<DrawSpec>& draws, const Mat4<float>& viewProj = Mat4<float>::identity(),
                            Vec4<float> clear = {0, 0, 0, 0}) {
  scene::FramePlan plan;
  plan.image = {size, size, VK_FORMAT_R8G8B8A8_UNORM, clear};
  plan.frame.viewProj = viewProj;
  scene::PlanPass pass;
  pass.width = pass.height = size;
  pass.clear = clear;
  for (const DrawSpec& d : draws) {
    scene::PlanObject o;
    for (const Primitive& p : d.primitives) {
      for (const Vec3<float>& v : p.vertices) {
        scene::PlanVertex pv{};
        pv.position[0] = v.x;
        pv.position[1] = v.y;
        pv.position[2] = v.z;
        std::memcpy(pv.color, &p.color, 16);
        o.vertices.push_back(pv);
        o.corners.push_back({});
      }
    }
    o.uniforms.model = o.uniforms.normalMatrix = Mat4<float>::identity();
    o.uniforms.diffuse = {1, 1, 1, 1};
    o.uniforms.params = {1, 0, 0, 0};
    plan.objects.push_back(o);
    scene::PlanPipeline pp;
    GraphicsPipelineCreateInfo& info = pp.info;
    info.vertexBindings = {{0, sizeof(scene::PlanVertex), VK_VERTEX_INPUT_RATE_VERTEX},
                           {1, sizeof(scene::PlanCorners), VK_VERTEX_INPUT_RATE_VERTEX}};
    info.vertexAttributes = {{shaders::kPositionLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                             {shaders::kColorLocation, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 24},
                             {shaders::kUvLocation, 0, VK_FORMAT_R32G32_SFLOAT, 40}};
    info.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
    info.rendering.depthAttachmentFormat = VK_FORMAT_D32_SFLOAT;
    info.depthStencil.depthTestEnable = true;
    info.depthStencil.depthWriteEnable = true;
    info.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
    VkPipelineColorBlendAttachmentState b{};
    b.colorWriteMask = 0xf;
    info.colorBlendAttachments = {b};
    if (d.state) d.state(info);
    pp.shaders = scene::ShaderPair::Constant;
    plan.pipelines.push_back(pp);
    pass.draws.push_back({static_cast<uint32_t>(plan.objects.size() - 1), static_cast<uint32_t>(plan.pipelines.size() - 1)});
    for (const Primitive& p : d.primitives) plan.triangles += p.vertices.size() / 3;
  }
  plan.passes.push_back(pass);
  return plan;
}

VkPipelineColorBlendAttachmentState additiveBlend() {
  VkPipelineColorBlendAttachmentState add{};
  add.blendEnable = VK_TRUE;
  add.srcColorBlendFactor = add.dstColorBlendFactor = add.srcAlphaBlendFactor = add.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  add.colorWriteMask = 0xf;
  return add;
}

// Clip-space triangles (identity matrices), each adding 1/255 to the colour:
// the image counts how often each pixel is covered.
scene::FramePlan countingPlan(const std::vector<std::array<float, 9>>& triangles, uint32_t size) {
  scene::FramePlan plan;
  plan.image = {size, size, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 0}};
  plan.frame.viewProj = Mat4<float>::identity();
  scene::PlanObject o;
  o.name = "triangles";
  for (const auto& t : triangles) {
    scene::PlanCorners c{};
    std::copy(t.begin(), t.end(), c.p);
    for (int k = 0; k < 3; ++k) {
      scene::PlanVertex v{};
      v.position[0] = t[3 * k];
      v.position[1] = t[3 * k + 1];
      v.position[2] = t[3 * k + 2];
      const float step = 1.0f / 255.0f;
      v.color[0] = v.color[1] = v.color[2] = v.color[3] = step;
      o.vertices.push_back(v);
      o.corners.push_back(c);
    }
  }
  o.uniforms.model = o.uniforms.normalMatrix = Mat4<float>::identity();
  o.uniforms.diffuse = {1, 1, 1, 1};
  o.uniforms.params = {1, 0, 0, 0};  // vertex colours on
  plan.objects.push_back(o);
  scene::PlanPipeline p;
  GraphicsPipelineCreateInfo& info = p.info;
  info.vertexBindings = {{0, sizeof(scene::PlanVertex), VK_VERTEX_INPUT_RATE_VERTEX},
                         {1, sizeof(scene::PlanCorners), VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{shaders::kPositionLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                           {shaders::kNormalLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
                           {shaders::kColorLocation, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 24},
                           {shaders::kUvLocation, 0, VK_FORMAT_R32G32_SFLOAT, 40}};
  for (uint32_t k = 0; k < 3; ++k) info.vertexAttributes.push_back({shaders::kCorner0Location + k, 1, VK_FORMAT_R32G32B32_SFLOAT, 12 * k});
  info.colorBlendAttachments = {additiveBlend()};
  info.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  info.rendering.depthAttachmentFormat = VK_FORMAT_D32_SFLOAT;
  info.depthStencil.depthTestEnable = true;  // ALWAYS with writes: coverage also shows in the depth buffer
  info.depthStencil.depthWriteEnable = true;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
  p.shaders = scene::ShaderPair::Constant;
  plan.pipelines.push_back(p);
  scene::PlanPass pass;
  pass.width = pass.height = size;
  pass.draws.push_back({0, 0});
  plan.passes.push_back(pass);
  plan.triangles = triangles.size();
  return plan;
}

std::vector<std::array<float, 9>> randomTriangles(uint32_t count, float range, uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> pos(-range, range), z(0.1f, 0.9f), size(0.02f, 0.4f);
  std::vector<std::array<float, 9>> t;
  for (uint32_t i = 0; i < count; ++i) {
    const float cx = pos(rng), cy = pos(rng), s = size(rng), zz = z(rng);
    std::array<float, 9> tri{};
    for (int k = 0; k < 3; ++k) {
      tri[3 * k] = cx + (pos(rng) / range) * s;
      tri[3 * k + 1] = cy + (pos(rng) / range) * s;
      tri[3 * k + 2] = zz;
    }
    t.push_back(tri);
  }
  return t;
}

// The scene files shipped in conformance/scenes (what `softvk compare` is
// shown with in the README), on both drivers and every worker count.
// The error against the reference counts the pixels with depth in both
// images; in a scene that writes no depth at all (blended layers), the
// pixels where the reference drew a fragment instead: not none, which read
// as a perfect 0.
TEST(Conformance, ErrorAgainstTheReferenceWithAndWithoutDepth) {
  ReferenceOutput ref;
  ref.ok = true;
  ref.width = 2;
  ref.height = 2;
  // Pixels 0 and 1 drawn, 2 and 3 not; red 0.5 where drawn, else 0.
  ref.color = {0.5, 0, 0, 1, 0.5, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1};
  ref.depth = {1, 1, 1, 1};
  ref.covered = {1, 1, 0, 0};
  scene::RenderOutput image;
  image.width = image.height = 2;
  image.format = VK_FORMAT_R8G8B8A8_UNORM;
  // Red 127 and 128 (0.5 is between them), and 255 in the pixels not drawn.
  const uint8_t bytes[16] = {127, 0, 0, 255, 128, 0, 0, 255, 255, 0, 0, 255, 255, 0, 0, 255};
  for (uint8_t b : bytes) image.color.push_back(std::byte(b));
  image.depth = {1, 1, 1, 1};
  const ErrorStats noDepth = errorAgainstReference(image, ref);
  EXPECT_EQ(noDepth.samples, 8u);  // the two drawn pixels, not the others
  EXPECT_NEAR(noDepth.mean, 2 * (0.5 / 255.0) / 8, 1e-7);  // (the bytes decoded to float)
  EXPECT_NEAR(noDepth.max, 0.5 / 255.0, 1e-7);
  // With depth written somewhere, only pixels with depth in both count.
  ref.depth = {0.5, 1, 1, 1};
  image.depth = {0.5f, 0.5f, 1, 1};
  const ErrorStats withDepth = errorAgainstReference(image, ref);
  EXPECT_EQ(withDepth.samples, 4u);
  EXPECT_EQ(withDepth.coverageDifferences, 1u);  // pixel 1: depth in the image only
  EXPECT_NEAR(withDepth.mean, (0.5 / 255.0) / 4, 1e-7);
}

TEST(Conformance, SceneFilesOfTheRepository) {
  int files = 0;
  for (const auto& e : fs::directory_iterator(SOFTVK_CONFORMANCE_SCENES)) {
    if (e.path().extension() != ".json") continue;
    const scene::SceneFileResult s = scene::loadSceneFile(e.path().string());
    ASSERT_TRUE(s.ok) << s.error;
    const DriverPair r = runScene(s.scene, "scene-" + e.path().stem().string());
    EXPECT_EQ(r.c.coverageMismatches, 0u) << e.path();
    ++files;
  }
  EXPECT_GE(files, 3);
}

TEST(Conformance, RasterizationRulesOnRandomTriangles) {
  // CTS-style: 1000 seeded random triangles on 256x256, all inside the view
  // volume: every pixel's hit count and depth coverage must be identical.
  std::vector<std::array<float, 9>> tris;
  for (const auto& t : randomTriangles(1000, 1.0f, 1337)) {
    bool inside = true;
    for (int k = 0; k < 6; k += 1) inside = inside && std::fabs(t[size_t(k / 2 * 3 + k % 2)]) <= 1.0f;
    if (inside) tris.push_back(t);
  }
  ASSERT_GT(tris.size(), 750u);
  const DriverPair r = runBoth(countingPlan(tris, 256), "raster-random");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0) << "some pixel is covered a different number of times";
  EXPECT_GT(r.c.coveredBoth, 10000u);
}

TEST(Conformance, RasterizationWithClippedTriangles) {
  // Triangles crossing the x/y clip planes: lavapipe clips exactly at |x| = w
  // (no guard band with a depth attachment), as softvk does.
  const DriverPair r = runBoth(countingPlan(randomTriangles(500, 1.3f, 4242), 256), "raster-clipped");
  const double covered = double(std::max<uint64_t>(r.c.coveredBoth, 1));
  EXPECT_LE(double(r.c.coverageMismatches) / covered, 1e-3);
  EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 0.999);
}

TEST(Conformance, DemoScene) {
  scene::Scene s = scene::demoScene();
  s.image.width = 512;
  s.image.height = 384;
  const DriverPair r = runScene(s, "demo");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 0.995);
  // Blending, LOD and sRGB decode rules: at most 2 LSB, but for pixels at a
  // cel band or shadow edge, which the interpolation from each primitive's
  // origin can put on the other side (measured: 1 pixel, 19 LSB). Depth is
  // bit-identical (the vertex stage sums M·v in Mesa's order).
  uint64_t overTwo = 0;
  for (size_t d = 3; d < r.c.histogram.size(); ++d) overTwo += r.c.histogram[d];
  EXPECT_LE(overTwo, 8u);
  EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
}

// The benchmark's lavapipe frames (timedFramesStoreDepth false: the main
// passes store no depth, one more frame stores it for the output) give
// the output of frames that store it, with the validation layer silent.
TEST(Conformance, LavapipeTimedFramesWithoutDepthStoreGiveTheSameOutput) {
  scene::Scene s = scene::demoScene();
  s.image.width = 200;
  s.image.height = 150;
  const scene::FramePlan plan = planOf(s);
  LavapipeOptions stored, discarded;
  stored.validation = discarded.validation = true;
  stored.frames = discarded.frames = 2;
  discarded.timedFramesStoreDepth = false;
  const LavapipeOutput a = renderOnLavapipe(plan, stored), b = renderOnLavapipe(plan, discarded);
  ASSERT_TRUE(a.image.ok) << a.image.error;
  ASSERT_TRUE(b.image.ok) << b.image.error;
  EXPECT_EQ(b.validationErrors, 0u) << b.firstValidationError;
  EXPECT_TRUE(a.image.color == b.image.color);
  EXPECT_TRUE(a.image.depth == b.image.depth);
  EXPECT_EQ(b.image.frameMs.size(), 2u);
}

class ModeTest : public ::testing::TestWithParam<scene::ShadingMode> {};

TEST_P(ModeTest, BunnyInEveryMode) {
  scene::Scene s = scene::meshScene((kData / "meshes/stanford_bunny/bun_zipper.ply").string(), GetParam());
  s.image = {256, 256, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 1}};
  const DriverPair r = runScene(s, std::string("bunny-") + scene::shadingModeName(GetParam()), GetParam());
  // Every mode: the same coverage (lines included, from the coverage pass)
  // and every pixel within 1 LSB of lavapipe running the GLSL twins.
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_LE(r.c.maxDifference, 1.0);
  EXPECT_GT(r.c.coveredBoth, 20000u);
}

INSTANTIATE_TEST_SUITE_P(Modes, ModeTest,
                         ::testing::Values(scene::ShadingMode::Wireframe, scene::ShadingMode::HiddenLine, scene::ShadingMode::Constant,
                                           scene::ShadingMode::Flat, scene::ShadingMode::Gouraud, scene::ShadingMode::Phong,
                                           scene::ShadingMode::Cel),
                         [](const ::testing::TestParamInfo<scene::ShadingMode>& p) {
                           std::string n = scene::shadingModeName(p.param);
                           std::replace(n.begin(), n.end(), '-', '_');
                           return n;
                         });

struct TextureCase {
  VkFilter filter;
  VkSamplerAddressMode address;
  bool mipmaps;
  LodPrecision lod = LodPrecision::Exact;
  uint32_t checkerSize = 4;  // texels per checker square: 3 gives 24x24 levels, not powers of two
};

class TextureTest : public ::testing::TestWithParam<TextureCase> {};

TEST_P(TextureTest, CheckerOnATiltedPlane) {
  scene::Scene s;
  s.image = {192, 192, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 1}};
  s.camera.eye = {0, 1.2f, 2.5f};
  scene::Object o;
  o.mesh.generator = "plane";
  o.mesh.size = 2.0f;
  o.mode = scene::ShadingMode::Constant;
  o.cull = false;
  scene::TextureStage t;
  t.procedural = "checker";
  t.colorA = {0.9f, 0.6f, 0.2f};
  t.colorB = {0.1f, 0.2f, 0.5f};
  t.checkerSize = GetParam().checkerSize;
  t.checkerTiles = 8;
  t.mode = 1;
  t.magFilter = t.minFilter = GetParam().filter;
  t.mipmaps = GetParam().mipmaps;
  t.addressU = t.addressV = GetParam().address;
  o.material.stages = {t};
  s.objects = {o};
  // Texture coordinates beyond [0,1] so the address mode matters.
  scene::FramePlan plan = planOf(s);
  for (scene::PlanTexture& tex : plan.textures) tex.sampler.lodPrecision = GetParam().lod;
  const bool fastLod = GetParam().lod == LodPrecision::FastLog2;
  for (auto& v : plan.objects[0].vertices) {
    v.uv[0] = v.uv[0] * 3.0f - 1.0f;
    v.uv[1] = v.uv[1] * 3.0f - 1.0f;
  }
  const DriverPair r = runBoth(plan, std::string("texture-") + (GetParam().filter == VK_FILTER_LINEAR ? "linear" : "nearest") + "-" +
                                         std::to_string(GetParam().address) + (GetParam().mipmaps ? "-mips" : "") +
                                         (fastLod ? "-fastlod" : "") + "-" + std::to_string(GetParam().checkerSize * 8));
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  if (!GetParam().mipmaps || fastLod) {
    // Bilinear or nearest on one level: lavapipe's 8-bit filtering path is
    // within 1 LSB of exact (accepted difference lavapipe-8bit-filtering).
    // Trilinear with LodPrecision::FastLog2: the same LOD as lavapipe's.
    EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 1.0);
  } else {
    // Trilinear: lavapipe's piecewise-linear log2 moves the mip weights by up
    // to 0.043 (accepted difference lavapipe-fast-log2-lod).
    EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 0.9);
    EXPECT_LE(r.c.maxDifference, 8.0);
  }
}

INSTANTIATE_TEST_SUITE_P(FiltersAndAddressModes, TextureTest,
                         ::testing::Values(TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, false},
                                           TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT, false},
                                           TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false},
                                           TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, false},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, false},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT, false},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE, false},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER, false},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, true},
                                           TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, true},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, true, LodPrecision::FastLog2},
                                           TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, false, LodPrecision::Exact, 3},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT, false, LodPrecision::Exact, 3},
                                           TextureCase{VK_FILTER_LINEAR, VK_SAMPLER_ADDRESS_MODE_REPEAT, true, LodPrecision::FastLog2, 3}),
                         [](const ::testing::TestParamInfo<TextureCase>& p) {
                           return std::string(p.param.filter == VK_FILTER_LINEAR ? "linear" : "nearest") + "_address" +
                                  std::to_string(p.param.address) + (p.param.mipmaps ? "_mips" : "") +
                                  (p.param.lod == LodPrecision::FastLog2 ? "_fastlod" : "") +
                                  (p.param.checkerSize != 4 ? "_size" + std::to_string(p.param.checkerSize * 8) : "");
                         });


// Pixel x (or y) in [0, size) to clip space.
float clipOf(float pixel, uint32_t size) { return pixel / float(size) * 2.0f - 1.0f; }

Primitive rect(float x0, float y0, float x1, float y1, uint32_t size, float z, Vec4<float> color) {
  const float a = clipOf(x0, size), b = clipOf(y0, size), c = clipOf(x1, size), d = clipOf(y1, size);
  return {{{a, b, z}, {a, d, z}, {c, b, z}, {c, b, z}, {a, d, z}, {c, d, z}}, color};
}

TEST(Conformance, TopLeftAndSnappingProbes) {
  // Rectangles with edges exactly on pixel centres and 1/512 or 3/512 beside
  // them (snapping ties), and fans around pixel centres, counted additively.
  const float step = 1.0f / 255.0f;
  DrawSpec d;
  d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
  const float offsets[] = {0.0f, 1.0f / 512, -1.0f / 512, 3.0f / 512, 1.0f / 4096};
  for (int k = 0; k < 5; ++k) {
    const float o = offsets[k];
    d.primitives.push_back(rect(4.5f + o + 12.0f * float(k), 4.5f - o, 12.5f + 12.0f * float(k) + o, 10.5f + o, 64, 0.5f, {step, step, step, step}));
  }
  for (int f = 0; f < 3; ++f) {  // fans of 7, 12 and 31 triangles around centres
    const int n = f == 0 ? 7 : f == 1 ? 12 : 31;
    const float cx = 12.5f + 20.0f * float(f), cy = 40.5f;
    for (int i = 0; i < n; ++i) {
      const double a0 = 2 * M_PI * i / n, a1 = 2 * M_PI * (i + 1) / n;
      d.primitives.push_back({{{clipOf(cx, 64), clipOf(cy, 64), 0.5f},
                               {clipOf(cx + 8 * float(std::cos(a0)), 64), clipOf(cy + 8 * float(std::sin(a0)), 64), 0.5f},
                               {clipOf(cx + 8 * float(std::cos(a1)), 64), clipOf(cy + 8 * float(std::sin(a1)), 64), 0.5f}},
                              {step, step, step, step}});
    }
  }
  const DriverPair r = runBoth(customPlan(64, {d}), "raster-probes");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
}

// dEQP-VK.rasterization.culling-style matrix: cull mode × topology ×
// winding × polygon mode, each case in its own 16×16 cell of one image: a
// counter-clockwise and a clockwise triangle as a list or a fan, two
// counter-clockwise ones as a strip. Both drivers must agree exactly, and a
// cell is empty exactly when all its triangles are culled.
TEST(Conformance, CullingMatrix) {
  const VkCullModeFlags culls[] = {VK_CULL_MODE_NONE, VK_CULL_MODE_FRONT_BIT, VK_CULL_MODE_BACK_BIT, VK_CULL_MODE_FRONT_AND_BACK};
  const VkPrimitiveTopology topologies[] = {VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP,
                                            VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN};
  const VkFrontFace faces[] = {VK_FRONT_FACE_COUNTER_CLOCKWISE, VK_FRONT_FACE_CLOCKWISE};
  const VkPolygonMode modes[] = {VK_POLYGON_MODE_FILL, VK_POLYGON_MODE_LINE, VK_POLYGON_MODE_POINT};
  constexpr uint32_t kCell = 16, kSize = 192;  // a 12×6 grid of 72 cases in 192×96 (as 192²)
  std::vector<DrawSpec> draws;
  std::vector<bool> drawsSomething;
  uint32_t cell = 0;
  for (VkCullModeFlags cull : culls)
    for (VkPrimitiveTopology topo : topologies)
      for (VkFrontFace face : faces)
        for (VkPolygonMode mode : modes) {
          const float x0 = float(cell % 12 * kCell) + 1.3f, y0 = float(cell / 12 * kCell) + 1.2f;
          auto at = [&](float x, float y) { return Vec3<float>{clipOf(x0 + x, kSize), clipOf(y0 + y, kSize), 0.5f}; };
          // In the image (y down) a -> b -> c is counter-clockwise and b -> c -> d clockwise.
          const Vec3<float> a = at(1, 1), b = at(1, 12.6f), c = at(12.7f, 1.4f), d = at(13, 13);
          DrawSpec ds;
          if (topo == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST) ds.primitives = {{{a, b, c, b, c, d}, {1, 1, 1, 1}}};
          else if (topo == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP) ds.primitives = {{{a, b, c, d}, {1, 1, 1, 1}}};  // abc, cbd: both ccw
          else ds.primitives = {{{b, c, a, d}, {1, 1, 1, 1}}};  // around b: bca ccw, bad cw
          ds.state = [cull, topo, face, mode](GraphicsPipelineCreateInfo& i) {
            i.inputAssembly.topology = topo;
            i.rasterization.cullMode = cull;
            i.rasterization.frontFace = face;
            i.rasterization.polygonMode = mode;
          };
          draws.push_back(ds);
          const bool ccwFront = face == VK_FRONT_FACE_COUNTER_CLOCKWISE;
          const bool anyFront = ccwFront || topo != VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP;
          const bool anyBack = !ccwFront || topo != VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP;
          drawsSomething.push_back((anyFront && !(cull & VK_CULL_MODE_FRONT_BIT)) || (anyBack && !(cull & VK_CULL_MODE_BACK_BIT)));
          ++cell;
        }
  const DriverPair r = runBoth(customPlan(kSize, draws), "culling-matrix");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
  ASSERT_TRUE(r.ours.ok);
  for (uint32_t k = 0; k < cell; ++k) {
    uint32_t lit = 0;
    for (uint32_t y = k / 12 * kCell; y < (k / 12 + 1) * kCell; ++y)
      for (uint32_t x = k % 12 * kCell; x < (k % 12 + 1) * kCell; ++x) lit += r.ours.color[(size_t{y} * kSize + x) * 4] != std::byte{0} ? 1 : 0;
    EXPECT_EQ(lit > 0, drawsSomething[k]) << "cell " << k << ": " << lit << " pixels";
  }
}

// Flat shading takes the provoking vertex: the first vertex of each
// triangle of a list or strip, the second of each triangle of a fan
// (Vulkan's vertex i + 1), and the first of each line, with a colour per
// vertex.
TEST(Conformance, FlatShadingTakesTheProvokingVertex) {
  const VkPrimitiveTopology topologies[] = {VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP,
                                            VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN, VK_PRIMITIVE_TOPOLOGY_LINE_LIST,
                                            VK_PRIMITIVE_TOPOLOGY_LINE_STRIP};
  std::vector<DrawSpec> draws;
  for (size_t t = 0; t < std::size(topologies); ++t) {
    DrawSpec d;
    const float y0 = 2.5f + 12.0f * float(t);
    Primitive p;
    for (int k = 0; k < 6; ++k) {
      const float x = 3.3f + 10.0f * float(k / 2), y = y0 + (k % 2 ? 9.1f : 0.2f);
      p.vertices.push_back({clipOf(x, 64), clipOf(y, 64), 0.5f});
    }
    if (topologies[t] == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN) p.vertices[0] = {clipOf(30, 64), clipOf(y0 + 4.5f, 64), 0.5f};
    d.primitives = {p};
    const VkPrimitiveTopology topo = topologies[t];
    d.state = [topo](GraphicsPipelineCreateInfo& i) { i.inputAssembly.topology = topo; };
    draws.push_back(d);
  }
  scene::FramePlan plan = customPlan(64, draws);
  for (scene::PlanObject& o : plan.objects) {  // a distinct colour per vertex
    for (size_t v = 0; v < o.vertices.size(); ++v) {
      const float c[4] = {0.15f * float(v + 1), 1.0f - 0.12f * float(v), 0.5f, 1.0f};
      std::memcpy(o.vertices[v].color, c, 16);
    }
  }
  const DriverPair r = runBoth(plan, "provoking-vertex");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_LE(r.c.maxDifference, 1.0);  // 1 LSB: lavapipe's double rounding (runBoth); another vertex's colour is 30 away
}

// Primitive restart in strips and fans of 32-bit indices: 0xFFFFFFFF ends a
// strip and starts the next.
TEST(Conformance, PrimitiveRestart) {
  std::vector<DrawSpec> draws;
  for (VkPrimitiveTopology topo : {VK_PRIMITIVE_TOPOLOGY_TRIANGLE_STRIP, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN,
                                   VK_PRIMITIVE_TOPOLOGY_LINE_STRIP}) {
    DrawSpec d;
    Primitive p;
    const float y0 = draws.empty() ? 3.5f : draws.size() == 1 ? 24.5f : 46.5f;
    for (int k = 0; k < 8; ++k) p.vertices.push_back({clipOf(4.2f + 7.3f * float(k), 64), clipOf(y0 + (k % 2 ? 13.0f : 0.4f), 64), 0.5f});
    p.color = {0.3f + 0.2f * float(draws.size()), 0.8f, 0.4f, 1.0f};
    d.primitives = {p};
    d.state = [topo](GraphicsPipelineCreateInfo& i) {
      i.inputAssembly.topology = topo;
      i.inputAssembly.primitiveRestartEnable = VK_TRUE;
    };
    draws.push_back(d);
  }
  scene::FramePlan plan = customPlan(64, draws);
  for (scene::PlanObject& o : plan.objects) o.indices = {0, 1, 2, 3, 0xFFFFFFFFu, 4, 5, 6, 7, 0xFFFFFFFFu, 0xFFFFFFFFu};
  const DriverPair r = runBoth(plan, "primitive-restart");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_LE(r.c.maxDifference, 1.0);  // 1 LSB: lavapipe's double rounding (runBoth); another vertex's colour is 30 away
  EXPECT_GT(r.c.coveredBoth, 200u);
}

// The clip volume: wide lines crossing the target's edges and corners, and
// triangles crossing the near and far planes drawn with depth clamp on
// (clamped to [0, 1] instead of clipped) and off. Both drivers agree.
TEST(Conformance, ClipVolumeWideLinesAndDepthClamp) {
  DrawSpec lines;
  lines.primitives = {{{{clipOf(-6, 64), clipOf(10.3f, 64), 0.5f}, {clipOf(30, 64), clipOf(-4.2f, 64), 0.5f}}, {1, 1, 1, 1}},
                      {{{clipOf(50.5f, 64), clipOf(70, 64), 0.5f}, {clipOf(70.2f, 64), clipOf(40.7f, 64), 0.5f}}, {1, 0.5f, 0, 1}},
                      {{{clipOf(-3, 64), clipOf(-3, 64), 0.5f}, {clipOf(67, 64), clipOf(67, 64), 0.5f}}, {0, 1, 1, 1}}};
  lines.state = [](GraphicsPipelineCreateInfo& i) {
    i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
    i.rasterization.lineWidth = 5.0f;
  };
  std::vector<DrawSpec> draws = {lines};
  for (bool clamp : {true, false}) {
    DrawSpec d;
    const float x0 = clamp ? 4.5f : 34.5f;
    // z from -0.6 to 1.7 across the triangle (w = 1): both planes crossed.
    d.primitives = {{{{clipOf(x0, 64), clipOf(40, 64), -0.6f}, {clipOf(x0 + 26, 64), clipOf(42, 64), 1.7f}, {clipOf(x0 + 12, 64), clipOf(62, 64), 0.4f}},
                     {clamp ? 0.9f : 0.3f, 0.6f, 0.2f, 1}}};
    d.state = [clamp](GraphicsPipelineCreateInfo& i) {
      i.rasterization.depthClampEnable = clamp;
      i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
    };
    draws.push_back(d);
  }
  const DriverPair r = runBoth(customPlan(64, draws), "clip-volume");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_LE(r.c.maxDifference, 1.0);
  EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
  EXPECT_GT(r.c.coveredBoth, 600u);
}

// Counts each pixel's fragments: every draw adds 1/255 (additive blending),
// so a pixel drawn twice or missed by one driver shows as a colour
// difference, not only as coverage.
DrawSpec counted(std::vector<Primitive> primitives, std::function<void(GraphicsPipelineCreateInfo&)> state) {
  DrawSpec d;
  const float step = 1.0f / 255.0f;
  for (Primitive& p : primitives) p.color = {step, step, step, step};
  d.primitives = std::move(primitives);
  d.state = [state](GraphicsPipelineCreateInfo& i) {
    i.colorBlendAttachments = {additiveBlend()};
    if (state) state(i);
  };
  return d;
}

// dEQP-VK.rasterization.fill_rules-style: quads of two triangles sharing a
// diagonal, each adding 1/255, so a pixel on a shared edge counted twice or
// missed shows. basic: rotated quads at fractional positions; reverse: the
// same wound clockwise; clipped-full: quads larger than the target;
// clipped-partly: quads half outside it; projected: quads with w from 0.4
// to 3. Both drivers agree, and no pixel is counted twice.
TEST(Conformance, FillRules) {
  const Mat4<float> projection = scene::perspective(1.2f, 1.0f, 0.1f, 50.0f) * scene::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  for (const char* variant : {"basic", "reverse", "clipped-full", "clipped-partly", "projected"}) {
    const std::string v = variant;
    std::mt19937 rng(v.size() * 7919u);
    std::uniform_real_distribution<float> angle(0.0f, 6.2831853f), centre(-0.7f, 0.7f), size(0.05f, 0.4f);
    std::vector<Primitive> quads;
    for (int k = 0; k < 40; ++k) {
      const float a = angle(rng);
      float cx = centre(rng), cy = centre(rng), r = size(rng);
      if (v == "clipped-full") cx *= 0.2f, cy *= 0.2f, r = 2.5f + r;
      if (v == "clipped-partly") cx = cx > 0 ? 0.95f : -0.95f, r *= 1.5f;
      Vec3<float> c[4];
      for (int i = 0; i < 4; ++i) {
        const float t = a + 1.5707963f * float(i);
        c[i] = {cx + r * std::cos(t), cy + r * std::sin(t), 0.5f};
        if (v == "projected") {
          const float depth = 0.4f + 2.6f * float(i) / 3.0f;  // eye-space distance
          c[i] = {c[i].x * depth * 0.7f, c[i].y * depth * 0.7f, -depth};
        }
      }
      if (v == "reverse") std::swap(c[1], c[3]);
      quads.push_back({{c[0], c[1], c[2], c[0], c[2], c[3]}});
    }
    DrawSpec d = counted(quads, {});
    const bool projected = v == "projected";
    const DriverPair r = runBoth(customPlan(128, {d}, projected ? projection : Mat4<float>::identity()), "fill-" + v);
    EXPECT_EQ(r.c.coverageMismatches, 0u) << v;
    EXPECT_LE(r.c.maxDifference, 1.0) << v;  // sums of overlapping quads: lavapipe-8bit-blend
    EXPECT_GT(r.c.coveredBoth, 2000u) << v;
    ASSERT_TRUE(r.ours.ok);
    if (v == "clipped-full") {  // every pixel covered, by each quad once
      const auto first = std::to_integer<int>(r.ours.color[0]);
      EXPECT_EQ(first, 40) << v;
      for (size_t i = 0; i < r.ours.color.size(); i += 4) EXPECT_EQ(std::to_integer<int>(r.ours.color[i]), first) << v << " pixel " << i / 4;
    }
  }
}

// dEQP-VK.rasterization.interpolation-style: triangles with a colour per
// vertex interpolated smoothly (the unlit pair, vertex colours on), at w = 1
// (basic) and in perspective with w from 0.5 to 4 (projected). Both drivers
// agree within 1 LSB (lavapipe-unorm-double-rounding), with the same
// coverage and depth.
TEST(Conformance, InterpolationBasicAndProjected) {
  const Mat4<float> projection = scene::perspective(1.2f, 1.0f, 0.1f, 50.0f) * scene::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  for (bool projected : {false, true}) {
    std::mt19937 rng(projected ? 31u : 17u);
    std::uniform_real_distribution<float> pos(-1.0f, 1.0f), depth(0.5f, 4.0f), colour(0.0f, 1.0f);
    DrawSpec d;
    for (int k = 0; k < 24; ++k) {
      Primitive p;
      for (int v = 0; v < 3; ++v) {
        const float x = pos(rng), y = pos(rng);
        if (!projected) p.vertices.push_back({x, y, 0.5f});
        else {
          const float w = depth(rng);
          p.vertices.push_back({x * w * 0.6f, y * w * 0.6f, -w});
        }
      }
      d.primitives.push_back(p);
    }
    d.state = [](GraphicsPipelineCreateInfo& i) {
      i.vertexAttributes.push_back({shaders::kNormalLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 12});
      i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
    };
    scene::FramePlan plan = customPlan(128, {d}, projected ? projection : Mat4<float>::identity());
    plan.pipelines[0].shaders = scene::ShaderPair::Unlit;
    plan.objects[0].uniforms.params = {1, 0, 0, 1};  // vertex colours, unlit
    for (scene::PlanVertex& v : plan.objects[0].vertices) {
      const float c[4] = {colour(rng), colour(rng), colour(rng), 1.0f};
      std::memcpy(v.color, c, 16);
    }
    const std::string name = projected ? "interpolation-projected" : "interpolation-basic";
    const DriverPair r = runBoth(plan, name);
    EXPECT_EQ(r.c.coverageMismatches, 0u) << name;
    EXPECT_LE(r.c.maxDifference, 1.0) << name;
    EXPECT_EQ(r.c.depthUlpsOverOne, 0u) << name;
    EXPECT_GT(r.c.coveredBoth, 4000u) << name;
    EXPECT_GT(r.c.identicalShare(), 0.9) << name;
  }
}

// Static viewports and scissors (the pipeline's, not dynamic): viewports at
// fractional offsets, flipped (negative height), reaching past the target,
// with a depth sub-range; scissors cutting triangles, lines and points.
TEST(Conformance, ScissorAndViewportSubRectangles) {
  struct Case {
    VkViewport viewport;
    VkRect2D scissor;
    VkPrimitiveTopology topology;
  };
  const Case cases[] = {
      {{3.25f, 5.5f, 20.5f, 17.75f, 0.2f, 0.6f}, {{0, 0}, {64, 64}}, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST},
      {{0, 0, 64, 64, 0, 1}, {{37, 3}, {19, 23}}, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST},
      {{30.5f, 60.0f, 26.0f, -24.25f, 0, 1}, {{33, 40}, {40, 16}}, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST},  // flipped
      {{50.0f, 28.0f, 30.0f, 9.5f, 0.9f, 0.1f}, {{0, 0}, {64, 64}}, VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST},  // past the right edge, depth reversed
      {{2.0f, 30.0f, 24.0f, 30.0f, 0, 1}, {{5, 33}, {17, 21}}, VK_PRIMITIVE_TOPOLOGY_LINE_LIST},
      {{2.0f, 30.0f, 24.0f, 30.0f, 0, 1}, {{4, 34}, {20, 20}}, VK_PRIMITIVE_TOPOLOGY_POINT_LIST},
  };
  std::vector<DrawSpec> draws;
  for (const Case& c : cases) {
    std::vector<Primitive> p;
    if (c.topology == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST) {
      p = {{{{-1.2f, -0.9f, 0.1f}, {0.95f, -1.3f, 0.5f}, {0.1f, 1.4f, 0.9f}}}, {{{-1, 1, 0.3f}, {1, 1, 0.3f}, {1, 0.4f, 0.3f}}}};
    } else if (c.topology == VK_PRIMITIVE_TOPOLOGY_LINE_LIST) {
      p = {{{{-0.9f, -0.8f, 0.5f}, {0.95f, 0.7f, 0.5f}}}, {{{-1.0f, 0.6f, 0.5f}, {1.0f, -0.35f, 0.5f}}}};
    } else {
      Primitive pts;
      for (int k = 0; k < 49; ++k) pts.vertices.push_back({-0.95f + 0.27f * float(k % 7) + 0.013f * float(k), -0.9f + 0.29f * float(k / 7), 0.5f});
      p = {pts};
    }
    draws.push_back(counted(p, [c](GraphicsPipelineCreateInfo& i) {
      i.dynamicStates.clear();
      i.viewport = c.viewport;
      i.scissor = c.scissor;
      i.inputAssembly.topology = c.topology;
    }));
  }
  const DriverPair r = runBoth(customPlan(64, draws), "viewport-scissor");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
  EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
  EXPECT_GT(r.c.coveredBoth, 1000u);
  ASSERT_TRUE(r.ours.ok);
  // Nothing outside the second case's scissor on the right (x >= 56, y < 26, outside case 4's viewport rows).
  for (uint32_t y = 0; y < 26; ++y)
    for (uint32_t x = 56; x < 64; ++x) EXPECT_EQ(r.ours.color[(size_t{y} * 64 + x) * 4], std::byte{0}) << x << "," << y;
}

// Large points (1 to 9 pixels) whose squares cross the target's edges, a
// point centred 0.3 px inside each edge drawn with one 0.3 px outside it at
// the same place along the edge, and a 9-pixel point alone in a corner,
// centred 0.3 px above the target: both drivers draw the same pixels. A
// point is not clipped in x and y: the draw region cuts its square.
TEST(Conformance, LargePointsAtTheClipVolume) {
  std::vector<DrawSpec> draws;
  const float sizes[] = {1.0f, 2.0f, 3.0f, 4.5f, 9.0f};
  for (size_t k = 0; k < std::size(sizes); ++k) {
    Primitive p;
    const float o = 0.7f * float(k);
    // Near the four edges, centres 0.3 px inside and 0.3 px outside.
    for (float c : {0.3f, -0.3f, 63.7f, 64.3f}) {
      p.vertices.push_back({clipOf(c, 64), clipOf(6.2f + 11 * float(k) + o, 64), 0.5f});
      p.vertices.push_back({clipOf(5.4f + 11 * float(k) + o, 64), clipOf(c, 64), 0.5f});
    }
    p.vertices.push_back({clipOf(12.5f + 10 * float(k), 64), clipOf(30.25f + 3 * float(k), 64), 0.5f});  // inside
    DrawSpec d = counted({p}, [](GraphicsPipelineCreateInfo& i) { i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST; });
    draws.push_back(d);
  }
  draws.push_back(counted({{{{clipOf(60.5f, 64), clipOf(-0.3f, 64), 0.5f}}}},
                          [](GraphicsPipelineCreateInfo& i) { i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST; }));
  scene::FramePlan plan = customPlan(64, draws);
  for (size_t k = 0; k < std::size(sizes); ++k) plan.objects[k].uniforms.emission.w = sizes[k];
  plan.objects.back().uniforms.emission.w = 9.0f;
  const DriverPair r = runBoth(plan, "large-points");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_LE(r.c.maxDifference, 1.0);  // overlapping points' sums: lavapipe-8bit-blend
  ASSERT_TRUE(r.ours.ok);
  // The corner point covers x 56..63, y 0..3 (its centre is outside); the
  // other points reach x 56 at most along the top edge.
  for (uint32_t y = 0; y < 5; ++y) {
    for (uint32_t x = 57; x < 64; ++x) {
      const bool inside = y <= 3;
      EXPECT_EQ(r.ours.color[(size_t{y} * 64 + x) * 4] != std::byte{0}, inside) << x << "," << y;
    }
  }
  // The 9-pixel point inside, centred on (52.5, 42.25), covers x 48..56, y 38..46.
  for (uint32_t y = 37; y <= 47; ++y) {
    for (uint32_t x = 47; x <= 57; ++x) {
      const bool inside = x >= 48 && x <= 56 && y >= 38 && y <= 46;
      EXPECT_EQ(r.ours.color[(size_t{y} * 64 + x) * 4] != std::byte{0}, inside) << x << "," << y;
    }
  }
}

// Bresenham lines (LineMode::Bresenham; lavapipe through
// VK_EXT_line_rasterization): x- and y-major, every octant, widths 1 to 3,
// endpoints at fractional positions and crossing the target's edges.
TEST(Conformance, BresenhamLines) {
  std::vector<DrawSpec> draws;
  for (float width : {1.0f, 2.0f, 3.0f}) {
    std::vector<Primitive> lines;
    const float y0 = 4.3f + 21 * (width - 1);
    for (int k = 0; k < 8; ++k) {
      const double a = 2 * M_PI * (k + 0.37) / 8;
      const float cx = 6.6f + 7.9f * float(k), cy = y0 + 8;
      lines.push_back({{{clipOf(cx, 64), clipOf(cy, 64), 0.5f},
                        {clipOf(cx + 7.3f * float(std::cos(a)), 64), clipOf(cy + 7.1f * float(std::sin(a)), 64), 0.5f}}});
    }
    lines.push_back({{{clipOf(-3.2f, 64), clipOf(y0, 64), 0.5f}, {clipOf(66.1f, 64), clipOf(y0 + 3.4f, 64), 0.5f}}});
    draws.push_back(counted(lines, [width](GraphicsPipelineCreateInfo& i) {
      i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
      i.rasterization.lineWidth = width;
      i.rasterization.lineMode = LineMode::Bresenham;
    }));
  }
  const DriverPair r = runBoth(customPlan(64, draws), "bresenham-lines");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
  EXPECT_GT(r.c.coveredBoth, 300u);
  // Seeded random segments, endpoints anywhere (quarter-pixel and pixel-edge
  // ties included), depth along each from 0.1 to 0.9 tested with LESS.
  std::mt19937 rng(1234);
  std::uniform_real_distribution<float> pos(-4.0f, 68.0f), z(0.1f, 0.9f);
  std::uniform_int_distribution<int> tie(0, 3);
  std::vector<DrawSpec> random;
  for (float width : {1.0f, 2.0f, 3.0f}) {
    std::vector<Primitive> lines;
    for (int k = 0; k < 120; ++k) {
      auto coord = [&] { return tie(rng) == 0 ? std::round(pos(rng) * 4) / 4 : pos(rng); };
      lines.push_back({{{clipOf(coord(), 64), clipOf(coord(), 64), z(rng)}, {clipOf(coord(), 64), clipOf(coord(), 64), z(rng)}}});
    }
    random.push_back(counted(lines, [width](GraphicsPipelineCreateInfo& i) {
      i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
      i.rasterization.lineWidth = width;
      i.rasterization.lineMode = LineMode::Bresenham;
      i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
    }));
  }
  const DriverPair rr = runBoth(customPlan(64, random), "bresenham-random");
  EXPECT_EQ(rr.c.coverageMismatches, 0u);
  EXPECT_EQ(rr.c.maxDifference, 0.0);
  EXPECT_EQ(rr.c.depthUlpsOverOne, 0u);
  EXPECT_GT(rr.c.coveredBoth, 2000u);
}

// D16: the depth compare ops against a slope, coplanar and crossing
// triangles, depth exactly on and beside D16 rounding ties, and constant and
// slope depth bias (r = 2^-16). Both drivers store the same 16-bit values.
TEST(Conformance, D16DepthSuite) {
  std::vector<DrawSpec> draws;
  DrawSpec base;
  base.primitives = {rect(0, 0, 64, 32, 64, 0.5f, {0.2f, 0.2f, 0.8f, 1})};
  draws.push_back(base);
  for (int op = VK_COMPARE_OP_NEVER; op <= VK_COMPARE_OP_ALWAYS; ++op) {
    DrawSpec d;
    const float x0 = 8.0f * float(op);
    // Depth across the strip from 0.5 - 3/65535 to 0.5 + 3/65535: D16 ties included.
    const float lo = 0.5f - 3.0f / 65535, hi = 0.5f + 3.0f / 65535;
    d.primitives = {{{{clipOf(x0, 64), clipOf(0, 64), lo}, {clipOf(x0, 64), clipOf(32, 64), lo}, {clipOf(x0 + 8, 64), clipOf(0, 64), hi},
                      {clipOf(x0 + 8, 64), clipOf(0, 64), hi}, {clipOf(x0, 64), clipOf(32, 64), lo}, {clipOf(x0 + 8, 64), clipOf(32, 64), hi}},
                     {0.9f, 0.1f * float(op), 0.2f, 1}}};
    d.state = [op](GraphicsPipelineCreateInfo& i) { i.depthStencil.depthCompareOp = VkCompareOp(op); };
    draws.push_back(d);
  }
  DrawSpec a, b, biased;  // crossing triangles, then a coplanar square pushed forward by bias
  a.primitives = {{{{clipOf(2, 64), clipOf(34, 64), 0.2f}, {clipOf(2, 64), clipOf(62, 64), 0.2f}, {clipOf(62, 64), clipOf(48, 64), 0.8f}}, {1, 0, 0, 1}}};
  b.primitives = {{{{clipOf(62, 64), clipOf(34, 64), 0.2f}, {clipOf(62, 64), clipOf(62, 64), 0.2f}, {clipOf(2, 64), clipOf(48, 64), 0.8f}}, {0, 1, 0, 1}}};
  biased.primitives = {rect(20, 36, 44, 60, 64, 0.5f, {1, 1, 0, 1})};
  for (DrawSpec* d : {&a, &b}) d->state = [](GraphicsPipelineCreateInfo& i) { i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS; };
  biased.state = [](GraphicsPipelineCreateInfo& i) {
    i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
    i.rasterization.depthBiasEnable = true;
    i.rasterization.depthBiasConstantFactor = -1.0f;
    i.rasterization.depthBiasSlopeFactor = -0.5f;
  };
  draws.insert(draws.end(), {a, b, a, biased});
  scene::FramePlan plan = customPlan(64, draws);
  plan.depthFormat = VK_FORMAT_D16_UNORM;
  for (scene::PlanPipeline& p : plan.pipelines) p.info.rendering.depthAttachmentFormat = VK_FORMAT_D16_UNORM;
  const DriverPair r = runBoth(plan, "d16");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_LE(r.c.maxDifference, 1.0);  // lavapipe-unorm-double-rounding of the colours
  EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
  ASSERT_TRUE(r.ours.ok && r.theirs.ok);
  for (float z : r.ours.depth) {  // every stored depth is a 16-bit value
    const double k = double(z) * 65535.0;
    EXPECT_NEAR(k, std::round(k), 1e-3);
  }
}

// Depth ordering with far/near ratios of 1e6 to 1e8 (near 0.01): squares at
// distances 1 to 1000 drawn far to near and near to far with LESS. Both
// drivers agree, and where they overlap the nearest square shows.
TEST(Conformance, DepthOrderingAtExtremeFarNearRatios) {
  for (double ratio : {1e6, 1e7, 1e8}) {
    const float nearPlane = 0.01f, farPlane = float(0.01 * ratio);
    const Mat4<float> vp = scene::perspective(1.0f, 1.0f, nearPlane, farPlane) * scene::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
    const float distances[] = {1000, 100, 10, 1};
    std::vector<DrawSpec> draws;
    for (int order = 0; order < 2; ++order) {  // far to near in the left half, near to far in the right
      for (int k = 0; k < 4; ++k) {
        const int i = order == 0 ? k : 3 - k;
        const float z = -distances[i], h = 0.3f * distances[i];  // each square covers the same part of the image
        const float x0 = order == 0 ? -0.9f : 0.1f, x1 = order == 0 ? -0.1f : 0.9f;
        Primitive p{{{x0 * h, -h, z}, {x0 * h, h, z}, {x1 * h, -h, z}, {x1 * h, -h, z}, {x0 * h, h, z}, {x1 * h, h, z}},
                    {0.2f + 0.25f * float(i), 0.9f - 0.2f * float(i), 0.5f, 1.0f}};
        DrawSpec d;
        d.primitives = {p};
        d.state = [](GraphicsPipelineCreateInfo& info) {
          info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
          info.rasterization.cullMode = VK_CULL_MODE_NONE;
        };
        draws.push_back(d);
      }
    }
    const std::string name = "depth-ratio-1e" + std::to_string(int(std::log10(ratio) + 0.5));
    const DriverPair r = runBoth(customPlan(64, draws, vp), name);
    EXPECT_EQ(r.c.coverageMismatches, 0u) << name;
    EXPECT_EQ(r.c.maxDifference, 0.0) << name;
    EXPECT_EQ(r.c.depthUlpsOverOne, 0u) << name;
    ASSERT_TRUE(r.ours.ok);
    // The nearest square (distance 1, i = 3) is the colour of both halves' centres.
    for (uint32_t x : {23u, 40u}) {
      const std::byte* px = &r.ours.color[(size_t{32} * 64 + x) * 4];
      EXPECT_EQ(std::to_integer<int>(px[0]), int(std::lround((0.2f + 0.75f) * 255))) << name << " x " << x;
    }
  }
}

// Denormal inputs: positions, colours and the depth of a few triangles
// carry denormal floats (about 1e-40). Both drivers cover the same pixels
// with the same colours; lavapipe stores a denormal depth as 0 where softvk
// keeps it (rule lavapipe-flushes-denormal-depth).
TEST(Conformance, DenormalInputs) {
  const float tiny = 1e-40f;  // denormal
  ASSERT_LT(tiny, std::numeric_limits<float>::min());
  DrawSpec d;
  d.primitives = {rect(4.5f, 4.5f, 30.5f, 30.5f, 64, tiny, {0.5f, tiny, 0.25f, 1}),
                  {{{tiny, tiny, 0.5f}, {clipOf(60, 64), tiny, 0.5f}, {tiny, clipOf(60, 64), 0.5f}}, {tiny, 0.75f, tiny, 1}},
                  {{{clipOf(40, 64), clipOf(8, 64), tiny}, {clipOf(40, 64) + tiny, clipOf(28, 64), tiny}, {clipOf(60, 64), clipOf(8, 64) - tiny, tiny}},
                   {1, 1, tiny, 1}}};
  d.state = [](GraphicsPipelineCreateInfo& info) { info.rasterization.cullMode = VK_CULL_MODE_NONE; };
  const DriverPair r = runBoth(customPlan(64, {d}), "denormals");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
  ASSERT_TRUE(r.ours.ok && r.theirs.ok);
  const size_t i = 10 * 64 + 10;  // inside the square at depth 1e-40
  EXPECT_EQ(r.ours.depth[i], tiny);
  EXPECT_EQ(r.theirs.depth[i], 0.0f);
  EXPECT_GT(r.c.coveredBoth, 1000u);
}

// `count` seeded random triangles, x and y in [-extent, extent], z in
// [z0, z1], each adding 1/255 with additive blending (a pixel hit twice or
// missed shows).
DrawSpec additiveRandomTriangles(unsigned seed, int count, float extent, float z0, float z1) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent), zf(z0, z1);
  const float step = 1.0f / 255.0f;
  DrawSpec d;
  d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
  for (int i = 0; i < count; ++i) {
    Primitive p;
    for (int k = 0; k < 3; ++k) p.vertices.push_back({u(rng), u(rng), zf(rng)});
    p.color = {step, step, step, step};
    d.primitives.push_back(p);
  }
  return d;
}

TEST(Conformance, NearPlaneCrossingsWithVerticesBehindTheEye) {
  // A perspective camera at the origin looking down -z; triangles with some
  // vertices behind it (w < 0) and some on the eye plane.
  const Mat4<float> vp = scene::perspective(1.2f, 1.0f, 0.1f, 50.0f) * scene::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  const float step = 1.0f / 255.0f;
  DrawSpec d = additiveRandomTriangles(77, 60, 3.0f, -8.0f, 3.0f);
  d.primitives.push_back({{{-1, -1, 0}, {1, -1, -2}, {0, 1, 2}}, {step, step, step, step}});  // a vertex on the eye plane (w = 0)
  const DriverPair r = runBoth(customPlan(128, {d}, vp), "near-plane");
  // softvk clips as lavapipe does (new vertices from the endpoint nearer the
  // plane, unfused viewport transform), so coverage, colour and depth match.
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
  EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
}

TEST(Conformance, PerspectiveTrianglesClippedAtTheSides) {
  // Every vertex in front of the near plane, w between 0.5 and 8, but the
  // triangles reach far beyond the x/y planes: the cut vertices have w != 1.
  const Mat4<float> vp = scene::perspective(1.0f, 1.0f, 0.1f, 50.0f) * scene::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  const DrawSpec d = additiveRandomTriangles(91, 60, 12.0f, -8.0f, -0.5f);
  const DriverPair r = runBoth(customPlan(128, {d}, vp), "side-clipped");
  EXPECT_GT(r.c.coveredBoth, 4000u);
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
  EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
}

TEST(Conformance, EveryDepthCompareOp) {
  for (int op = VK_COMPARE_OP_NEVER; op <= VK_COMPARE_OP_ALWAYS; ++op) {
    DrawSpec base, test;
    base.primitives = {rect(0, 0, 64, 64, 64, 0.5f, {1, 0, 0, 1})};
    // A slope in depth across x, from 0.2 to 0.8, tested against 0.5.
    test.primitives = {{{{-1, -1, 0.2f}, {-1, 1, 0.2f}, {1, -1, 0.8f}, {1, -1, 0.8f}, {-1, 1, 0.2f}, {1, 1, 0.8f}}, {0, 1, 0, 1}}};
    test.state = [op](GraphicsPipelineCreateInfo& i) { i.depthStencil.depthCompareOp = VkCompareOp(op); };
    const DriverPair r = runBoth(customPlan(64, {base, test}), "depth-op" + std::to_string(op));
    EXPECT_EQ(r.c.coverageMismatches, 0u) << op;
    EXPECT_EQ(r.c.maxDifference, 0.0) << op;
    EXPECT_EQ(r.c.depthUlpsOverOne, 0u) << op;
  }
}

// Every core blend factor.
constexpr VkBlendFactor kBlendFactors[] = {
    VK_BLEND_FACTOR_ZERO, VK_BLEND_FACTOR_ONE, VK_BLEND_FACTOR_SRC_COLOR, VK_BLEND_FACTOR_ONE_MINUS_SRC_COLOR,
    VK_BLEND_FACTOR_DST_COLOR, VK_BLEND_FACTOR_ONE_MINUS_DST_COLOR, VK_BLEND_FACTOR_SRC_ALPHA,
    VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA, VK_BLEND_FACTOR_DST_ALPHA, VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA,
    VK_BLEND_FACTOR_CONSTANT_COLOR, VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_COLOR, VK_BLEND_FACTOR_CONSTANT_ALPHA,
    VK_BLEND_FACTOR_ONE_MINUS_CONSTANT_ALPHA, VK_BLEND_FACTOR_SRC_ALPHA_SATURATE};

TEST(Conformance, BlendFactorsAndOps) {
  // Cells over a background: every factor as source (destination
  // ONE_MINUS_SRC_ALPHA), every factor as destination (source SRC_ALPHA),
  // and every op; lavapipe blends UNORM8 in 8-bit fixed point.
  std::vector<DrawSpec> draws;
  DrawSpec background;
  background.primitives = {rect(0, 0, 64, 64, 64, 0.5f, {0.2f, 0.5f, 0.9f, 0.3f})};
  draws.push_back(background);
  int cell = 0;
  auto add = [&](VkBlendFactor sf, VkBlendFactor df, VkBlendOp op) {
    const float x = float(cell % 8) * 8, y = float(cell / 8) * 8;
    ++cell;
    DrawSpec d;
    d.primitives = {rect(x + 1, y + 1, x + 7, y + 7, 64, 0.5f, {0.8f, 0.35f, 0.1f, 0.6f})};
    d.state = [=](GraphicsPipelineCreateInfo& i) {
      VkPipelineColorBlendAttachmentState b{};
      b.blendEnable = VK_TRUE;
      b.srcColorBlendFactor = b.srcAlphaBlendFactor = sf;
      b.dstColorBlendFactor = b.dstAlphaBlendFactor = df;
      b.colorBlendOp = b.alphaBlendOp = op;
      b.colorWriteMask = 0xf;
      i.colorBlendAttachments = {b};
      i.blendConstants = {0.25f, 0.5f, 0.75f, 0.4f};
    };
    draws.push_back(d);
  };
  for (VkBlendFactor f : kBlendFactors) add(f, VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA, VK_BLEND_OP_ADD);
  for (VkBlendFactor f : kBlendFactors) add(VK_BLEND_FACTOR_SRC_ALPHA, f, VK_BLEND_OP_ADD);
  for (int op = VK_BLEND_OP_ADD; op <= VK_BLEND_OP_MAX; ++op) {
    add(VK_BLEND_FACTOR_SRC_ALPHA, VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA, VkBlendOp(op));
  }
  const DriverPair r = runBoth(customPlan(64, draws), "blend");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  // Accepted difference lavapipe-8bit-blend: a quantized source and one
  // rounding per product compound to 2 LSB for some factor pairs.
  EXPECT_LE(r.c.maxDifference, 2.0);
  EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 0.95);
}

// Stencil on D24_UNORM_S8_UINT: every stencil op as the pass, fail and
// depth-fail op, the wrapping and clamping ops at 0 and 255, write and
// compare masks, every compare op against a reference below, equal to and
// above the stored value, separate front and back state, and a last draw
// masked by the result. The stencil aspects are read back and compared
// value for value, beside the colours.
TEST(Conformance, StencilOpsComparesMasksAndFaces) {
  constexpr uint32_t kSize = 96;
  constexpr uint32_t kSeed = 0x5a;
  std::vector<DrawSpec> draws;
  auto stencilState = [](VkStencilOpState front, std::optional<VkStencilOpState> back = {}) {
    return [=](GraphicsPipelineCreateInfo& i) {
      i.rendering.depthAttachmentFormat = i.rendering.stencilAttachmentFormat = VK_FORMAT_D24_UNORM_S8_UINT;
      i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
      i.depthStencil.stencilTestEnable = true;
      i.depthStencil.front = front;
      i.depthStencil.back = back.value_or(front);
    };
  };
  auto op = [](VkCompareOp compare, VkStencilOp pass, VkStencilOp fail, VkStencilOp depthFail, uint32_t ref,
               uint32_t writeMask = 0xff, uint32_t compareMask = 0xff) {
    return VkStencilOpState{fail, pass, depthFail, compare, compareMask, writeMask, ref};
  };
  int cell = 0;
  auto cellRect = [&](float z, Vec4<float> color, bool reversed = false) {
    const float x = float(cell % 12) * 8, y = float(cell / 12) * 8;
    ++cell;
    Primitive p = rect(x + 1, y + 1, x + 7, y + 7, kSize, z, color);
    if (reversed) std::reverse(p.vertices.begin(), p.vertices.end());
    return p;
  };
  // Seed: the whole target at depth 0.5 with stencil 0x5a.
  DrawSpec seed;
  seed.primitives = {rect(0, 0, float(kSize), float(kSize), kSize, 0.5f, {0.15f, 0.15f, 0.35f, 1})};
  seed.state = stencilState(op(VK_COMPARE_OP_ALWAYS, VK_STENCIL_OP_REPLACE, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, kSeed));
  draws.push_back(seed);
  const Vec4<float> green{0.2f, 0.9f, 0.3f, 1};
  for (int so = VK_STENCIL_OP_KEEP; so <= VK_STENCIL_OP_DECREMENT_AND_WRAP; ++so) {
    const auto s = VkStencilOp(so);
    const VkStencilOp k = VK_STENCIL_OP_KEEP;
    DrawSpec pass, fail, depthFail, masked;
    pass.primitives = {cellRect(0.3f, green)};
    pass.state = stencilState(op(VK_COMPARE_OP_ALWAYS, s, k, k, 0x33));
    fail.primitives = {cellRect(0.3f, green)};
    fail.state = stencilState(op(VK_COMPARE_OP_NEVER, k, s, k, 0x33));
    depthFail.primitives = {cellRect(0.7f, green)};
    depthFail.state = stencilState(op(VK_COMPARE_OP_ALWAYS, k, k, s, 0x33));
    masked.primitives = {cellRect(0.3f, green)};
    masked.state = stencilState(op(VK_COMPARE_OP_ALWAYS, s, k, k, 0x33, 0x0f));
    draws.insert(draws.end(), {pass, fail, depthFail, masked});
  }
  // Wrapping and clamping at both ends: set 0xff or 0x00, then step.
  for (const auto& [start, step] : {std::pair{0xffu, VK_STENCIL_OP_INCREMENT_AND_WRAP}, std::pair{0xffu, VK_STENCIL_OP_INCREMENT_AND_CLAMP},
                                    std::pair{0x00u, VK_STENCIL_OP_DECREMENT_AND_WRAP}, std::pair{0x00u, VK_STENCIL_OP_DECREMENT_AND_CLAMP}}) {
    const Primitive p = cellRect(0.4f, green);
    DrawSpec set, then;
    set.primitives = {p};
    set.state = stencilState(op(VK_COMPARE_OP_ALWAYS, VK_STENCIL_OP_REPLACE, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, start));
    then.primitives = {p};
    then.primitives[0].vertices = p.vertices;
    for (Vec3<float>& v : then.primitives[0].vertices) v.z = 0.3f;
    then.state = stencilState(op(VK_COMPARE_OP_ALWAYS, step, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, 0));
    draws.insert(draws.end(), {set, then});
  }
  // Every compare op against references below, equal to and above the seed,
  // and with a compare mask that hides the low bits; passing fragments draw
  // and increment.
  for (int cmp = VK_COMPARE_OP_NEVER; cmp <= VK_COMPARE_OP_ALWAYS; ++cmp) {
    for (const auto& [ref, mask] : {std::pair{kSeed - 1, 0xffu}, std::pair{kSeed, 0xffu}, std::pair{kSeed + 1, 0xffu}, std::pair{0x53u, 0xf0u}}) {
      DrawSpec d;
      d.primitives = {cellRect(0.3f, {0.9f, 0.6f, 0.1f, 1})};
      d.state = stencilState(op(VkCompareOp(cmp), VK_STENCIL_OP_INCREMENT_AND_CLAMP, VK_STENCIL_OP_DECREMENT_AND_CLAMP,
                                VK_STENCIL_OP_KEEP, ref, 0xff, mask));
      draws.push_back(d);
    }
  }
  // Front and back state differ: the same cell drawn in both windings.
  for (bool reversed : {false, true}) {
    DrawSpec d;
    d.primitives = {cellRect(0.3f, {0.8f, 0.2f, 0.8f, 1}, reversed)};
    d.state = stencilState(op(VK_COMPARE_OP_ALWAYS, VK_STENCIL_OP_INVERT, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, 0),
                           op(VK_COMPARE_OP_ALWAYS, VK_STENCIL_OP_REPLACE, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, 0x11));
    draws.push_back(d);
  }
  // A final draw over everything, shown only where the stencil still holds
  // the seed, with depth off.
  DrawSpec reveal;
  reveal.primitives = {rect(0, 0, float(kSize), float(kSize), kSize, 0.1f, {1, 1, 1, 1})};
  reveal.state = [inner = stencilState(op(VK_COMPARE_OP_EQUAL, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, VK_STENCIL_OP_KEEP, kSeed))](
                     GraphicsPipelineCreateInfo& i) {
    inner(i);
    i.depthStencil.depthTestEnable = false;
    i.depthStencil.depthWriteEnable = false;
  };
  draws.push_back(reveal);
  ASSERT_LE(cell, 12 * 12);
  scene::FramePlan plan = customPlan(kSize, draws);
  plan.depthFormat = VK_FORMAT_D24_UNORM_S8_UINT;
  plan.passes[0].clearStencil = 0x07;
  const DriverPair r = runBoth(plan, "stencil");
  EXPECT_TRUE(r.c.stencilCompared);
  EXPECT_EQ(r.c.stencilMismatches, 0u);
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  // Accepted difference lavapipe-unorm-double-rounding: 0.9, 0.3 and 0.1
  // land on ties after fl(f·255), and D24 depth after fl(z·(2^24-1)).
  EXPECT_LE(r.c.maxDifference, 1.0);
  EXPECT_LE(r.c.maxDepthDifference, 1.0001 / 16777215.0);
}

TEST(Conformance, StencilPlanErrorsAreClear) {
  // A plan asking for a depth format neither executor renders is refused by
  // both with the same message.
  scene::FramePlan plan = customPlan(16, {});
  plan.depthFormat = VK_FORMAT_R8G8B8A8_UNORM;
  const scene::RenderOutput ours = scene::executePlan(plan, 1);
  EXPECT_FALSE(ours.ok);
  EXPECT_NE(ours.error.find("FramePlan::depthFormat"), std::string::npos) << ours.error;
  const LavapipeOutput theirs = renderOnLavapipe(plan, {});
  EXPECT_FALSE(theirs.image.ok);
  EXPECT_EQ(theirs.image.error, ours.error);
}

TEST(Conformance, EveryBlendFactorPairAndOp) {
  // The whole matrix: 15 source × 15 destination factors × 5 ops, one 6×6
  // cell each, with the alpha factors swapped against the colour ones so
  // the alpha equation is exercised independently.
  constexpr uint32_t kGrid = 34, kCell = 6, kSize = kGrid * kCell;
  std::vector<DrawSpec> draws;
  DrawSpec background;
  background.primitives = {rect(0, 0, float(kSize), float(kSize), kSize, 0.5f, {0.2f, 0.55f, 0.85f, 0.35f})};
  draws.push_back(background);
  uint32_t cell = 0;
  for (int op = VK_BLEND_OP_ADD; op <= VK_BLEND_OP_MAX; ++op) {
    for (VkBlendFactor sf : kBlendFactors) {
      for (VkBlendFactor df : kBlendFactors) {
        const float x = float(cell % kGrid * kCell), y = float(cell / kGrid * kCell);
        ++cell;
        DrawSpec d;
        d.primitives = {rect(x + 1, y + 1, x + kCell - 1, y + kCell - 1, kSize, 0.5f, {0.8f, 0.35f, 0.15f, 0.6f})};
        d.state = [=](GraphicsPipelineCreateInfo& i) {
          VkPipelineColorBlendAttachmentState b{};
          b.blendEnable = VK_TRUE;
          b.srcColorBlendFactor = b.dstAlphaBlendFactor = sf;
          b.dstColorBlendFactor = b.srcAlphaBlendFactor = df;
          b.colorBlendOp = b.alphaBlendOp = VkBlendOp(op);
          b.colorWriteMask = 0xf;
          i.colorBlendAttachments = {b};
          i.blendConstants = {0.25f, 0.5f, 0.75f, 0.4f};
        };
        draws.push_back(d);
      }
    }
  }
  ASSERT_LE(cell, kGrid * kGrid);
  const DriverPair r = runBoth(customPlan(kSize, draws), "blend-matrix");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  // Accepted difference lavapipe-8bit-blend: measured at most 1 LSB on this
  // matrix (12.4% of pixels).
  EXPECT_LE(r.c.maxDifference, 1.0);
}

TEST(Conformance, LinesOfSeveralWidthsAndPoints) {
  std::vector<DrawSpec> draws;
  const float widths[] = {1.0f, 2.0f, 3.0f, 5.0f};
  for (int k = 0; k < 4; ++k) {
    DrawSpec d;
    const float y = 8.25f + 14 * float(k);
    d.primitives = {{{{clipOf(2.0f, 64), clipOf(y, 64), 0.5f}, {clipOf(61.3f, 64), clipOf(y + 4.6f, 64), 0.5f}}, {1, 1, 1, 1}},
                    {{{clipOf(30.5f, 64), clipOf(y - 3, 64), 0.5f}, {clipOf(33.0f, 64), clipOf(y + 9, 64), 0.5f}}, {1, 0, 0, 1}}};
    const float w = widths[k];
    d.state = [w](GraphicsPipelineCreateInfo& i) {
      i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
      i.rasterization.lineWidth = w;
    };
    draws.push_back(d);
  }
  DrawSpec points;
  for (int k = 0; k < 20; ++k) points.primitives.push_back({{{clipOf(3.3f + 3 * float(k), 64), clipOf(60.7f, 64), 0.5f}}, {0, 1, 0, 1}});
  points.state = [](GraphicsPipelineCreateInfo& i) { i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_POINT_LIST; };
  draws.push_back(points);
  const DriverPair r = runBoth(customPlan(64, draws), "lines-points");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
}

TEST(Conformance, ShadowsAndAlphaStack) {
  scene::Scene s;
  s.image = {256, 256, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 1}};
  s.camera.eye = {0, 4, 5};
  scene::Light l;
  l.position = {3, 6, 2};
  l.shadows = true;
  s.lights = {l};
  scene::Object floor;
  floor.mesh.generator = "plane";
  floor.mesh.size = 6;
  floor.castsShadows = false;
  scene::Object ball;
  ball.mesh.generator = "sphere";
  ball.mesh.radius = 0.7f;
  ball.transform.translate = {0, 1, 0};
  ball.material.specular = {0.5f, 0.5f, 0.5f};
  s.objects = {floor, ball};
  for (int k = 0; k < 4; ++k) {  // an alpha stack of planes in front of the ball
    scene::Object glass;
    glass.mesh.generator = "plane";
    glass.mesh.size = 1.2f;
    glass.transform.rotateDegrees = {60, 0, 0};
    glass.transform.translate = {-1.2f + 0.6f * float(k), 1.2f, 1.5f + 0.3f * float(k)};
    glass.material.diffuse = {0.2f * float(k), 0.5f, 1.0f - 0.2f * float(k)};
    glass.material.alpha = 0.35f;
    glass.cull = false;
    s.objects.push_back(glass);
  }
  for (bool pcf : {false, true}) {
    s.pcf = pcf;
    for (scene::ShadingMode m : {scene::ShadingMode::Phong, scene::ShadingMode::Gouraud, scene::ShadingMode::Cel}) {
      const DriverPair r = runScene(s, std::string("shadows-") + scene::shadingModeName(m) + (pcf ? "-pcf" : ""), m);
      const double covered = double(std::max<uint64_t>(r.c.coveredBoth, 1));
      EXPECT_LE(double(r.c.coverageMismatches) / covered, 1e-3);
      EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 0.995);
      EXPECT_EQ(r.c.depthUlpsOverOne, 0u);
    }
  }
}

// ---------------------------------------------------------------------------
// Hard cases on both drivers (issue: accuracy). softvk's invariants are
// asserted; lavapipe's behaviour on the same input is printed beside them
// ("hard-case ..." lines) and its images land in the report folder.

// Hits per pixel of an additive 1/255 render (red channel).
std::vector<int> hitsOf(const scene::RenderOutput& r) {
  const std::vector<uint8_t> px = scene::toRgba8(r.format, r.color, r.width, r.height);
  std::vector<int> h(px.size() / 4);
  for (size_t i = 0; i < h.size(); ++i) h[i] = px[i * 4];
  return h;
}

struct HitStats {
  uint64_t zero = 0, one = 0, more = 0;
};
HitStats hitStats(const std::vector<int>& h, const std::function<bool(size_t)>& inside) {
  HitStats s;
  for (size_t i = 0; i < h.size(); ++i) {
    if (!inside(i)) continue;
    (h[i] == 0 ? s.zero : h[i] == 1 ? s.one : s.more) += 1;
  }
  return s;
}

void printHits(const char* name, const HitStats& ours, const HitStats& theirs) {
  std::printf("hard-case %-26s softvk: %llu once, %llu missed, %llu twice+ | lavapipe: %llu once, %llu missed, %llu twice+\n", name,
              static_cast<unsigned long long>(ours.one), static_cast<unsigned long long>(ours.zero),
              static_cast<unsigned long long>(ours.more), static_cast<unsigned long long>(theirs.one),
              static_cast<unsigned long long>(theirs.zero), static_cast<unsigned long long>(theirs.more));
}

// Channels of a float render that are NaN or infinite.
uint64_t nonFiniteChannels(const scene::RenderOutput& o) {
  const auto* f = reinterpret_cast<const float*>(o.color.data());
  uint64_t n = 0;
  for (size_t i = 0; i < o.color.size() / 4; ++i) n += std::isfinite(f[i]) ? 0 : 1;
  return n;
}

TEST(HardCasesOnBothDrivers, HugeClipCoordinatesCoverEveryPixelOnce) {
  // Two triangles sharing the diagonal, vertices at ±M in clip space (w = 1),
  // far outside the viewport and lavapipe's guard band.
  for (float m : {1e6f, 1e7f, 1e8f, 1e9f}) {
    DrawSpec d;
    d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
    const float step = 1.0f / 255.0f;
    d.primitives = {{{{-m, -m, 0.5f}, {-m, m, 0.5f}, {m, -m, 0.5f}, {m, -m, 0.5f}, {-m, m, 0.5f}, {m, m, 0.5f}}, {step, step, step, step}}};
    const std::string name = "huge-" + std::to_string(int(std::log10(m)));
    const DriverPair r = runBoth(customPlan(64, {d}), name);
    if (!r.ours.ok || !r.theirs.ok) continue;
    const HitStats ours = hitStats(hitsOf(r.ours), [](size_t) { return true; });
    const HitStats theirs = hitStats(hitsOf(r.theirs), [](size_t) { return true; });
    printHits(name.c_str(), ours, theirs);
    EXPECT_EQ(ours.one, 64u * 64u) << name;
  }
}

TEST(HardCasesOnBothDrivers, ThousandTriangleFanAroundAPixelCentre) {
  // 1200 triangles around the centre of pixel (32, 32): inside the fan's
  // inscribed disc every pixel is hit exactly once.
  constexpr uint32_t kSize = 64;
  constexpr int kCount = 1200;
  const float cx = clipOf(32.5f, kSize), cy = clipOf(32.5f, kSize), radius = 0.8f;
  DrawSpec d;
  d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
  const float step = 1.0f / 255.0f;
  Primitive p;
  p.color = {step, step, step, step};
  for (int k = 0; k < kCount; ++k) {
    const double a0 = 2 * std::numbers::pi * k / kCount, a1 = 2 * std::numbers::pi * (k + 1) / kCount;
    p.vertices.push_back({cx, cy, 0.5f});
    p.vertices.push_back({cx + radius * float(std::cos(a0)), cy + radius * float(std::sin(a0)), 0.5f});
    p.vertices.push_back({cx + radius * float(std::cos(a1)), cy + radius * float(std::sin(a1)), 0.5f});
  }
  d.primitives = {p};
  const DriverPair r = runBoth(customPlan(kSize, {d}), "fan-1200");
  ASSERT_TRUE(r.ours.ok && r.theirs.ok);
  const double inner = radius * std::cos(std::numbers::pi / kCount) * kSize / 2 - 1.0;  // pixels, with a margin
  auto inside = [&](size_t i) {
    const double x = double(i % kSize) + 0.5 - 32.5, y = double(i / kSize) + 0.5 - 32.5;
    return x * x + y * y < inner * inner;
  };
  const HitStats ours = hitStats(hitsOf(r.ours), inside), theirs = hitStats(hitsOf(r.theirs), inside);
  printHits("fan-1200", ours, theirs);
  EXPECT_EQ(ours.zero, 0u);
  EXPECT_EQ(ours.more, 0u);
  EXPECT_GT(ours.one, 1800u);  // π·(25.6 - 1)² ≈ 1901 pixels
  EXPECT_EQ(r.c.coverageMismatches, 0u);
}

TEST(HardCasesOnBothDrivers, SliversNeedlesAndCollinearTriangles) {
  // Area below 1/256 pixel, needles across the screen, collinear and
  // repeated vertices; coverage compared with lavapipe, and no pixel hit by
  // a zero-area triangle.
  constexpr uint32_t kSize = 128;
  const float step = 1.0f / 255.0f;
  DrawSpec d;
  d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
  Primitive slivers{{}, {step, step, step, step}};
  for (int k = 0; k < 40; ++k) {
    // Through a row of pixel centres, from 1/640 to 1/16 pixel high (below
    // 1/256 they snap to nothing).
    const float y = clipOf(2.5f + 3.0f * float(k), kSize), x0 = clipOf(1.0f, kSize), x1 = clipOf(127.0f, kSize);
    const float thin = float(k + 1) / 640.0f * (2.0f / float(kSize));
    slivers.vertices.insert(slivers.vertices.end(), {{x0, y, 0.5f}, {x1, y + thin, 0.5f}, {x1, y - thin, 0.5f}});
  }
  Primitive degenerate{{}, {step, step, step, step}};
  for (int k = 0; k < 20; ++k) {
    const float a = clipOf(float(k) * 6.0f + 0.5f, kSize), b = clipOf(float(k) * 6.0f + 3.5f, kSize);
    degenerate.vertices.insert(degenerate.vertices.end(), {{a, a, 0.5f}, {b, b, 0.5f}, {(a + b) / 2, (a + b) / 2, 0.5f}});  // collinear
    degenerate.vertices.insert(degenerate.vertices.end(), {{a, b, 0.5f}, {a, b, 0.5f}, {b, a, 0.5f}});                    // repeated vertex
  }
  d.primitives = {slivers, degenerate};
  const DriverPair r = runBoth(customPlan(kSize, {d}), "slivers");
  ASSERT_TRUE(r.ours.ok && r.theirs.ok);
  std::printf("hard-case %-26s coverage mismatches %llu, max difference %.0f LSB\n", "slivers",
              static_cast<unsigned long long>(r.c.coverageMismatches), r.c.maxDifference);
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_EQ(r.c.maxDifference, 0.0);
}

TEST(HardCasesOnBothDrivers, NaNAndInfinitePositionsDrawNothing) {
  // Triangles with a NaN or ±Inf coordinate beside a normal one: neither
  // driver crashes; softvk drops exactly the bad ones.
  constexpr uint32_t kSize = 32;
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  DrawSpec d;
  d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
  const float step = 1.0f / 255.0f;
  Primitive p = rect(4, 4, 28, 28, kSize, 0.5f, {step, step, step, step});
  for (float bad : {nan, inf, -inf}) {
    p.vertices.insert(p.vertices.end(), {{bad, -1, 0.5f}, {-1, 1, 0.5f}, {1, 1, 0.5f}});
    p.vertices.insert(p.vertices.end(), {{-1, -1, bad}, {-1, 1, 0.5f}, {1, -1, 0.5f}});
  }
  d.primitives = {p};
  const DriverPair r = runBoth(customPlan(kSize, {d}), "nan-inf");
  ASSERT_TRUE(r.ours.ok) << r.ours.error;
  const auto inRect = [](size_t i) {
    const size_t x = i % kSize, y = i / kSize;
    return x >= 4 && x < 28 && y >= 4 && y < 28;
  };
  const HitStats oursIn = hitStats(hitsOf(r.ours), inRect);
  const HitStats oursOut = hitStats(hitsOf(r.ours), [&](size_t i) { return !inRect(i); });
  EXPECT_EQ(oursIn.one, 24u * 24u);
  EXPECT_EQ(oursOut.one + oursOut.more, 0u);
  if (r.theirs.ok) {
    const HitStats theirsIn = hitStats(hitsOf(r.theirs), inRect);
    const HitStats theirsOut = hitStats(hitsOf(r.theirs), [&](size_t i) { return !inRect(i); });
    std::printf("hard-case %-26s softvk: rect %llu/576 once, %llu pixels outside | lavapipe: rect %llu/576 once, %llu pixels outside\n",
                "nan-inf", static_cast<unsigned long long>(oursIn.one), static_cast<unsigned long long>(oursOut.one + oursOut.more),
                static_cast<unsigned long long>(theirsIn.one), static_cast<unsigned long long>(theirsOut.one + theirsOut.more));
  }
}

TEST(HardCasesOnBothDrivers, ExtremeLightingStaysFiniteAndClamped) {
  // Light exactly at a vertex (d = 0), shininess 0 and 10000, attenuation
  // making the light 1e12 times brighter, emission above 1, flipped and
  // zero-length normals: on a float target both drivers must write finite
  // colours in [0,1] (shading.md's clamp).
  const fs::path dir = fs::path(SOFTVK_CONFORMANCE_REPORT_DIR) / "hard-case-inputs";
  fs::create_directories(dir);
  {
    // Two triangles: one with flipped normals, one with zero-length ones.
    std::ofstream ply(dir / "bad_normals.ply");
    ply << "ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\n"
           "property float nx\nproperty float ny\nproperty float nz\nelement face 2\nproperty list uchar int vertex_indices\n"
           "end_header\n"
           "-1 0 0 0 0 -1\n0 1 0 0 0 -1\n-1 1 0 0 0 -1\n"
           "0 0 0 0 0 0\n1 1 0 0 0 0\n0 1 0 0 0 0\n"
           "3 0 2 1\n3 3 5 4\n";
  }
  for (float shininess : {0.0f, 10000.0f}) {
    scene::Scene s;
    s.image = {96, 96, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 1}};
    s.camera.eye = {0, 0.5f, 3};
    s.camera.target = {0, 0.3f, 0};
    scene::Object ball;
    ball.name = "ball";
    ball.mesh.generator = "sphere";
    ball.mesh.radius = 0.5f;
    ball.material.specular = {1, 1, 1};
    ball.material.shininess = shininess;
    ball.material.emission = {0.5f, 1.5f, 3.0f};
    scene::Object tris;
    tris.name = "bad normals";
    tris.mesh.file = (dir / "bad_normals.ply").string();
    tris.cull = false;
    tris.material.specular = {1, 1, 1};
    tris.material.shininess = shininess;
    s.objects = {ball, tris};
    scene::Light atVertex;
    atVertex.position = {0, 0.5f, 0};  // the sphere's north pole, a vertex
    scene::Light blinding;
    blinding.position = {2, 2, 2};
    blinding.attenuation = {1e-12f, 0, 0};
    s.lights = {atVertex, blinding};
    for (scene::ShadingMode m : {scene::ShadingMode::Flat, scene::ShadingMode::Gouraud, scene::ShadingMode::Phong, scene::ShadingMode::Cel}) {
      const std::string name = std::string("lighting-") + scene::shadingModeName(m) + "-n" + std::to_string(int(shininess));
      const DriverPair r = runScene(s, name, m);
      if (!r.ours.ok || !r.theirs.ok) continue;
      auto check = [](const scene::RenderOutput& o, uint64_t& bad) {
        const auto* f = reinterpret_cast<const float*>(o.color.data());
        for (size_t i = 0; i < o.color.size() / 4; ++i) {
          if (!(f[i] >= 0.0f && f[i] <= 1.0f)) ++bad;
        }
      };
      uint64_t oursBad = 0, theirsBad = 0;
      check(r.ours, oursBad);
      check(r.theirs, theirsBad);
      std::printf("hard-case %-26s softvk: %llu channels non-finite or outside [0,1] | lavapipe: %llu\n", name.c_str(),
                  static_cast<unsigned long long>(oursBad), static_cast<unsigned long long>(theirsBad));
      EXPECT_EQ(oursBad, 0u) << name;
      EXPECT_EQ(r.c.coverageMismatches, 0u) << name;
      EXPECT_EQ(r.c.depthUlpsOverOne, 0u) << name;
    }
  }
}

TEST(HardCasesOnBothDrivers, SubPixelMotionChangesCoverageMonotonically) {
  // A triangle swept right across two pixels in steps of 16/512 pixel:
  // every pixel enters the coverage at most once and leaves at most once.
  constexpr uint32_t kSize = 16;
  constexpr int kSamples = 64;
  std::vector<std::vector<int>> ours(kSize * kSize), theirs(kSize * kSize);
  for (int s = 0; s < kSamples; ++s) {
    const float dx = float(s * 16) / 512.0f;
    DrawSpec d;
    d.primitives = {{{{clipOf(3.3f + dx, kSize), clipOf(2.1f, kSize), 0.5f},
                      {clipOf(5.2f + dx, kSize), clipOf(13.7f, kSize), 0.5f},
                      {clipOf(11.9f + dx, kSize), clipOf(6.4f, kSize), 0.5f}},
                     {1, 1, 1, 1}}};
    const DriverPair r = runBoth(customPlan(kSize, {d}), "motion-" + std::to_string(s));
    ASSERT_TRUE(r.ours.ok && r.theirs.ok);
    for (size_t i = 0; i < kSize * kSize; ++i) {
      ours[i].push_back(r.ours.depth[i] < 1.0f ? 1 : 0);
      theirs[i].push_back(r.theirs.depth[i] < 1.0f ? 1 : 0);
    }
  }
  auto nonMonotonic = [](const std::vector<std::vector<int>>& seq) {
    uint64_t bad = 0;
    for (const auto& px : seq) {
      int transitions = 0;
      for (size_t k = 1; k < px.size(); ++k) transitions += px[k] != px[k - 1] ? 1 : 0;
      bad += transitions > 2 ? 1 : 0;
    }
    return bad;
  };
  const uint64_t oursBad = nonMonotonic(ours), theirsBad = nonMonotonic(theirs);
  std::printf("hard-case %-26s softvk: %llu pixels non-monotonic | lavapipe: %llu\n", "sub-pixel-motion",
              static_cast<unsigned long long>(oursBad), static_cast<unsigned long long>(theirsBad));
  EXPECT_EQ(oursBad, 0u);
}

TEST(HardCasesOnBothDrivers, CoplanarDepthFarFromTheEyeAndFarPlaneCrossings) {
  // near 0.01, far 1000: a plane 500 units away drawn red with LESS, then
  // again green with LESS_OR_EQUAL, must be green everywhere (identical
  // vertices give identical depth); triangles crossing the far plane are
  // clipped there.
  const Mat4<float> vp = scene::perspective(1.0f, 1.0f, 0.01f, 1000.0f) * scene::lookAt({0, 0, 0}, {0, 0, -1}, {0, 1, 0});
  constexpr uint32_t kSize = 64;
  const float z = -500.0f, e = 200.0f;
  auto plane = [&](Vec4<float> color) {
    return Primitive{{{-e, -e, z}, {-e, e, z}, {e, -e, z}, {e, -e, z}, {-e, e, z}, {e, e, z * 1.0001f}}, color};
  };
  DrawSpec red, green, far;
  red.primitives = {plane({1, 0, 0, 1})};
  red.state = [](GraphicsPipelineCreateInfo& i) { i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS; };
  green.primitives = {plane({0, 1, 0, 1})};
  green.state = [](GraphicsPipelineCreateInfo& i) { i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL; };
  // Reaching from 400 to 3000 away: the far plane cuts it.
  far.primitives = {{{{-100, -200, -400}, {1000, 0, -3000}, {-100, 200, -400}}, {0, 0, 1, 1}}};
  far.state = [](GraphicsPipelineCreateInfo& i) { i.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS; };
  const DriverPair r = runBoth(customPlan(kSize, {red, green, far}, vp), "coplanar-far");
  ASSERT_TRUE(r.ours.ok && r.theirs.ok);
  auto redPixels = [](const scene::RenderOutput& o) {
    const std::vector<uint8_t> px = scene::toRgba8(o.format, o.color, o.width, o.height);
    uint64_t n = 0;
    for (size_t i = 0; i < px.size(); i += 4) n += px[i] > 128 && px[i + 1] < 128 ? 1 : 0;
    return n;
  };
  const uint64_t oursRed = redPixels(r.ours), theirsRed = redPixels(r.theirs);
  std::printf("hard-case %-26s softvk: %llu red (z-fighting) pixels | lavapipe: %llu; coverage mismatches %llu\n", "coplanar-far",
              static_cast<unsigned long long>(oursRed), static_cast<unsigned long long>(theirsRed),
              static_cast<unsigned long long>(r.c.coverageMismatches));
  EXPECT_EQ(oursRed, 0u);
  EXPECT_GT(r.c.coveredBoth, 1000u);
  EXPECT_EQ(r.c.coverageMismatches, 0u);
}

TEST(HardCasesOnBothDrivers, ClosedSphereAtSubPixelOffsetsIsWatertight) {
  // A closed sphere (no culling, additive): every pixel is covered by the
  // front and the back exactly once each, so 0 or 2 hits, never 1 or 3.
  constexpr uint32_t kSize = 64;
  const scene::Mesh sphere = scene::makeSphere(0.7f, 40, 20);
  uint64_t oursBad = 0, theirsBad = 0;
  for (int k = 0; k < 4; ++k) {
    const float off = float(k) / 8.0f * (2.0f / float(kSize));  // k/8 pixel
    Primitive p;
    const float step = 1.0f / 255.0f;
    p.color = {step, step, step, step};
    for (uint32_t idx : sphere.indices) {
      const Vec3<float>& v = sphere.positions[idx];
      p.vertices.push_back({v.x + off, v.y + off * 0.37f, 0.5f + 0.25f * v.z});
    }
    DrawSpec d;
    d.primitives = {p};
    d.state = [](GraphicsPipelineCreateInfo& i) { i.colorBlendAttachments = {additiveBlend()}; };
    const DriverPair r = runBoth(customPlan(kSize, {d}), "sphere-offset-" + std::to_string(k));
    ASSERT_TRUE(r.ours.ok && r.theirs.ok);
    uint64_t twice = 0;
    for (int h : hitsOf(r.ours)) {
      oursBad += (h == 1 || h > 2) ? 1 : 0;
      twice += h == 2 ? 1 : 0;
    }
    EXPECT_GT(twice, 1200u);  // π·22² ≈ 1500 pixels inside the silhouette
    for (int h : hitsOf(r.theirs)) theirsBad += (h == 1 || h > 2) ? 1 : 0;
    EXPECT_EQ(r.c.coverageMismatches, 0u);
  }
  std::printf("hard-case %-26s softvk: %llu pixels hit once or 3+ times | lavapipe: %llu\n", "sphere-sub-pixel",
              static_cast<unsigned long long>(oursBad), static_cast<unsigned long long>(theirsBad));
  EXPECT_EQ(oursBad, 0u);
}

TEST(HardCasesOnBothDrivers, NaNAndInfiniteUniformsNeverReachTheFramebuffer) {
  // NaN in a material colour and in the shininess, an infinite light
  // position and attenuation: on a float target every channel either
  // driver writes is finite.
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  scene::Scene s;
  s.image = {64, 64, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 1}};
  s.camera.eye = {0, 0, 3};
  scene::Object ball;
  ball.mesh.generator = "sphere";
  ball.material.diffuse = {nan, 0.5f, 0.5f};
  ball.material.specular = {1, 1, 1};
  ball.material.shininess = nan;
  s.objects = {ball};
  scene::Light l1, l2;
  l1.position = {inf, 1, 1};
  l2.attenuation = {0, inf, 0};
  s.lights = {l1, l2};
  for (scene::ShadingMode m : {scene::ShadingMode::Flat, scene::ShadingMode::Gouraud, scene::ShadingMode::Phong, scene::ShadingMode::Cel}) {
    const std::string name = std::string("nan-uniforms-") + scene::shadingModeName(m);
    const DriverPair r = runScene(s, name, m);
    ASSERT_TRUE(r.ours.ok && r.theirs.ok);
    const uint64_t ours = nonFiniteChannels(r.ours), theirs = nonFiniteChannels(r.theirs);
    std::printf("hard-case %-26s softvk: %llu non-finite channels | lavapipe: %llu; coverage mismatches %llu\n", name.c_str(),
                static_cast<unsigned long long>(ours), static_cast<unsigned long long>(theirs),
                static_cast<unsigned long long>(r.c.coverageMismatches));
    EXPECT_EQ(ours, 0u) << name;
    EXPECT_GT(r.c.coveredBoth, 500u) << name;
  }
}

TEST(HardCasesOnBothDrivers, DepthBiasExtremesStayInRange) {
  // Constant and slope factors of ±1e30 (and a clamp): on D32_SFLOAT every
  // stored depth stays finite and in [0,1].
  constexpr uint32_t kSize = 32;
  const float tilt[] = {-0.9f, 0.2f, 0.9f};
  for (const auto& [constant, slope, clamp] : {std::tuple{1e30f, 1e30f, 0.0f}, std::tuple{-1e30f, -1e30f, 0.0f},
                                               std::tuple{1e30f, -1e30f, 0.25f}}) {
    DrawSpec biased;
    biased.primitives = {{{{-1, -1, tilt[1]}, {-1, 1, tilt[0]}, {1, -1, tilt[2]}, {1, -1, tilt[2]}, {-1, 1, tilt[0]}, {1, 1, tilt[1]}},
                          {0.2f, 0.4f, 0.8f, 1}}};
    biased.state = [=](GraphicsPipelineCreateInfo& i) {
      i.rasterization.depthBiasEnable = true;
      i.rasterization.depthBiasConstantFactor = constant;
      i.rasterization.depthBiasSlopeFactor = slope;
      i.rasterization.depthBiasClamp = clamp;
    };
    const std::string name = "bias-" + std::to_string(int(constant > 0)) + std::to_string(int(slope > 0)) + (clamp > 0 ? "-clamp" : "");
    const DriverPair r = runBoth(customPlan(kSize, {biased}), name);
    ASSERT_TRUE(r.ours.ok && r.theirs.ok);
    auto outOfRange = [](const scene::RenderOutput& o) {
      uint64_t n = 0;
      for (float d : o.depth) n += (d >= 0.0f && d <= 1.0f) ? 0 : 1;
      return n;
    };
    const uint64_t ours = outOfRange(r.ours), theirs = outOfRange(r.theirs);
    std::printf("hard-case %-26s softvk: %llu depths outside [0,1] | lavapipe: %llu; coverage mismatches %llu, max depth difference %g\n",
                name.c_str(), static_cast<unsigned long long>(ours), static_cast<unsigned long long>(theirs),
                static_cast<unsigned long long>(r.c.coverageMismatches), r.c.maxDepthDifference);
    EXPECT_EQ(ours, 0u) << name;
  }
}

TEST(HardCasesOnBothDrivers, NaNNormalsAndTextureCoordinates) {
  // Every third vertex of a lit, textured sphere gets a NaN normal and an
  // infinite texture coordinate: no non-finite channel on a float target.
  scene::Scene s;
  s.image = {64, 64, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 1}};
  s.camera.eye = {0, 0, 3};
  scene::Object ball;
  ball.mesh.generator = "sphere";
  ball.material.specular = {1, 1, 1};
  scene::TextureStage checker;
  checker.procedural = "checker";
  ball.material.stages = {checker};
  s.objects = {ball};
  s.lights = {scene::Light{}};
  const float nan = std::numeric_limits<float>::quiet_NaN(), inf = std::numeric_limits<float>::infinity();
  for (scene::ShadingMode m : {scene::ShadingMode::Gouraud, scene::ShadingMode::Phong}) {
    scene::FramePlan plan = planOf(s, m);
    ASSERT_FALSE(plan.objects.empty());
    for (size_t i = 0; i < plan.objects[0].vertices.size(); i += 3) {
      scene::PlanVertex& v = plan.objects[0].vertices[i];
      v.normal[0] = nan;
      v.uv[1] = inf;
    }
    const std::string name = std::string("nan-normals-uv-") + scene::shadingModeName(m);
    const DriverPair r = runBoth(plan, name);
    ASSERT_TRUE(r.ours.ok && r.theirs.ok);
    const uint64_t ours = nonFiniteChannels(r.ours), theirs = nonFiniteChannels(r.theirs);
    std::printf("hard-case %-26s softvk: %llu non-finite channels | lavapipe: %llu; coverage mismatches %llu\n", name.c_str(),
                static_cast<unsigned long long>(ours), static_cast<unsigned long long>(theirs),
                static_cast<unsigned long long>(r.c.coverageMismatches));
    EXPECT_EQ(ours, 0u) << name;
    EXPECT_GT(r.c.coveredBoth, 500u) << name;
  }
}

}  // namespace
}  // namespace softvk::conformance

namespace softvk::conformance {
namespace {

// The checked-in list parses, and a malformed line is an error naming it.
TEST(AcceptedDifferences, TheListParsesAndMalformedLinesNameTheLine) {
  EXPECT_GE(acceptedDifferences().size(), 8u);
  const fs::path dir = fs::temp_directory_path() / "softvk-expected-diffs";
  fs::create_directories(dir);
  const std::pair<const char*, const char*> bad[] = {
      {"demo | rule | colour<=2\n", ":1: expected 4 columns"},
      {"# comment\n\ndemo | rule | shading | why\n", ":3: unknown effect \"shading\""},
      {"demo | rule | colour<=x | why\n", "unknown effect \"colour<=x\""},
      {"demo | rule |  | why\n", "no effects"},
      {" | rule | depth | why\n", "empty scenes, rule or reason"},
  };
  for (const auto& [text, message] : bad) {
    const fs::path f = dir / "diffs.txt";
    std::ofstream(f) << text;
    std::vector<AcceptedDifference> out;
    std::string error;
    EXPECT_FALSE(loadAcceptedDifferences(f.string(), out, error)) << text;
    EXPECT_NE(error.find(message), std::string::npos) << error;
  }
  std::vector<AcceptedDifference> out;
  std::string error;
  EXPECT_FALSE(loadAcceptedDifferences((dir / "missing.txt").string(), out, error));
  EXPECT_NE(error.find("cannot open"), std::string::npos) << error;
}

// Each mismatching pixel goes to the first applicable rule that explains its
// kind and size; what none explains is counted, by kind.
TEST(AcceptedDifferences, EachMismatchFallsUnderTheFirstRuleThatExplainsIt) {
  AcceptedDifference blend, d24, huge;
  std::string error;
  ASSERT_TRUE(parseAcceptedDifference("[blend] | blend | colour<=2 | r", blend, error)) << error;
  ASSERT_TRUE(parseAcceptedDifference("[d24] | d24 | depth | r", d24, error)) << error;
  ASSERT_TRUE(parseAcceptedDifference("huge-8 | huge | coverage, colour<=1 | r", huge, error)) << error;
  EXPECT_EQ(blend.colourLsb, 2u);
  EXPECT_TRUE(huge.coverage && !huge.depth && huge.colourLsb == 1);
  const std::vector<AcceptedDifference> all = {blend, d24, huge};
  // Rules apply by feature or by scene name.
  EXPECT_EQ(rulesFor(all, "scene", {"[blend]"}).size(), 1u);
  EXPECT_EQ(rulesFor(all, "huge-8", {}).size(), 1u);
  EXPECT_EQ(rulesFor(all, "scene", {"[unorm8]"}).size(), 0u);
  Comparison c;
  c.pixelDifference = {0, 1, 2, 3, 1, 0, 0};
  c.pixelFlags = {0, 0, 0, 0, Comparison::kCoverageMismatch, Comparison::kDepthOverOneUlp, Comparison::kStencilMismatch};
  const Attribution a = attribute(c, rulesFor(all, "huge-8", {"[blend]", "[d24]"}));
  ASSERT_EQ(a.rules.size(), 3u);
  EXPECT_EQ(a.rules[0].colour, 2u);  // the 1 and 2 LSB pixels: blend comes first
  EXPECT_EQ(a.rules[1].depth, 1u);
  EXPECT_EQ(a.rules[2].coverage, 1u);
  EXPECT_EQ(a.unexplainedColourOverOneLsb, 1u);  // 3 LSB: over every bound
  EXPECT_EQ(a.maxUnexplainedColour, 3u);
  EXPECT_EQ(a.unexplainedStencil, 1u);
  EXPECT_EQ(a.unexplainedBeyondTolerance(), 2u);
  EXPECT_NE(describe(a).find("unexplained: colour >1 LSB 1, stencil 1 (max 3 LSB)"), std::string::npos) << describe(a);
  // Without the rules everything is unexplained.
  const Attribution none = attribute(c, {});
  EXPECT_EQ(none.unexplainedCoverage, 1u);
  EXPECT_EQ(none.unexplainedColourOneLsb, 1u);
  EXPECT_EQ(none.unexplainedColourOverOneLsb, 2u);
  EXPECT_EQ(none.unexplainedDepth, 1u);
}

// Float targets are also compared in ULPs, where 8-bit steps show nothing.
TEST(Compare, FloatTargetsInUlps) {
  scene::RenderOutput a;
  a.width = 2;
  a.height = 1;
  a.format = VK_FORMAT_R32G32B32A32_SFLOAT;
  const float colours[8] = {0.25f, 0.5f, 0.75f, 1.0f, 0.0f, -0.0f, 0.1f, 1.0f};
  a.color.resize(32);
  std::memcpy(a.color.data(), colours, 32);
  a.depth = {0.5f, 0.5f};
  scene::RenderOutput b = a;
  float* bc = reinterpret_cast<float*>(b.color.data());
  bc[1] = std::nextafter(std::nextafter(std::nextafter(0.5f, 1.0f), 1.0f), 1.0f);  // 3 ULPs up
  bc[5] = 0.0f;  // -0 and +0 are 0 ULPs apart
  const Comparison c = compareRenders(a, b);
  EXPECT_EQ(c.maxDifference, 0.0);  // the same 8-bit values
  ASSERT_TRUE(c.ulpsCompared);
  EXPECT_EQ(c.maxColourUlps, 3u);
  EXPECT_EQ(c.overOneUlp, 1u);
  b.format = VK_FORMAT_R8G8B8A8_UNORM;
  b.color.resize(8);
  EXPECT_FALSE(compareRenders(a, b).ulpsCompared);
}

// Coverage comes from each driver's coverage pass: a line that writes no
// depth and a depth-only square are covered although their depth stays 1,
// and a pixel one coverage image has and the other lacks is a mismatch.
TEST(Compare, CoverageComesFromTheCoveragePass) {
  DrawSpec line, depthOnly;
  line.primitives = {{{{clipOf(2, 32), clipOf(5.5f, 32), 0.5f}, {clipOf(30, 32), clipOf(5.5f, 32), 0.5f}}, {1, 1, 1, 1}}};
  line.state = [](GraphicsPipelineCreateInfo& i) {
    i.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_LINE_LIST;
    i.depthStencil.depthWriteEnable = false;
  };
  depthOnly.primitives = {rect(4, 12, 12, 20, 32, 0.5f, {1, 1, 1, 1})};
  depthOnly.state = [](GraphicsPipelineCreateInfo& i) {
    i.colorBlendAttachments[0].colorWriteMask = 0;
    i.depthStencil.depthWriteEnable = false;
  };
  const scene::FramePlan plan = customPlan(32, {line, depthOnly});
  const CoverageImages coverage = renderCoverage(plan);
  ASSERT_TRUE(coverage.error.empty()) << coverage.error;
  ASSERT_EQ(coverage.softvk.size(), 32u * 32u);
  EXPECT_EQ(coverage.softvk, coverage.lavapipe);
  EXPECT_EQ(coverage.softvk[5 * 32 + 10], 1);   // on the line
  EXPECT_EQ(coverage.softvk[15 * 32 + 8], 1);   // in the depth-only square
  EXPECT_EQ(coverage.softvk[25 * 32 + 25], 0);  // nothing drawn
  const scene::RenderOutput ours = scene::executePlan(plan, 2);
  ASSERT_TRUE(ours.ok) << ours.error;
  EXPECT_EQ(ours.depth[5 * 32 + 10], 1.0f);  // depth alone sees nothing
  EXPECT_EQ(compareRenders(ours, ours).coveredBoth, 0u);
  const Comparison c = compareRenders(ours, ours, &coverage);
  EXPECT_TRUE(c.coverageFromPass);
  EXPECT_EQ(c.coveredBoth, uint64_t(std::count(coverage.softvk.begin(), coverage.softvk.end(), 1)));
  EXPECT_EQ(c.coverageMismatches, 0u);
  CoverageImages planted = coverage;
  planted.lavapipe[5 * 32 + 10] = 0;
  EXPECT_EQ(compareRenders(ours, ours, &planted).coverageMismatches, 1u);
}

// A rule names its scenes exactly, and explains no more pixels than its share cap.
TEST(AcceptedDifferences, ScenesMatchExactlyAndSharesAreCapped) {
  AcceptedDifference nan, capped;
  std::string error;
  ASSERT_TRUE(parseAcceptedDifference("nan-normals-uv-phong | nan | colour<=255 | r", nan, error)) << error;
  ASSERT_TRUE(parseAcceptedDifference("[blend] | capped | colour<=2, share<=25% | r", capped, error)) << error;
  EXPECT_DOUBLE_EQ(capped.maxShare, 0.25);
  EXPECT_EQ(rulesFor({nan}, "nan-normals-uv-phong").size(), 1u);
  EXPECT_EQ(rulesFor({nan}, "nan-inf").size(), 0u);  // no longer a keyword match
  EXPECT_EQ(rulesFor({nan}, "nan-normals-uv").size(), 0u);
  AcceptedDifference bad;
  EXPECT_FALSE(parseAcceptedDifference("[blend] | x | colour<=1, share<=150% | r", bad, error));
  EXPECT_NE(error.find("share cap"), std::string::npos) << error;
  // 8 pixels, 4 of them 1 LSB apart: a 25% cap explains 2, the rest is unexplained.
  Comparison c;
  c.pixelDifference = {1, 1, 1, 1, 0, 0, 0, 0};
  c.pixelFlags.assign(8, 0);
  const Attribution a = attribute(c, {&capped});
  EXPECT_EQ(a.rules[0].colour, 2u);
  EXPECT_EQ(a.unexplainedColourOneLsb, 2u);
  EXPECT_NE(describe(a).find("capped: colour 2 (max 1 LSB) = 25%"), std::string::npos) << describe(a);
}

// An at-threshold rule explains only the pixels the oracle shows at a
// threshold, and none when the comparison does not know them.
TEST(AcceptedDifferences, ThresholdRulesExplainOnlyPixelsAtAThreshold) {
  AcceptedDifference rule;
  std::string error;
  ASSERT_TRUE(parseAcceptedDifference("[cel] | t | colour<=24, at-threshold | r", rule, error)) << error;
  EXPECT_TRUE(rule.atThreshold);
  Comparison c;
  c.pixelDifference = {19, 19, 0, 1};
  c.pixelFlags.assign(4, 0);
  EXPECT_EQ(attribute(c, {&rule}).rules[0].colour, 0u);  // unknown: nothing proven
  c.pixelAtThreshold = {1, 0, 0, 0};
  const Attribution a = attribute(c, {&rule});
  EXPECT_EQ(a.rules[0].colour, 1u);
  EXPECT_EQ(a.unexplainedColourOverOneLsb, 1u);
  EXPECT_EQ(a.unexplainedColourOneLsb, 1u);
}

// A rule listed under features explains only the pixels whose draw has one
// of them, when the comparison knows them (featurePixels): a [blend] rule
// the pixels a blended draw wrote last, a [mipmaps] rule the trilinear ones.
TEST(AcceptedDifferences, FeatureRulesExplainOnlyPixelsWithTheirFeatures) {
  AcceptedDifference blend;
  std::string error;
  ASSERT_TRUE(parseAcceptedDifference("[blend], blend | b | colour<=2 | r", blend, error)) << error;
  EXPECT_EQ(blend.features, kFeatureBlend);
  AcceptedDifference unknown;
  EXPECT_FALSE(parseAcceptedDifference("[blending] | b | colour<=2 | r", unknown, error));
  EXPECT_NE(error.find("unknown feature [blending]"), std::string::npos) << error;
  Comparison c;
  c.pixelDifference = {1, 2, 1, 2};
  c.pixelFlags.assign(4, 0);
  c.pixelFeatures = {kFeatureBlend, kFeatureBlend | kFeatureLighting, kFeatureLighting, 0};
  const Attribution a = attribute(c, {&blend});
  EXPECT_EQ(a.rules[0].colour, 2u);
  EXPECT_EQ(a.unexplainedColourOneLsb, 1u);
  EXPECT_EQ(a.unexplainedColourOverOneLsb, 1u);
  // A plan: an opaque square, then a blended one over its right half.
  DrawSpec opaque, glass;
  opaque.primitives = {rect(4, 4, 28, 28, 32, 0.5f, {0.2f, 0.4f, 0.6f, 1})};
  glass.primitives = {rect(16, 4, 28, 28, 32, 0.4f, {1, 1, 1, 0.5f})};
  glass.state = [](GraphicsPipelineCreateInfo& i) {
    i.colorBlendAttachments[0].blendEnable = VK_TRUE;
    i.colorBlendAttachments[0].srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    i.colorBlendAttachments[0].dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  };
  scene::FramePlan plan = customPlan(32, {opaque, glass});
  plan.pipelines[0].shaders = scene::ShaderPair::Phong;  // the square lights, the glass does not
  const std::vector<uint16_t> f = featurePixels(plan);
  ASSERT_EQ(f.size(), 32u * 32u);
  EXPECT_EQ(f[10 * 32 + 10], kFeatureLighting | kFeatureUnorm8);                 // the square only
  EXPECT_EQ(f[10 * 32 + 20], kFeatureLighting | kFeatureBlend | kFeatureUnorm8);  // the glass, and the square through it
  EXPECT_EQ(f[2 * 32 + 2], kFeatureUnorm8);                                      // nothing drawn
}

}  // namespace
}  // namespace softvk::conformance
