// The scene renderer: every mode on the bunny, textures against known
// patterns, shadows against geometry, scene files, and every shared mesh.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <numbers>

#include "reference/coverage_reference.hpp"
#include "softvk/pipeline/draw.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/softvk.hpp"
#include "softvk/scene/ply.hpp"
#include "softvk/scene/scene.hpp"
#include "softvk/scene/scene_file.hpp"

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;
const fs::path kData = SOFTVK_SHARED_DATA;
const std::string kBunny = (kData / "meshes/stanford_bunny/bun_zipper.ply").string();

RenderOutput render(const Scene& s, RenderOptions o = {}) {
  RenderOutput out = renderScene(s, o);
  EXPECT_TRUE(out.ok) << out.error;
  return out;
}

const float* texel(const RenderOutput& o, uint32_t x, uint32_t y) {
  return reinterpret_cast<const float*>(o.color.data()) + (size_t{y} * o.width + x) * 4;
}

// Pixel centres covered by the bunny, computed here: the same camera and
// unit fit, vertices projected in double, coverage by the reference rule.
uint32_t referenceCoverage(const Scene& s) {
  PlyResult ply = loadPly(kBunny);
  unitFit(ply.mesh);
  const Camera& c = s.camera;
  const double w = s.image.width, h = s.image.height;
  const Mat4<double> vp(perspective(c.fovyDegrees * std::numbers::pi_v<float> / 180.0f, float(w / h), c.nearPlane, c.farPlane) *
                        lookAt(c.eye, c.target, c.up));
  std::vector<std::array<float, 2>> win(ply.mesh.vertexCount());
  for (size_t i = 0; i < win.size(); ++i) {
    const Vec4<double> q = vp * Vec4<double>(Vec3<double>(ply.mesh.positions[i]), 1.0);
    win[i] = {float((q.x / q.w + 1) * w / 2), float((q.y / q.w + 1) * h / 2)};
  }
  std::vector<uint8_t> covered(size_t(w * h), 0);
  const auto& idx = ply.mesh.indices;
  for (size_t t = 0; t < idx.size(); t += 3) {
    const auto tri = reference::snapTriangle({win[idx[t]][0], win[idx[t + 1]][0], win[idx[t + 2]][0]},
                                             {win[idx[t]][1], win[idx[t + 1]][1], win[idx[t + 2]][1]});
    // Back faces are culled. Counter-clockwise as seen in the image (y down)
    // is a negative cross product (x1-x0)(y2-y0) - (y1-y0)(x2-x0).
    const int64_t cross = (tri.x[1] - tri.x[0]) * (tri.y[2] - tri.y[0]) - (tri.y[1] - tri.y[0]) * (tri.x[2] - tri.x[0]);
    if (cross >= 0) continue;
    const int64_t x0 = std::max<int64_t>(0, std::min({tri.x[0], tri.x[1], tri.x[2]}) / 256 - 1);
    const int64_t x1 = std::min<int64_t>(int64_t(w) - 1, std::max({tri.x[0], tri.x[1], tri.x[2]}) / 256 + 1);
    const int64_t y0 = std::max<int64_t>(0, std::min({tri.y[0], tri.y[1], tri.y[2]}) / 256 - 1);
    const int64_t y1 = std::min<int64_t>(int64_t(h) - 1, std::max({tri.y[0], tri.y[1], tri.y[2]}) / 256 + 1);
    for (int64_t y = y0; y <= y1; ++y) {
      for (int64_t x = x0; x <= x1; ++x) {
        if (reference::covered(tri, x, y)) covered[size_t(y * int64_t(w) + x)] = 1;
      }
    }
  }
  uint32_t n = 0;
  for (uint8_t v : covered) n += v;
  return n;
}

TEST(SceneRender, BunnyInEveryModeWithPlausibleStatistics) {
  Scene s = meshScene(kBunny, ShadingMode::Phong);
  s.image = {160, 160, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 0}};
  const uint32_t expected = referenceCoverage(s);
  EXPECT_GT(expected, 5000u);
  for (ShadingMode m : {ShadingMode::Constant, ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong, ShadingMode::Cel,
                        ShadingMode::Wireframe, ShadingMode::HiddenLine}) {
    RenderOptions o;
    o.modeOverride = m;
    const RenderOutput out = render(s, o);
    ASSERT_TRUE(out.ok);
    uint32_t covered = 0;
    double sum = 0;
    for (uint32_t y = 0; y < out.height; ++y) {
      for (uint32_t x = 0; x < out.width; ++x) {
        const float* c = texel(out, x, y);
        for (int k = 0; k < 4; ++k) ASSERT_TRUE(std::isfinite(c[k])) << shadingModeName(m);
        if (c[3] > 0) {
          ++covered;
          sum += (c[0] + c[1] + c[2]) / 3.0;
        }
      }
    }
    const double mean = covered ? sum / covered : 0;
    if (m == ShadingMode::Wireframe || m == ShadingMode::HiddenLine) {
      EXPECT_GT(covered, expected / 4) << shadingModeName(m);
      EXPECT_LE(covered, expected + expected / 10) << shadingModeName(m);
      continue;
    }
    // Filled modes cover what the reference says, to within the pixels that
    // float-versus-double projection moves across an edge.
    EXPECT_NEAR(double(covered), double(expected), expected * 0.005) << shadingModeName(m);
    EXPECT_GT(mean, 0.15) << shadingModeName(m);
    EXPECT_LT(mean, 0.95) << shadingModeName(m);
  }
}

