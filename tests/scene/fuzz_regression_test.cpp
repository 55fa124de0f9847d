// Every input the fuzzers found a problem with (tests/fuzz-regressions/,
// one folder per fuzz target) runs through the same entry point here, in
// every build: it must give a result or an error that says something, and
// no crash or sanitizer report.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/ply.hpp"
#include "softvk/scene/scene_file.hpp"
#include "softvk/scene/texture.hpp"

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;

std::vector<std::pair<std::string, std::vector<std::byte>>> inputs(const std::string& target) {
  std::vector<std::pair<std::string, std::vector<std::byte>>> out;
  const fs::path dir = fs::path(SOFTVK_FUZZ_REGRESSIONS) / target;
  if (!fs::is_directory(dir)) return out;  // none found for this target yet
  for (const auto& e : fs::directory_iterator(dir)) {
    std::ifstream in(e.path(), std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
    out.emplace_back(e.path().filename().string(), std::vector<std::byte>(reinterpret_cast<const std::byte*>(bytes.data()),
                                                                          reinterpret_cast<const std::byte*>(bytes.data()) + bytes.size()));
  }
  return out;
}

TEST(FuzzRegressions, SceneFiles) {
  const auto files = inputs("scene");
  EXPECT_FALSE(files.empty());
  for (const auto& [name, bytes] : files) {
    const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const SceneFileResult r = parseSceneJson(text, name, "/nonexistent-softvk-fuzz");
    if (!r.ok) {
      EXPECT_FALSE(r.error.empty()) << name;
      continue;
    }
    const PlanResult p = buildPlan(r.scene);
    EXPECT_TRUE(p.ok || !p.error.empty()) << name;
  }
}

// The render fuzzer's entry point and limits (fuzz/render_fuzzer.cpp).
TEST(FuzzRegressions, RenderedScenes) {
  const auto files = inputs("render");
  EXPECT_FALSE(files.empty());
  for (const auto& [name, bytes] : files) {
    const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
    const SceneFileResult r = parseSceneJson(text, name, "/nonexistent-softvk-fuzz");
    ASSERT_TRUE(r.ok || !r.error.empty()) << name;
    if (!r.ok) continue;
    RenderOptions options;
    options.workers = 1;
    options.memoryLimit = uint64_t{256} << 20;
    options.timeoutMs = 2000;
    const RenderOutput out = renderScene(r.scene, options);
    EXPECT_TRUE(out.ok || !out.error.empty()) << name;
  }
}

TEST(FuzzRegressions, PlyFiles) {
  for (const auto& [name, bytes] : inputs("ply")) {
    const PlyResult r = parsePly(bytes, name);
    EXPECT_TRUE(r.ok || !r.error.empty()) << name;
  }
}

TEST(FuzzRegressions, Textures) {
  for (const auto& [name, bytes] : inputs("texture")) {
    TextureImage image;
    std::string error;
    const bool ok = decodeTexture(bytes, name, true, image, error);
    EXPECT_TRUE(ok || !error.empty()) << name;
  }
}

}  // namespace
}  // namespace softvk::scene
