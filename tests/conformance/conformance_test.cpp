// Conformance suites: the same frame plan on softvk and on lavapipe (under
// the Khronos validation layer), compared with declared tolerances. These
// tests need lavapipe; without it they fail with what to install.
#include <gtest/gtest.h>

#include <filesystem>
#include <random>

#include "softvk/conformance/compare.hpp"
#include "softvk/conformance/lavapipe.hpp"
#include "softvk/conformance/report.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/scene/plan.hpp"

namespace softvk::conformance {
namespace {

namespace fs = std::filesystem;
const fs::path kData = SOFTVK_SHARED_DATA;
const fs::path kReportDir = SOFTVK_CONFORMANCE_REPORT_DIR;

struct DriverPair {
  Comparison c;
  uint32_t validationErrors = 0;
};

// Runs `plan` on both drivers, writes the images into the report folder, and
// prints the figures.
DriverPair runBoth(const scene::FramePlan& plan, const std::string& name) {
  const scene::RenderOutput ours = scene::executePlan(plan, 2);
  EXPECT_TRUE(ours.ok) << ours.error;
  LavapipeOptions o;
  o.validation = true;
  const LavapipeOutput theirs = renderOnLavapipe(plan, o);
  EXPECT_TRUE(theirs.image.ok) << theirs.image.error;
  EXPECT_EQ(theirs.driverName, "llvmpipe");
  EXPECT_EQ(theirs.validationErrors, 0u) << theirs.firstValidationError;
  DriverPair r;
  r.validationErrors = theirs.validationErrors;
  if (!ours.ok || !theirs.image.ok) return r;
  r.c = compareRenders(ours, theirs.image);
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
  return r;
}

scene::FramePlan planOf(const scene::Scene& s, std::optional<scene::ShadingMode> mode = {}) {
  scene::RenderOptions o;
  o.modeOverride = mode;
  scene::PlanResult p = scene::buildPlan(s, o);
  EXPECT_TRUE(p.ok) << p.error;
  return std::move(p.plan);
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
  VkPipelineColorBlendAttachmentState add{};
  add.blendEnable = VK_TRUE;
  add.srcColorBlendFactor = add.dstColorBlendFactor = add.srcAlphaBlendFactor = add.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  add.colorWriteMask = 0xf;
  info.colorBlendAttachments = {add};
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
  const DriverPair r = runBoth(planOf(s), "demo");
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  EXPECT_GE(r.c.withinOneLsbShareOfCovered(), 0.995);
}

class ModeTest : public ::testing::TestWithParam<scene::ShadingMode> {};

TEST_P(ModeTest, BunnyInEveryMode) {
  scene::Scene s = scene::meshScene((kData / "meshes/stanford_bunny/bun_zipper.ply").string(), GetParam());
  s.image = {256, 256, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 1}};
  const DriverPair r = runBoth(planOf(s, GetParam()), std::string("bunny-") + scene::shadingModeName(GetParam()));
  const double covered = double(std::max<uint64_t>(r.c.coveredBoth, 1));
  EXPECT_LE(double(r.c.coverageMismatches) / covered, 1e-3);
  // Unlit, constant, flat and Gouraud within 1 LSB everywhere; Phong and cel
  // (per-pixel pow, bands) within 1 LSB on 99.5% of covered pixels.
  const scene::ShadingMode m = GetParam();
  const bool exact = m == scene::ShadingMode::Constant || m == scene::ShadingMode::Flat || m == scene::ShadingMode::Gouraud ||
                     m == scene::ShadingMode::Wireframe || m == scene::ShadingMode::HiddenLine;
  EXPECT_GE(r.c.withinOneLsbShareOfCovered(), exact ? 0.999 : 0.995);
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
  t.checkerSize = 4;
  t.checkerTiles = 8;
  t.mode = 1;
  t.magFilter = t.minFilter = GetParam().filter;
  t.mipmaps = GetParam().mipmaps;
  t.addressU = t.addressV = GetParam().address;
  o.material.stages = {t};
  s.objects = {o};
  // Texture coordinates beyond [0,1] so the address mode matters.
  scene::FramePlan plan = planOf(s);
  for (auto& v : plan.objects[0].vertices) {
    v.uv[0] = v.uv[0] * 3.0f - 1.0f;
    v.uv[1] = v.uv[1] * 3.0f - 1.0f;
  }
  const DriverPair r = runBoth(plan, std::string("texture-") + (GetParam().filter == VK_FILTER_LINEAR ? "linear" : "nearest") + "-" +
                                         std::to_string(GetParam().address) + (GetParam().mipmaps ? "-mips" : ""));
  EXPECT_EQ(r.c.coverageMismatches, 0u);
  if (!GetParam().mipmaps) {
    // Bilinear or nearest on one level: lavapipe's 8-bit filtering path is
    // within 1 LSB of exact (accepted difference lavapipe-8bit-filtering).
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
                                           TextureCase{VK_FILTER_NEAREST, VK_SAMPLER_ADDRESS_MODE_REPEAT, true}),
                         [](const ::testing::TestParamInfo<TextureCase>& p) {
                           return std::string(p.param.filter == VK_FILTER_LINEAR ? "linear" : "nearest") + "_address" +
                                  std::to_string(p.param.address) + (p.param.mipmaps ? "_mips" : "");
                         });

}  // namespace
}  // namespace softvk::conformance