// A 2x2 plane facing the camera that exactly fills a square image.
Scene checkerScene(VkFilter filter, bool mipmaps) {
  Scene s;
  s.image = {256, 256, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 0}};
  s.camera.eye = {0, 0, static_cast<float>(1.0 / std::tan(std::numbers::pi / 8))};
  s.camera.target = {0, 0, 0};
  s.camera.fovyDegrees = 45.0f;
  Object o;
  o.mesh.generator = "plane";
  o.mesh.size = 2.0f;
  o.transform.rotateDegrees = {90.0f, 0.0f, 0.0f};  // +y normal to +z
  o.mode = ShadingMode::Constant;
  o.material.diffuse = {1, 1, 1};
  TextureStage t;
  t.procedural = "checker";
  t.colorA = {1, 1, 1};
  t.colorB = {0, 0, 0};
  t.checkerSize = 32;
  t.checkerTiles = 8;
  t.mode = 1;
  t.magFilter = t.minFilter = filter;
  t.mipmaps = mipmaps;
  o.material.stages = {t};
  s.objects = {o};
  return s;
}

TEST(SceneRender, CheckerboardHeadOnMapsTexelsToPixels) {
  const RenderOutput out = render(checkerScene(VK_FILTER_NEAREST, false));
  ASSERT_TRUE(out.ok);
  // 256 texels on 256 pixels: squares of 32 pixels alternate exactly.
  int wrong = 0;
  for (uint32_t y = 0; y < 256; ++y) {
    for (uint32_t x = 0; x < 256; ++x) {
      const float* c = texel(out, x, y);
      const bool whiteHere = ((x / 32) + (y / 32)) % 2 == 0;
      const bool whiteTopLeft = texel(out, 0, 0)[0] > 0.5f;
      if ((c[0] > 0.5f) != (whiteHere == whiteTopLeft) || !(c[0] == 0.0f || c[0] == 1.0f)) ++wrong;
    }
  }
  EXPECT_EQ(wrong, 0);
  EXPECT_NE(texel(out, 16, 16)[0], texel(out, 48, 16)[0]);
}

TEST(SceneRender, GrazingCheckerboardFadesToTheAverageWithMipmaps) {
  Scene s = checkerScene(VK_FILTER_LINEAR, true);
  s.image = {256, 192, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 0}};
  s.objects[0].mesh.size = 40.0f;
  s.objects[0].transform.rotateDegrees = {0, 0, 0};  // the floor, seen from just above
  s.objects[0].material.stages[0].checkerTiles = 64;
  s.objects[0].material.stages[0].checkerSize = 8;
  s.camera.eye = {0, 0.6f, 6};
  s.camera.target = {0, 0.3f, -10};
  const RenderOutput out = render(s);
  ASSERT_TRUE(out.ok);
  // Near rows: full contrast. Rows near the horizon: the linear average of
  // black and white (0.5) with little variation.
  auto rowStats = [&](uint32_t y) {
    double mn = 1, mx = 0, sum = 0;
    int n = 0;
    for (uint32_t x = 64; x < 192; ++x) {
      const float* c = texel(out, x, y);
      if (c[3] == 0) continue;
      mn = std::min(mn, double(c[0]));
      mx = std::max(mx, double(c[0]));
      sum += c[0];
      ++n;
    }
    return std::array<double, 3>{mn, mx, n ? sum / n : -1};
  };
  int horizon = -1;
  for (uint32_t y = 0; y < 192 && horizon < 0; ++y) {
    if (texel(out, 128, y)[3] > 0) horizon = int(y);
  }
  ASSERT_GT(horizon, 0);
  const auto near = rowStats(186);
  EXPECT_LT(near[0], 0.05);
  EXPECT_GT(near[1], 0.95);
  const auto far = rowStats(uint32_t(horizon + 2));
  EXPECT_NEAR(far[2], 0.5, 0.08);
  EXPECT_LT(far[1] - far[0], 0.3);
}

