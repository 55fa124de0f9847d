// The softvk command-line program.
//
//   softvk render [scene.json | mesh.ply] [-o out.png] [--depth out.pfm]
//                 [--size WxH] [--mode MODE] [--threads N]
//   softvk info
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "softvk/scene/image_file.hpp"
#include "softvk/scene/scene.hpp"
#include "softvk/scene/scene_file.hpp"
#include "softvk/softvk.hpp"

namespace {

using namespace softvk;

bool endsWith(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int render(const std::string& input, const std::string& output, const std::string& depthOut, const std::string& size,
           const std::string& mode, uint32_t threads) {
  std::optional<scene::ShadingMode> modeOverride;
  if (!mode.empty()) {
    modeOverride = scene::parseShadingMode(mode);
    if (!modeOverride) {
      std::fprintf(stderr, "softvk render: unknown mode '%s' (wireframe, hidden-line, constant, flat, gouraud, phong, cel)\n", mode.c_str());
      return 2;
    }
  }
  scene::Scene s;
  if (input.empty()) {
    s = scene::demoScene();
  } else if (endsWith(input, ".ply") || endsWith(input, ".PLY")) {
    s = scene::meshScene(input, modeOverride.value_or(scene::ShadingMode::Phong));
  } else {
    scene::SceneFileResult r = scene::loadSceneFile(input);
    if (!r.ok) {
      std::fprintf(stderr, "softvk render: %s\n", r.error.c_str());
      return 1;
    }
    s = std::move(r.scene);
  }
  if (!size.empty()) {
    unsigned w = 0, h = 0;
    char extra = 0;
    if (std::sscanf(size.c_str(), "%ux%u%c", &w, &h, &extra) != 2 || w == 0 || h == 0 || w > 16384 || h > 16384) {
      std::fprintf(stderr, "softvk render: --size must be WxH with 1..16384 each, got '%s'\n", size.c_str());
      return 2;
    }
    s.image.width = w;
    s.image.height = h;
  }
  scene::RenderOptions options;
  options.workers = threads;
  options.modeOverride = modeOverride;
  const scene::RenderOutput out = scene::renderScene(s, options);
  if (!out.ok) {
    std::fprintf(stderr, "softvk render: %s\n", out.error.c_str());
    return 1;
  }
  std::string error;
  if (!scene::writePng(output, out.width, out.height, scene::toRgba8(out.format, out.color, out.width, out.height), &error)) {
    std::fprintf(stderr, "softvk render: %s\n", error.c_str());
    return 1;
  }
  if (!depthOut.empty() && !scene::writePfm(depthOut, out.width, out.height, out.depth, &error)) {
    std::fprintf(stderr, "softvk render: %s\n", error.c_str());
    return 1;
  }
  std::printf("softvk render: wrote %s (%ux%u, %llu triangles; load %.1f ms, render %.1f ms, %u threads)\n", output.c_str(),
              out.width, out.height, static_cast<unsigned long long>(out.triangles), out.loadMs, out.renderMs, threads);
  return 0;
}

int info() {
  auto device = Device::create({});
  if (!device) return 1;
  const DeviceProperties& p = device->properties();
  const DeviceLimits& l = p.limits;
  std::printf("deviceName                %s\n", p.deviceName);
  std::printf("deviceType                CPU\n");
  std::printf("apiVersion                %u.%u.%u\n", VK_API_VERSION_MAJOR(p.apiVersion), VK_API_VERSION_MINOR(p.apiVersion),
              VK_API_VERSION_PATCH(p.apiVersion));
  std::printf("maxImageDimension2D       %u\n", l.maxImageDimension2D);
  std::printf("maxImageArrayLayers       %u\n", l.maxImageArrayLayers);
  std::printf("maxFramebufferWidth       %u\n", l.maxFramebufferWidth);
  std::printf("maxFramebufferHeight      %u\n", l.maxFramebufferHeight);
  std::printf("maxColorAttachments       %u\n", l.maxColorAttachments);
  std::printf("maxViewportDimensions     %u x %u\n", l.maxViewportDimensions[0], l.maxViewportDimensions[1]);
  std::printf("viewportBoundsRange       [%g, %g]\n", l.viewportBoundsRange[0], l.viewportBoundsRange[1]);
  std::printf("subPixelPrecisionBits     %u\n", l.subPixelPrecisionBits);
  std::printf("subTexelPrecisionBits     %u\n", l.subTexelPrecisionBits);
  std::printf("mipmapPrecisionBits       %u\n", l.mipmapPrecisionBits);
  std::printf("maxVertexInputBindings    %u\n", l.maxVertexInputBindings);
  std::printf("maxVertexInputAttributes  %u\n", l.maxVertexInputAttributes);
  std::printf("maxVertexOutputComponents %u\n", l.maxVertexOutputComponents);
  std::printf("maxBoundDescriptorSets    %u\n", l.maxBoundDescriptorSets);
  std::printf("maxPushConstantsSize      %u\n", l.maxPushConstantsSize);
  std::printf("maxUniformBufferRange     %u\n", l.maxUniformBufferRange);
  std::printf("minUniformBufferOffsetAlignment %llu\n", static_cast<unsigned long long>(l.minUniformBufferOffsetAlignment));
  std::printf("maxDrawCount              %u\n", l.maxDrawCount);
  std::printf("maxSamplerLodBias         %g\n", l.maxSamplerLodBias);
  std::printf("lineWidthRange            [%g, %g]\n", l.lineWidthRange[0], l.lineWidthRange[1]);
  std::printf("pointSizeRange            [%g, %g]\n", l.pointSizeRange[0], l.pointSizeRange[1]);
  std::printf("strictLines               %s\n", l.strictLines ? "true" : "false");
  std::printf("formats:");
  for (VkFormat f : {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_B8G8R8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB,
                     VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32_SFLOAT, VK_FORMAT_D32_SFLOAT,
                     VK_FORMAT_D16_UNORM, VK_FORMAT_D24_UNORM_S8_UINT}) {
    std::printf(" %s", std::string(formatName(f)).c_str());
  }
  std::printf("\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"softvk: a software GPU with a Vulkan-like API"};
  app.require_subcommand(1);
  std::string input, output = "out.png", depthOut, size, mode;
  uint32_t threads = 2;
  CLI::App* r = app.add_subcommand("render", "Render a scene file, a PLY mesh, or (with no argument) the built-in demo scene");
  r->add_option("input", input, "scene.json or mesh.ply (default: the demo scene)");
  r->add_option("-o,--output", output, "PNG to write")->capture_default_str();
  r->add_option("--depth", depthOut, "also write the depth buffer as PFM");
  r->add_option("--size", size, "image size WxH (overrides the scene's)");
  r->add_option("--mode", mode, "shading mode for every object: wireframe, hidden-line, constant, flat, gouraud, phong, cel");
  r->add_option("--threads", threads, "worker threads (0: synchronous)")->capture_default_str()->check(CLI::Range(0u, 64u));
  app.add_subcommand("info", "Print the device's properties and limits");
  CLI11_PARSE(app, argc, argv);
  if (r->parsed()) return render(input, output, depthOut, size, mode, threads);
  return info();
}
