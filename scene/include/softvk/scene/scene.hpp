// Scene descriptions: what a scene file (docs/scene-format.md) or the
// built-in demo says, and the renderer that draws one through softvk.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/math.hpp"
#include "softvk/pipeline/state.hpp"
#include "softvk/scene/mesh.hpp"
#include "softvk/types.hpp"

namespace softvk::scene {

enum class ShadingMode { Wireframe, HiddenLine, Constant, Flat, Gouraud, Phong, Cel };
enum class BlendMode { Auto, Opaque, Alpha };  // Auto: alpha blending when alpha < 1

const char* shadingModeName(ShadingMode m);
std::optional<ShadingMode> parseShadingMode(const std::string& name);

struct TextureStage {
  std::string file;        // image file (PNG, JPEG, TGA, BMP, HDR); or
  std::string procedural;  // "checker"
  Vec3<float> colorA{1, 1, 1}, colorB{0, 0, 0};  // checker colours (sRGB-encoded values)
  uint32_t checkerSize = 8, checkerTiles = 8;
  int mode = 2;  // TextureMode: 1 replace, 2 modulate, 3 add, 4 decal
  VkFilter magFilter = VK_FILTER_LINEAR, minFilter = VK_FILTER_LINEAR;
  VkSamplerMipmapMode mipmapMode = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  VkSamplerAddressMode addressU = VK_SAMPLER_ADDRESS_MODE_REPEAT, addressV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  bool mipmaps = true;
  bool srgb = true;  // colour textures are sRGB-encoded (shading.md §6)
};

struct Material {
  Vec3<float> emission{0, 0, 0}, ambient{0.2f, 0.2f, 0.2f}, diffuse{0.8f, 0.8f, 0.8f}, specular{0, 0, 0};
  float shininess = 32.0f, alpha = 1.0f;
  bool vertexColors = true;  // per-vertex colours modulate ambient, diffuse and alpha
  std::vector<TextureStage> stages;  // at most 2
  TexGen texgen = TexGen::None;      // coordinates to generate when the mesh has none (or always, with `force`)
  int texgenAxis = 1;                // planar: 0 x, 1 y, 2 z (the projection axis)
  bool texgenForce = false;
};

struct MeshSource {
  std::string file;       // PLY path, or
  std::string generator;  // "sphere", "torus", "cube", "plane", "cylinder"
  float radius = 1.0f, minorRadius = 0.3f, size = 1.0f, height = 1.0f;
  uint32_t segments = 48, rings = 24;
  bool unitFit = false;
};

struct Transform {
  Vec3<float> scale{1, 1, 1};
  Vec3<float> rotateDegrees{0, 0, 0};  // applied x, then y, then z
  Vec3<float> translate{0, 0, 0};
  Mat4<float> matrix() const;          // T · Rz · Ry · Rx · S
};

struct Object {
  std::string name;
  MeshSource mesh;
  Transform transform;
  Material material;
  ShadingMode mode = ShadingMode::Phong;
  bool cull = true;                 // back faces culled
  BlendMode blend = BlendMode::Auto;
  bool depthTest = true, depthWrite = true;
  bool castsShadows = true;
  Vec3<float> wireColor{0, 0, 0};   // hidden-line edges (mode HiddenLine)
};

struct Light {
  Vec3<float> position{4, 6, 4};
  Vec3<float> color{1, 1, 1};
  Vec3<float> attenuation{1, 0, 0};  // a0, a1, a2
  bool shadows = false;
  uint32_t shadowMapSize = 1024;
  float biasConstant = 2.0f, biasSlope = 2.5f, biasClamp = 0.0f;
};

struct Camera {
  Vec3<float> eye{0, 1.5f, 4}, target{0, 0, 0}, up{0, 1, 0};
  float fovyDegrees = 45.0f, nearPlane = 0.1f, farPlane = 100.0f;
  bool autoFit = false;  // place the eye to frame the scene's bounding sphere
};

struct ImageSettings {
  uint32_t width = 800, height = 600;
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  Vec4<float> clear{0.1f, 0.1f, 0.12f, 1.0f};
};

// A scene's own tolerance for `softvk compare` (command-line options win),
// for scenes that exist to show a documented lavapipe difference.
struct CompareTolerance {
  std::optional<double> minWithinOneLsb;      // share of covered pixels within 1 LSB
  std::optional<double> maxCoverageMismatch;  // coverage mismatches per covered pixel
  std::string reason;                         // why: the rule it shows (docs/lavapipe-rules.md)
};

struct Scene {
  ImageSettings image;
  Camera camera;
  Vec3<float> ambient{0.2f, 0.2f, 0.2f};
  std::vector<Light> lights;  // at most 8
  std::vector<Object> objects;
  bool pcf = false;           // 2x2 percentage-closer filtering of shadows
  std::string baseDir;        // relative file names resolve against it
  CompareTolerance compare;
};

// The built-in demo: procedural meshes and texture only (no data files).
Scene demoScene();
// A bare PLY with shading.md's unit fit and a default camera and light.
Scene meshScene(const std::string& plyPath, ShadingMode mode);

// Matrices per shading.md §1.
Mat4<float> lookAt(const Vec3<float>& eye, const Vec3<float>& target, const Vec3<float>& up);
Mat4<float> perspective(float fovyRadians, float aspect, float nearPlane, float farPlane);
Mat4<float> normalMatrix(const Mat4<float>& model);  // inverse-transpose of the upper 3x3

inline constexpr uint64_t kDefaultMemoryLimit = uint64_t{4} << 30;

struct RenderOptions {
  uint32_t workers = 2;
  std::optional<ShadingMode> modeOverride;
  // Every texture sampler's LOD computation (pipeline/state.hpp): exact, or
  // the piecewise-linear log2 that lavapipe uses (faster, ≤ 0.043 off in λ).
  LodPrecision lodPrecision = LodPrecision::Exact;
  // Bytes rendering may take: meshes, textures and plan buffers while the
  // plan is built, then the device's buffers and images besides the plan.
  // Going over it is an error naming the object, field or file.
  uint64_t memoryLimit = kDefaultMemoryLimit;
  // Loading (buildPlan checks it before each object) and then the frame's
  // submission (the shadow passes and the main pass are one,
  // DeviceCreateInfo::submitTimeoutMs) together may take this long before
  // they stop with an error. 0: no limit.
  uint64_t timeoutMs = 0;
  // Mesh and texture files only inside the scene's folder tree
  // (Scene::baseDir; symbolic links followed), for scenes from untrusted
  // sources.
  bool sandbox = false;
};

struct RenderOutput {
  bool ok = false;
  std::string error;
  uint32_t width = 0, height = 0;
  VkFormat format = VK_FORMAT_R8G8B8A8_UNORM;
  std::vector<std::byte> color;  // texels of `format`, row 0 at the top
  std::vector<float> depth;      // depth in [0,1] as float (D24 converted), row 0 at the top
  std::vector<uint8_t> stencil;  // when the depth format has stencil, row 0 at the top
  double loadMs = 0, renderMs = 0;  // renderMs: the last frame, submit to fence
  std::vector<double> frameMs;      // every timed frame (executePlan with frames > 1)
  uint64_t triangles = 0;
  std::vector<std::string> warnings;  // renderScene: the plan's (PlanResult::warnings)
  softvk::SubmissionStatistics statistics;  // the last frame's (Device::lastSubmissionStatistics)
};

RenderOutput renderScene(const Scene& scene, const RenderOptions& options = {});

}  // namespace softvk::scene