TEST(SceneRender, SphereShadowFallsWhereGeometrySays) {
  Scene s;
  s.image = {200, 200, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 0}};
  s.camera.eye = {0, 7, 3};
  s.camera.target = {0, 0, 0};
  s.ambient = {0, 0, 0};
  Light l;
  l.position = {6, 10, 0};
  l.shadows = true;
  l.shadowMapSize = 2048;
  s.lights = {l};
  Object floor;
  floor.mesh.generator = "plane";
  floor.mesh.size = 8;
  floor.material.diffuse = {1, 1, 1};
  floor.material.ambient = {0, 0, 0};
  floor.castsShadows = false;
  Object ball;
  ball.mesh.generator = "sphere";
  ball.mesh.radius = 0.5f;
  ball.mesh.segments = 64;
  ball.mesh.rings = 32;
  ball.transform.translate = {0, 1, 0};
  s.objects = {floor, ball};
  const RenderOutput out = render(s);
  ASSERT_TRUE(out.ok);
  // For each pixel, the camera ray; where it meets the floor (and the floor is
  // what the depth buffer shows), decide the shadow analytically: does the
  // segment from the floor point to the light pass within r of the centre?
  const Vec3<double> eye(s.camera.eye), centre{0, 1, 0}, light(l.position);
  const Vec3<double> f = normalize(Vec3<double>(s.camera.target) - eye);
  const Vec3<double> side = normalize(cross(f, Vec3<double>(0, 1, 0)));
  const Vec3<double> up = cross(side, f);
  const double t = std::tan(s.camera.fovyDegrees * std::numbers::pi / 360.0);
  int agree = 0, disagree = 0, shadowed = 0, expectedShadowed = 0;
  for (uint32_t y = 0; y < out.height; ++y) {
    for (uint32_t x = 0; x < out.width; ++x) {
      const double nx = (x + 0.5) / out.width * 2 - 1, ny = (y + 0.5) / out.height * 2 - 1;
      const Vec3<double> dir = f + side * (nx * t) - up * (ny * t);
      if (dir.y >= 0) continue;
      const Vec3<double> p = eye + dir * (-eye.y / dir.y);
      if (std::fabs(p.x) > 3.9 || std::fabs(p.z) > 3.9) continue;
      // Skip pixels where the ball, not the floor, is in front.
      const Vec3<double> oc = eye - centre;
      const double b = dot(oc, normalize(dir)), c2 = dot(oc, oc) - 0.25;
      if (b * b - c2 > -1e-3) continue;
      const Vec3<double> seg = light - p;
      const double along = std::clamp(dot(centre - p, seg) / dot(seg, seg), 0.0, 1.0);
      const double dist = length(p + seg * along - centre);
      if (std::fabs(dist - 0.5) < 0.04) continue;  // the penumbra of the map's resolution and bias
      const bool inShadow = dist < 0.5;
      const bool dark = texel(out, x, y)[0] < 0.02f;
      (inShadow == dark ? agree : disagree) += 1;
      expectedShadowed += inShadow ? 1 : 0;
      shadowed += dark ? 1 : 0;
    }
  }
  EXPECT_GT(expectedShadowed, 150);
  EXPECT_LE(disagree, (agree + disagree) / 200) << "shadowed " << shadowed << " vs " << expectedShadowed;
}

TEST(SceneRender, TransparencyBlendsOverWhatIsBehind) {
  Scene s;
  s.image = {64, 64, VK_FORMAT_R32G32B32A32_SFLOAT, {0, 0, 0, 1}};
  s.camera.eye = {0, 0, 4};
  Object back, front;
  back.mesh.generator = "cube";
  back.mode = ShadingMode::Constant;
  back.material.diffuse = {1, 0, 0};
  back.transform.translate = {0, 0, -1};
  front = back;
  front.material.diffuse = {0, 0, 1};
  front.material.alpha = 0.25f;
  front.transform.translate = {0, 0, 1};
  s.objects = {front, back};  // the renderer draws opaque first, then transparent
  const RenderOutput out = render(s);
  ASSERT_TRUE(out.ok);
  const float* c = texel(out, 32, 32);
  EXPECT_NEAR(c[0], 0.75f, 1e-5f);  // (1 - α)·red
  EXPECT_NEAR(c[2], 0.25f, 1e-5f);  // α·blue
}

// Materials without a texture stage get pipelines whose shaders drop the
// texture coordinates (cel never samples); the image is the one the
// coordinates-carrying shaders give, byte for byte, in every mode that has
// the two variants.
// Fragment stages compiled for x86-64-v4 (chosen at run time) give the
// images of the build's own target, byte for byte: the demo scene (Phong,
// cel, Gouraud, alpha, a shadowed textured floor), every mode on its own,
// and a trilinear sRGB floor at a grazing angle.
TEST(ScenePlan, Avx512FragmentCodeGivesTheSameImages) {
  if (!cpuHasX86_64V4()) GTEST_SKIP() << "this CPU has no x86-64-v4 (AVX-512): there is one fragment code only";
  DeviceCreateInfo on, off;
  off.avx512 = false;
  EXPECT_TRUE(Device::create(on)->usesAvx512());
  EXPECT_FALSE(Device::create(off)->usesAvx512());
  std::vector<std::pair<std::string, Scene>> scenes;
  Scene demo = demoScene();
  demo.image.width = 320;
  demo.image.height = 240;
  scenes.emplace_back("demo", demo);
  for (ShadingMode mode : {ShadingMode::Constant, ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong, ShadingMode::Cel,
                           ShadingMode::Wireframe, ShadingMode::HiddenLine}) {
    Scene s;
    s.image = {128, 96, VK_FORMAT_R8G8B8A8_SRGB, {0.1f, 0.1f, 0.12f, 1}};
    s.camera.eye = {0, 0.5f, 3};
    s.lights.resize(1);
    s.lights[0].position = {1.5f, 2.5f, 2.0f};
    s.lights[0].shadows = true;
    Object o;
    o.mesh.generator = "torus";
    o.mode = mode;
    o.material.alpha = 0.7f;
    TextureStage t;
    t.procedural = "checker";
    o.material.stages = {t};
    s.objects.push_back(o);
    scenes.emplace_back(std::string(shadingModeName(mode)), s);
  }
  Scene floor;
  floor.image = {256, 144, VK_FORMAT_R8G8B8A8_SRGB, {0.6f, 0.75f, 0.9f, 1}};
  floor.camera.eye = {0, 0.6f, 6};
  floor.camera.target = {0, 0.3f, -10};
  floor.lights.resize(1);
  Object plane;
  plane.mesh.generator = "plane";
  plane.mesh.size = 60;
  plane.mode = ShadingMode::Constant;
  TextureStage checker;
  checker.procedural = "checker";
  checker.checkerSize = 8;
  checker.checkerTiles = 64;
  checker.minFilter = checker.magFilter = VK_FILTER_LINEAR;
  checker.mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  plane.material.stages = {checker};
  floor.objects.push_back(plane);
  scenes.emplace_back("trilinear floor", floor);

  for (const auto& [name, scene] : scenes) {
    SCOPED_TRACE(name);
    PlanResult planned = buildPlan(scene);
    ASSERT_TRUE(planned.ok) << planned.error;
    ExecuteOptions wide, own;
    own.avx512 = false;
    const RenderOutput a = executePlan(planned.plan, wide), b = executePlan(planned.plan, own);
    ASSERT_TRUE(a.ok) << a.error;
    ASSERT_TRUE(b.ok) << b.error;
    EXPECT_TRUE(a.color == b.color);
    EXPECT_TRUE(a.depth == b.depth);
    size_t lit = 0;  // not a blank image
    for (size_t i = 0; i < a.color.size(); i += 4) lit += a.color[i] != b.color[0] || a.color[i + 1] != b.color[1] ? 1 : 0;
    EXPECT_GT(lit, a.color.size() / 4 / 20);
  }
}

