// Texture files, sRGB, mipmaps, texture stage modes and texgen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>

#include "softvk/pipeline/format.hpp"
#include "softvk/scene/mesh.hpp"
#include "softvk/scene/texture.hpp"
#include "softvk/shaders/lighting.hpp"

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;

TEST(Texture, EverySharedTextureFileLoadsOrFailsClearly) {
  int loaded = 0, failed = 0;
  for (const auto& e : fs::recursive_directory_iterator(fs::path(SOFTVK_SHARED_DATA) / "textures")) {
    if (!e.is_regular_file()) continue;
    TextureImage t;
    std::string error;
    if (loadTexture(e.path().string(), true, t, error)) {
      ++loaded;
      EXPECT_GT(t.width, 0u);
      EXPECT_EQ(t.levels[0].size(), size_t{t.width} * t.height * formatInfo(t.format).texelBytes) << e.path();
    } else {
      ++failed;
      EXPECT_NE(error.find(e.path().string()), std::string::npos) << error;
    }
  }
  EXPECT_GE(loaded, 18);  // PNG, JPEG, TGA (both kinds) and BMP all decode
  RecordProperty("failed", failed);
}

TEST(Texture, MissingAndNonImageFilesAreRejected) {
  TextureImage t;
  std::string error;
  EXPECT_FALSE(loadTexture("/nonexistent/file.png", true, t, error));
  EXPECT_NE(error.find("/nonexistent/file.png"), std::string::npos);
  const fs::path ply = fs::path(SOFTVK_SHARED_DATA) / "meshes/assimp/cube.ply";
  EXPECT_FALSE(loadTexture(ply.string(), true, t, error));
}

TEST(Texture, MipmapsAverageInLinearSpace) {
  TextureImage t = makeChecker(1, 4, {1, 1, 1}, {0, 0, 0}, true);  // 4x4 black/white
  generateMipmaps(t);
  ASSERT_EQ(t.levels.size(), 3u);
  EXPECT_EQ(t.levels[1].size(), 2u * 2u * 4u);
  EXPECT_EQ(t.levels[2].size(), 4u);
  // Each 2x2 block is half white: linear 0.5, which encodes as sRGB 188.
  EXPECT_EQ(std::to_integer<int>(t.levels[1][0]), 188);
  EXPECT_EQ(std::to_integer<int>(t.levels[2][0]), 188);
  EXPECT_NEAR(loadColor(VK_FORMAT_R8G8B8A8_SRGB, t.levels[2].data()).x, 0.5f, 0.003f);
}

TEST(Texture, StageModesFollowTheFormulas) {
  // A 1x1 texture T = (0.5, 0.25, 1.0, a) bound at stage 0.
  for (float a : {1.0f, 0.5f}) {
    std::array<float, 4> texel{0.5f, 0.25f, 1.0f, a};
    TextureView view;
    view.format = VK_FORMAT_R32G32B32A32_SFLOAT;
    view.levelCount = view.layerCount = 1;
    view.levels[0] = {reinterpret_cast<const std::byte*>(texel.data()), 1, 1, 16, 16};
    SamplerState sampler;
    ShaderResources res;
    res.sets[shaders::kObjectSet][shaders::kTextureBinding].kind = DescriptorBinding::Kind::CombinedImageSampler;
    res.sets[shaders::kObjectSet][shaders::kTextureBinding].image = {&view, &sampler, {}};
    shaders::ObjectUniforms o{};
    const Vec3<float> B{0.2f, 0.4f, 0.6f};
    auto apply = [&](shaders::TextureMode m) {
      o.params.y = static_cast<float>(m);
      return shaders::applyTextures(res, o, B, 0.8f, Vec2<float>{0.5f, 0.5f});
    };
    const Vec4<float> rep = apply(shaders::TextureMode::Replace);
    EXPECT_FLOAT_EQ(rep.x, 0.5f);
    EXPECT_FLOAT_EQ(rep.w, 0.8f * a);
    const Vec4<float> mod = apply(shaders::TextureMode::Modulate);
    EXPECT_FLOAT_EQ(mod.y, 0.4f * 0.25f);
    EXPECT_FLOAT_EQ(mod.w, 0.8f * a);
    const Vec4<float> add = apply(shaders::TextureMode::Add);
    EXPECT_FLOAT_EQ(add.z, 1.6f);  // clamped later, by the shader
    EXPECT_FLOAT_EQ(add.w, 0.8f * a);  // every stage multiplies alpha (shading.md §4)
    const Vec4<float> dec = apply(shaders::TextureMode::Decal);
    EXPECT_FLOAT_EQ(dec.x, 0.2f + (0.5f - 0.2f) * a);
    EXPECT_FLOAT_EQ(dec.w, 0.8f * a);
    const Vec4<float> off = apply(shaders::TextureMode::Off);
    EXPECT_FLOAT_EQ(off.x, 0.2f);
    // Unlit: the first stage gives B = T whatever its mode (shading.md §3).
    o.params.w = 1.0f;
    for (shaders::TextureMode m : {shaders::TextureMode::Modulate, shaders::TextureMode::Add, shaders::TextureMode::Decal}) {
      const Vec4<float> u = apply(m);
      EXPECT_FLOAT_EQ(u.x, 0.5f);
      EXPECT_FLOAT_EQ(u.y, 0.25f);
      EXPECT_FLOAT_EQ(u.w, 0.8f * a);
    }
    o.params.w = 0.0f;
  }
}

TEST(Texture, TexgenMappings) {
  Mesh plane = makePlane(2, 2, 4);
  plane.texcoords.clear();
  generateTexcoords(plane, TexGen::Planar, 1);
  for (size_t i = 0; i < plane.positions.size(); ++i) {
    EXPECT_NEAR(plane.texcoords[i].x, plane.positions[i].x / 2 + 0.5f, 1e-6f);
    EXPECT_NEAR(plane.texcoords[i].y, plane.positions[i].z / 2 + 0.5f, 1e-6f);
  }
  Mesh sphere = makeSphere(1, 16, 8);
  generateTexcoords(sphere, TexGen::Spherical);
  for (size_t i = 0; i < sphere.positions.size(); ++i) {
    const Vec3<float>& p = sphere.positions[i];
    EXPECT_NEAR(sphere.texcoords[i].y, 0.5f + std::asin(std::clamp(p.y, -1.0f, 1.0f)) / 3.14159265f, 1e-5f);
    EXPECT_NEAR(sphere.texcoords[i].x, 0.5f + std::atan2(p.z, p.x) / 6.2831853f, 1e-5f);
  }
  Mesh cyl = makeCylinder(0.5f, 2, 12);
  generateTexcoords(cyl, TexGen::Cylindrical);
  for (size_t i = 0; i < cyl.positions.size(); ++i) EXPECT_NEAR(cyl.texcoords[i].y, (cyl.positions[i].y + 1) / 2, 1e-6f);
}

}  // namespace
}  // namespace softvk::scene