TEST(ScenePlan, UntexturedMaterialsDropTextureCoordinatesWithTheSameImage) {
  Scene s;
  s.image = {96, 96, VK_FORMAT_R8G8B8A8_UNORM, {0.1f, 0.1f, 0.12f, 1}};
  s.camera.eye = {0, 0.5f, 4};
  s.lights.resize(1);
  s.lights[0].position = {1.5f, 2.5f, 2.0f};
  const ShadingMode modes[] = {ShadingMode::Constant, ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong,
                               ShadingMode::Cel, ShadingMode::Wireframe};
  const auto untextured = static_cast<uint32_t>(std::size(modes));
  for (ShadingMode mode : modes) {
    Object o;
    o.mesh.generator = "sphere";
    o.mode = mode;
    o.material.specular = {0.5f, 0.5f, 0.5f};
    o.material.alpha = 0.6f;  // blended: the output merger sees every channel
    o.transform.translate = {-1.5f + 0.6f * static_cast<float>(s.objects.size()), 0, 0};
    s.objects.push_back(o);
  }
  Object textured = s.objects[3];  // Phong with a texture stage keeps its coordinates
  TextureStage t;
  t.procedural = "checker";
  textured.material.stages = {t};
  textured.transform.translate = {0, 1.2f, 0};
  s.objects.push_back(textured);
  Object celTextured = s.objects[4];  // cel takes texture stages too (shading.md §3)
  celTextured.material.stages = {t};
  celTextured.transform.translate = {0, -1.2f, 0};
  s.objects.push_back(celTextured);

  for (bool shadows : {false, true}) {  // Gouraud has its shadowing and unshadowed varyings
    SCOPED_TRACE(shadows ? "with a shadowing light" : "without shadows");
    s.lights[0].shadows = shadows;
    PlanResult planned = buildPlan(s);
    ASSERT_TRUE(planned.ok) << planned.error;
    const FramePlan& plan = planned.plan;
    auto texCoordsOf = [&](uint32_t object) {
      for (const PlanDraw& d : plan.passes.back().draws) {
        if (d.object == object) return plan.pipelines[d.pipeline].texCoords;
      }
      ADD_FAILURE() << "no draw of object " << object;
      return true;
    };
    for (uint32_t k = 0; k < untextured; ++k) EXPECT_FALSE(texCoordsOf(k)) << shadingModeName(modes[k]);
    EXPECT_TRUE(texCoordsOf(untextured));
    EXPECT_TRUE(texCoordsOf(untextured + 1));

    FramePlan withCoords = plan;
    for (PlanPipeline& p : withCoords.pipelines) p.texCoords = true;
    const RenderOutput a = executePlan(plan, 2), b = executePlan(withCoords, 2);
    ASSERT_TRUE(a.ok) << a.error;
    ASSERT_TRUE(b.ok) << b.error;
    ASSERT_EQ(a.color.size(), b.color.size());
    EXPECT_TRUE(a.color == b.color);
    EXPECT_TRUE(a.depth == b.depth);
    // Not a blank image: the spheres cover a good part of it.
    size_t lit = 0;
    for (size_t i = 0; i < a.color.size(); i += 4) lit += std::to_integer<int>(a.color[i]) > 40 ? 1 : 0;
    EXPECT_GT(lit, a.color.size() / 4 / 10);
  }
}

// Flat and constant shading draw indexed, each triangle starting with a
// vertex of its own that carries its corners: the same image as every
// triangle de-indexed, from fewer vertices.
TEST(ScenePlan, FlatShadingGivesEachTriangleItsOwnProvokingVertex) {
  Scene s;
  s.image = {96, 96, VK_FORMAT_R8G8B8A8_UNORM, {0.1f, 0.1f, 0.12f, 1}};
  s.camera.eye = {0, 0.5f, 4};
  s.lights.resize(1);
  s.lights[0].position = {1.5f, 2.5f, 2.0f};
  for (ShadingMode mode : {ShadingMode::Flat, ShadingMode::Constant}) {
    Object o;
    o.mesh.generator = "sphere";
    o.mode = mode;
    o.material.specular = {0.5f, 0.5f, 0.5f};
    o.transform.translate = {mode == ShadingMode::Flat ? -0.8f : 0.8f, 0, 0};
    s.objects.push_back(o);
  }
  PlanResult planned = buildPlan(s);
  ASSERT_TRUE(planned.ok) << planned.error;
  FramePlan deindexed = planned.plan;
  for (size_t k = 0; k < planned.plan.objects.size(); ++k) {
    const PlanObject& o = planned.plan.objects[k];
    const size_t triangles = o.indices.size() / 3;
    ASSERT_GT(triangles, 100u);
    EXPECT_LT(o.vertices.size(), 2 * triangles);
    ASSERT_EQ(o.corners.size(), o.vertices.size());
    std::vector<bool> provoking(o.vertices.size(), false);
    PlanObject& d = deindexed.objects[k];
    d.vertices.clear();
    d.corners.clear();
    d.indices.clear();
    for (size_t t = 0; t < triangles; ++t) {
      const uint32_t first = o.indices[3 * t];
      EXPECT_FALSE(provoking[first]) << "triangle " << t << " shares its first vertex";
      provoking[first] = true;
      for (int c = 0; c < 3; ++c) {
        const PlanVertex& v = o.vertices[o.indices[3 * t + c]];
        EXPECT_EQ(std::memcmp(o.corners[first].p + 3 * c, v.position, 12), 0) << "triangle " << t << " corner " << c;
        d.vertices.push_back(v);
        d.corners.push_back(o.corners[first]);
      }
    }
  }
  const RenderOutput a = executePlan(planned.plan, 2), b = executePlan(deindexed, 2);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_TRUE(a.color == b.color);
  EXPECT_TRUE(a.depth == b.depth);
}

// A mesh of vertices only has nothing to draw, in any mode.
TEST(ScenePlan, AMeshWithoutFacesDrawsNothing) {
  const fs::path dir = fs::path(::testing::TempDir()) / "softvk-no-faces";
  fs::create_directories(dir);
  const fs::path ply = dir / "points.ply";
  {
    std::FILE* f = std::fopen(ply.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
               "end_header\n0 0 0\n1 0 0\n0 1 0\n", f);
    std::fclose(f);
  }
  for (ShadingMode mode : {ShadingMode::Flat, ShadingMode::Gouraud, ShadingMode::Phong}) {
    SCOPED_TRACE(shadingModeName(mode));
    Scene s;
    s.image = {32, 32, VK_FORMAT_R8G8B8A8_UNORM, {0.1f, 0.2f, 0.3f, 1}};
    s.lights.resize(1);
    Object o;
    o.mesh.file = ply.string();
    o.mode = mode;
    s.objects.push_back(o);
    PlanResult planned = buildPlan(s);
    ASSERT_TRUE(planned.ok) << planned.error;
    EXPECT_TRUE(planned.plan.objects[0].vertices.empty());
    const RenderOutput out = executePlan(planned.plan, 1);
    ASSERT_TRUE(out.ok) << out.error;
    for (size_t i = 4; i < out.color.size(); i += 4) ASSERT_EQ(std::memcmp(&out.color[i], &out.color[0], 4), 0) << "pixel " << i / 4;
  }
}

// Meshes, textures and plan buffers are counted against the memory limit
// before they are allocated; going over it names the field.
TEST(ScenePlan, TheMemoryLimitIsCheckedBeforeAllocating) {
  auto planWith = [](const Object& o, uint64_t limit) {
    Scene s;
    s.objects.push_back(o);
    RenderOptions options;
    options.memoryLimit = limit;
    return buildPlan(s, options);
  };
  Object bunny;
  bunny.mesh.file = (fs::path(SOFTVK_SHARED_DATA) / "meshes/stanford_bunny/bun_zipper.ply").string();
  PlanResult r = planWith(bunny, 4u << 20);  // the file fits, its vertices do not
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error.rfind("objects[0].mesh.file: ", 0), 0u) << r.error;
  EXPECT_NE(r.error.find("MiB left of the memory limit"), std::string::npos) << r.error;
  r = planWith(bunny, 64u << 20);
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_GT(r.plan.bytes, 35947u * sizeof(PlanVertex));
  EXPECT_LT(r.plan.bytes, 64u << 20);

  Object checkered;
  checkered.mesh.generator = "cube";
  TextureStage big;
  big.procedural = "checker";
  big.checkerSize = 1024;
  big.checkerTiles = 16;  // 16384 a side: 1 GiB, and a third more with mips
  checkered.material.stages = {big};
  r = planWith(checkered, 512u << 20);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "objects[0].material.textures[0]: needs 1024.0 MiB, more than the 512.0 MiB left of the memory limit of 512.0 MiB (--memory-limit)");
  big.checkerTiles = 32;
  checkered.material.stages = {big};
  r = planWith(checkered, kDefaultMemoryLimit);
  EXPECT_EQ(r.error, "objects[0].material.textures[0]: a checker of 32768 texels a side is over 16384");

  Object torus;
  torus.mesh.generator = "torus";
  torus.mesh.segments = torus.mesh.rings = 4096;
  r = planWith(torus, kDefaultMemoryLimit);
  EXPECT_EQ(r.error, "objects[0].mesh: 4096 x 4096 segments make 100663296 indices, more than the 67108864 a draw takes");
  torus.mesh.segments = torus.mesh.rings = 2048;
  r = planWith(torus, 256u << 20);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error.rfind("objects[0].mesh: needs ", 0), 0u) << r.error;
}

// Executing the plan: the device's buffers and images within what is left.
TEST(ScenePlan, TheDeviceStaysWithinTheMemoryLimit) {
  RenderOptions options;
  options.memoryLimit = 8u << 20;
  const RenderOutput out = renderScene(demoScene(), options);
  EXPECT_FALSE(out.ok);
  EXPECT_NE(out.error.find("exceeds the device memory budget"), std::string::npos) << out.error;
  EXPECT_NE(out.error.find("--memory-limit"), std::string::npos) << out.error;
  options.memoryLimit = 64u << 20;
  EXPECT_TRUE(renderScene(demoScene(), options).ok);
}

// The time limit covers loading: checked before each object (and while one is generated).
TEST(ScenePlan, LoadingIsWithinTheTimeLimit) {
  Scene s;
  for (int k = 0; k < 400; ++k) {
    Object o;
    o.mesh.generator = "sphere";
    o.mesh.segments = o.mesh.rings = 256;
    s.objects.push_back(o);
  }
  RenderOptions options;
  options.timeoutMs = 1;  // 400 spheres of 65,000 vertices take far longer
  const PlanResult r = buildPlan(s, options);
  EXPECT_FALSE(r.ok);
  // Between objects, or inside the one being generated when time runs out.
  EXPECT_TRUE(r.error.find(": loading the scene ran over the time limit of 1 ms (--timeout)") != std::string::npos ||
              r.error.find(".mesh: generating the mesh ran over the time limit of 1 ms (--timeout)") != std::string::npos)
      << r.error;
  EXPECT_EQ(r.error.rfind("objects[", 0), 0u) << r.error;
}

// ... and within one generated mesh, row by row: a sphere of 1.9 million
// vertices is refused while it is generated (the render fuzzer found one
// that ran for seconds past its limit, the check being only between objects).
TEST(ScenePlan, OneLargeGeneratedMeshStopsAtTheTimeLimit) {
  Scene s;
  Object o;
  o.mesh.generator = "sphere";
  o.mesh.segments = 3257;
  o.mesh.rings = 586;
  s.objects.push_back(o);
  RenderOptions options;
  options.timeoutMs = 1;
  const PlanResult r = buildPlan(s, options);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "objects[0].mesh: generating the mesh ran over the time limit of 1 ms (--timeout)");
  // The generator's own stop: it returns an empty mesh when asked to.
  int rows = 0;
  const Mesh m = makeSphere(1.0f, 64, 64, [&] { return ++rows > 3; });
  EXPECT_TRUE(m.positions.empty());
  EXPECT_TRUE(m.indices.empty());
  EXPECT_EQ(rows, 4);
}

// A PlanRenderer renders frame after frame what executePlan renders, also
// after its camera moves: bit for bit the plan built with that camera.
TEST(PlanRenderer, FramesEqualExecutePlanAsTheCameraMoves) {
  Scene s = demoScene();
  s.image.width = 160;
  s.image.height = 120;
  PlanResult p = buildPlan(s);
  ASSERT_TRUE(p.ok) << p.error;
  const RenderOutput once = executePlan(p.plan, 2);
  ASSERT_TRUE(once.ok) << once.error;
  std::string error;
  auto r = PlanRenderer::create(p.plan, {}, error);
  ASSERT_TRUE(r) << error;
  for (int frame = 0; frame < 2; ++frame) {
    const RenderOutput out = r->render(true);
    ASSERT_TRUE(out.ok) << out.error;
    EXPECT_TRUE(out.color == once.color) << "frame " << frame;
    EXPECT_TRUE(out.depth == once.depth) << "frame " << frame;
  }
  Camera moved = p.plan.camera;
  moved.eye = moved.eye + Vec3<float>(0.7f, 0.3f, -0.2f);
  ASSERT_EQ(r->setCamera(moved), "");
  Scene there = s;
  there.camera = moved;
  const PlanResult q = buildPlan(there);
  ASSERT_TRUE(q.ok) << q.error;
  const RenderOutput want = executePlan(q.plan, 2);
  const RenderOutput got = r->render(true);
  ASSERT_TRUE(got.ok) << got.error;
  EXPECT_FALSE(got.color == once.color);  // the camera moved
  EXPECT_TRUE(got.color == want.color);
  EXPECT_TRUE(got.depth == want.depth);
}

// A frame's statistics (Device::lastSubmissionStatistics): every stage
// counted, the set-up primitives at most those assembled (some are culled),
// and the stages' times within the submission's.
TEST(PlanRenderer, FramesReportTheirStatistics) {
  Scene s = demoScene();
  s.image.width = 160;
  s.image.height = 120;
  const RenderOutput out = renderScene(s);
  ASSERT_TRUE(out.ok) << out.error;
  const SubmissionStatistics& st = out.statistics;
  EXPECT_GT(st.verticesShaded, 0u);
  EXPECT_GT(st.primitivesAssembled, out.triangles);  // the shadow passes draw the scene too
  EXPECT_LT(st.primitivesSetUp, st.primitivesAssembled);  // back faces culled
  EXPECT_GT(st.primitivesSetUp, 0u);
  EXPECT_GT(st.quadsShaded, 160u * 120u / 4 / 2);  // the floor and the sky cover the target
  EXPECT_GT(st.frontEndMs, 0.0);
  EXPECT_GT(st.backEndMs, 0.0);
  EXPECT_LE(st.frontEndMs + st.backEndMs, st.totalMs);
}

// Stages reading one file decode it once; with the same sampler they share
// the plan texture.
TEST(ScenePlan, ATextureFileIsDecodedOncePerColourSpace) {
  Scene s;
  TextureStage file;
  file.file = (fs::path(SOFTVK_SHARED_DATA) / "textures/mitsuba/carrot.png").string();
  for (int k = 0; k < 3; ++k) {
    Object o;
    o.mesh.generator = "cube";
    o.material.stages = {file};
    if (k == 2) o.material.stages[0].addressU = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    s.objects.push_back(o);
  }
  const PlanResult r = buildPlan(s);
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.plan.textures.size(), 2u);
  EXPECT_EQ(r.plan.objects[0].textures[0], r.plan.objects[1].textures[0]);
  EXPECT_NE(r.plan.objects[0].textures[0], r.plan.objects[2].textures[0]);
  EXPECT_TRUE(r.plan.textures[0].image.levels == r.plan.textures[1].image.levels);
  EXPECT_EQ(r.plan.textures[1].sampler.addressModeU, VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE);
}

// With the sandbox on, a scene reads files only inside its folder tree.
TEST(ScenePlan, TheSandboxKeepsFilesInsideTheScenesFolder) {
  const fs::path root = fs::path(::testing::TempDir()) / "softvk-sandbox";
  fs::remove_all(root);
  fs::create_directories(root / "scene" / "meshes");
  const fs::path bunny = fs::path(SOFTVK_SHARED_DATA) / "meshes/stanford_bunny/bun_zipper.ply";
  fs::copy_file(bunny, root / "scene" / "meshes" / "bunny.ply");
  fs::copy_file(bunny, root / "outside.ply");
  fs::create_symlink(root / "outside.ply", root / "scene" / "link.ply");
  auto planWith = [&](const std::string& file, bool sandbox) {
    Scene s;
    s.baseDir = (root / "scene").string();
    Object o;
    o.mesh.file = file;
    s.objects.push_back(o);
    RenderOptions options;
    options.sandbox = sandbox;
    return buildPlan(s, options);
  };
  EXPECT_TRUE(planWith("meshes/bunny.ply", true).ok);
  EXPECT_TRUE(planWith("meshes/../meshes/bunny.ply", true).ok);
  for (const std::string& file : std::vector<std::string>{"../outside.ply", "link.ply", (root / "outside.ply").string(), "/etc/passwd"}) {
    SCOPED_TRACE(file);
    const PlanResult r = planWith(file, true);
    EXPECT_FALSE(r.ok);
    EXPECT_EQ(r.error.rfind("objects[0].mesh.file: '" + file + "' is outside the scene's folder ", 0), 0u) << r.error;
    EXPECT_NE(r.error.find("(sandbox)"), std::string::npos) << r.error;
  }
  EXPECT_TRUE(planWith("../outside.ply", false).ok);
  fs::remove_all(root);
}

TEST(SceneFile, ErrorsNameTheFieldPath) {
  struct Case {
    const char* json;
    const char* message;
  };
  const Case cases[] = {
      {R"({"objects": [{"mesh": {"generator": "sphere"}, "material": {"shinyness": 3}}]})", "objects[0].material.shinyness: unknown field"},
      {R"({"camera": {"eye": [0, 1]}})", "camera.eye: expected an array of 3 numbers"},
      {R"({"image": {"width": 0}})", "image.width: expected an integer in [1, 16384]"},
      {R"({"lights": [{"color": [1, "red", 0]}]})", "lights[0].color[1]: expected a number"},
      {R"({"objects": [{"mesh": {"generator": "teapot"}}]})", "objects[0].mesh.generator: unknown value \"teapot\""},
      {R"({"objects": [{"name": "x"}]})", "objects[0]: missing field \"mesh\""},
      {R"({"objects": [{"mesh": {"generator": "cube"}, "material": "gold"}]})", "objects[0].material: no material named \"gold\""},
      {R"({"objects": [{"mesh": {"generator": "cube"}, "mode": "toon"}]})", "objects[0].mode: unknown mode"},
      {R"({"camera": {"eye": [0, 0, 0], "target": [0, 0, 0]}})", "camera: eye and target must differ"},
      {R"({"objects": [{"mesh": {"generator": "cube"}, "material": {"alpha": 1.5}}]})", "objects[0].material.alpha: expected a number in [0, 1]"},
      {R"({"lights": [{}, {}, {}, {}, {}, {}, {}, {}, {}]})", "lights: expected an array of at most 8 lights"},
      {R"({"objects": [{"mesh": {"generator": "cube"}, "material": {"textures": [{"file": "a.png", "procedural": "checker"}]}}]})",
       "objects[0].material.textures[0]: give exactly one of"},
      {R"([1, 2])", "(top level): expected an object"},
      {R"({"objects": [)", "not valid JSON"},
      {R"({"image": {"width": 1e999}})", "not valid JSON"},  // a number beyond double: found by fuzzing
      {R"({"ambient": [0.1, 0.1, 0.1], "ambient": [1, 1, 1]})", "ambient: appears twice in the object"},
      {R"({"lights": [{"color": [1, 1, 1]}, {"color": [1, 1, 1], "color": [0, 0, 0]}]})", "lights[1].color: appears twice"},
      {R"({"ambient": [1e39, 0, 0]})", "ambient[0]: 1e+39 is beyond the range of a 32-bit float"},
      {R"({"camera": {"fovy": -3.5e38}})", "camera.fovy: -3.5e+38 is beyond the range of a 32-bit float"},
  };
  for (const Case& c : cases) {
    const SceneFileResult r = parseSceneJson(c.json, "test.json", ".");
    EXPECT_FALSE(r.ok) << c.json;
    EXPECT_NE(r.error.find(c.message), std::string::npos) << "got: " << r.error;
    EXPECT_EQ(r.error.rfind("test.json: ", 0), 0u) << r.error;
  }
}

// The tree's printing and destruction recurse: nesting is checked before
// the tree is built (100,000 levels crashed the stack).
TEST(SceneFile, DeepNestingIsAnErrorNotACrash) {
  const std::string deep = std::string(100000, '[') + std::string(100000, ']');
  const std::string cases[] = {deep, R"({"ambient": )" + deep + "}", R"({"objects": [{"name": )" + deep + "}]}",
                               R"({"image": {"width": )" + deep + "}}"};
  for (const std::string& json : cases) {
    const SceneFileResult r = parseSceneJson(json, "deep.json", ".");
    EXPECT_FALSE(r.ok);
    EXPECT_NE(r.error.find("nested deeper than 64 levels"), std::string::npos) << r.error.substr(0, 200);
    EXPECT_LT(r.error.size(), 200u);
  }
  std::string ok = R"({"objects": [{"mesh": {"generator": "cube"}, "name": )";
  ok += std::string(kMaxSceneNesting - 3, '[') + "0" + std::string(kMaxSceneNesting - 3, ']') + "}]}";
  const SceneFileResult r = parseSceneJson(ok, "ok.json", ".");  // 64 levels parse (and the name is refused)
  EXPECT_NE(r.error.find("objects[0].name: expected a string"), std::string::npos) << r.error.substr(0, 200);
}

TEST(SceneFile, AValidFileRenders) {
  const char* json = R"({
    "image": {"width": 64, "height": 48, "clear": [0, 0, 0, 1]},
    "camera": {"eye": [0, 1, 4], "target": [0, 0, 0], "fovy": 40},
    "ambient": [0.1, 0.1, 0.1],
    "lights": [{"position": [2, 4, 3], "shadows": true, "bias": {"constant": 1.5}}],
    "materials": {"red": {"diffuse": [0.9, 0.1, 0.1], "specular": [0.5, 0.5, 0.5], "shininess": 40}},
    "objects": [
      {"name": "ball", "mesh": {"generator": "sphere", "radius": 0.7}, "material": "red", "mode": "phong"},
      {"mesh": {"generator": "plane", "size": 6}, "transform": {"translate": [0, -0.7, 0]}, "mode": "gouraud",
       "material": {"textures": [{"procedural": "checker", "mode": "modulate", "filter": "nearest", "address": "clamp-to-edge"}]}}
    ]})";
  const SceneFileResult r = parseSceneJson(json, "ok.json", ".");
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.scene.objects.size(), 2u);
  EXPECT_EQ(r.scene.objects[0].material.diffuse.x, 0.9f);
  const RenderOutput out = render(r.scene);
  ASSERT_TRUE(out.ok);
  EXPECT_EQ(out.width, 64u);
}

TEST(SceneRender, EverySharedMeshRendersWithoutError) {
  int rendered = 0;
  for (const auto& e : fs::recursive_directory_iterator(kData / "meshes")) {
    if (!e.is_regular_file()) continue;
    Scene s = meshScene(e.path().string(), ShadingMode::Phong);
    s.image = {48, 48, VK_FORMAT_R8G8B8A8_UNORM, {0, 0, 0, 1}};
    RenderOptions o;
    o.workers = 0;
    const RenderOutput out = renderScene(s, o);
    EXPECT_TRUE(out.ok) << e.path() << ": " << out.error;
    ++rendered;
  }
  EXPECT_GE(rendered, 100);
}

// The benchmark's frames (ExecuteOptions::timedFramesStoreDepth false:
// the main passes' depth stored with DONT_CARE, kept in the tiles) give the
// output of frames that store it: the demo (shadow maps, textures,
// blending). Stencil with DONT_CARE: Render.DepthStoreOpDontCareRendersTheSameColour.
TEST(ScenePlan, TimedFramesWithoutDepthStoreGiveTheSameOutput) {
  Scene s = demoScene();
  s.image.width = 200;
  s.image.height = 150;
  PlanResult planned = buildPlan(s);
  ASSERT_TRUE(planned.ok) << planned.error;
  ExecuteOptions stored, discarded;
  stored.frames = discarded.frames = 2;
  discarded.timedFramesStoreDepth = false;
  const RenderOutput a = executePlan(planned.plan, stored), b = executePlan(planned.plan, discarded);
  ASSERT_TRUE(a.ok) << a.error;
  ASSERT_TRUE(b.ok) << b.error;
  EXPECT_TRUE(a.color == b.color);
  EXPECT_TRUE(a.depth == b.depth);
  EXPECT_EQ(b.frameMs.size(), 2u);  // the output frame is not timed
  size_t covered = 0;               // the depth is the frame's, not a blank
  for (float z : b.depth) covered += z < 1.0f ? 1 : 0;
  EXPECT_GT(covered, b.depth.size() / 10);
}

TEST(SceneRender, DemoSceneRendersAndIsDeterministic) {
  Scene s = demoScene();
  s.image.width = 256;
  s.image.height = 192;
  RenderOptions one, seven;
  one.workers = 1;
  seven.workers = 7;
  const RenderOutput a = render(s, one), b = render(s, seven);
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_TRUE(a.color == b.color);
  EXPECT_GT(a.triangles, 1000u);
}

}  // namespace
}  // namespace softvk::scene
