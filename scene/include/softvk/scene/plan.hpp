// Frame plans: everything needed to render a Scene, independent of the
// driver that runs it. buildPlan() loads meshes and textures, computes the
// matrices and uniform blocks, and lists the passes and draws, each draw with
// its full pipeline state (a softvk GraphicsPipelineCreateInfo) and the
// shader pair it uses. softvk's executor (renderScene) and the conformance
// harness's lavapipe executor both run the same plan, so both drivers get the
// same data and the same state, one to one.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "softvk/scene/scene.hpp"
#include "softvk/scene/texture.hpp"
#include "softvk/shaders/lighting.hpp"
#include "softvk/types.hpp"

namespace softvk::scene {

// The shader pairs a plan can use; each has a functor pair in shaders/ and
// GLSL twins in shaders/glsl/, listed in shader_pairs.hpp.
enum class ShaderPair : uint8_t { Unlit, Constant, Flat, Gouraud, Phong, Cel, Shadow };

// Vertex layout of every plan mesh (binding 0) and of flat shading's
// triangle corners (binding 1).
struct PlanVertex {
  float position[3];
  float normal[3];
  float color[4];
  float uv[2];
};
struct PlanCorners {
  float p[9];
};

struct PlanTexture {
  TextureImage image;           // with its mip chain
  SamplerCreateInfo sampler;
};

struct PlanObject {
  std::string name;
  std::vector<PlanVertex> vertices;
  std::vector<PlanCorners> corners;  // flat and constant shading: one per vertex (see below)
  // Three per triangle; buildPlan always indexes, and with flat and
  // constant shading each triangle's first vertex is its own, carrying its
  // corners and face colour. Empty: the vertices are the triangles.
  std::vector<uint32_t> indices;
  shaders::ObjectUniforms uniforms{};
  std::array<int, 2> textures{-1, -1};  // indices into FramePlan::textures (-1: the white stand-in)
  Vec3<float> worldCenter{0, 0, 0};
};

struct PlanPipeline {
  GraphicsPipelineCreateInfo info;  // layout left null: the executor supplies its own
  ShaderPair shaders = ShaderPair::Phong;
  bool shadows = false;             // the shader pair's shadow lookups on
  bool texCoords = true;            // false: no texture stage is on, the shaders' untextured varyings serve
};

struct PlanDraw {
  uint32_t object = 0;
  uint32_t pipeline = 0;            // index into FramePlan::pipelines
};

struct PlanPass {
  bool shadowPass = false;          // depth only, into shadowMaps[light]
  uint32_t light = 0;
  uint32_t width = 0, height = 0;
  Vec4<float> clear{0, 0, 0, 1};
  uint8_t clearStencil = 0;         // main pass, when FramePlan::depthFormat has stencil
  float biasConstant = 0, biasClamp = 0, biasSlope = 0;  // dynamic depth bias (shadow passes)
  Mat4<float> pushConstants = Mat4<float>::identity();   // the light's view-projection (shadow passes)
  std::vector<PlanDraw> draws;
};

struct FramePlan {
  ImageSettings image;
  // The main pass's depth attachment: D32_SFLOAT, or D24_UNORM_S8_UINT for
  // plans that use stencil (the pipelines' rendering formats must agree).
  VkFormat depthFormat = VK_FORMAT_D32_SFLOAT;
  bool pcf = false;
  shaders::FrameUniforms frame{};
  std::array<uint32_t, shaders::kMaxLights> shadowMapSize{};  // 0: no shadow map for that light
  std::vector<PlanObject> objects;
  std::vector<PlanTexture> textures;
  std::vector<PlanPipeline> pipelines;
  std::vector<PlanPass> passes;  // shadow passes first, then the main pass
  uint64_t triangles = 0;
  uint64_t bytes = 0;  // what buildPlan counted against RenderOptions::memoryLimit
  // The camera the frame uniforms were computed from (a scene's autoFit
  // already applied: eye and target placed), and the scene's bounding
  // sphere in world space (a viewer frames it).
  Camera camera;
  Vec3<float> boundsCentre{0.0f, 0.0f, 0.0f};
  float boundsRadius = 1.0f;
};

struct PlanResult {
  bool ok = false;
  std::string error;
  FramePlan plan;
  std::vector<std::string> warnings;  // tolerated problems in the files read (PLY), each naming its object and file
};

PlanResult buildPlan(const Scene& scene, const RenderOptions& options = {});

// Points the plan's frame at `camera` (its eye and target as given, no
// autoFit): the view-projection and eye of the frame uniforms, computed as
// buildPlan computes them, and plan.camera. Shadow maps do not depend on
// the camera, so the rest of the plan stays valid.
void setPlanCamera(FramePlan& plan, const Camera& camera);

// Descriptor layout every executor builds (see shaders/lighting.hpp): set 0 =
// frame UBO + 8 shadow maps, set 1 = object UBO + 2 textures, and 64 bytes of
// push constants.
inline constexpr uint32_t kPlanPushConstantBytes = sizeof(Mat4<float>);

// Whether an executor can render `plan`'s main depth format (empty) or why
// not; and a depth aspect copied to a buffer (D32: floats; D24: the low 24
// bits of each 32-bit word) as floats in [0,1].
std::string checkPlanDepthFormat(const FramePlan& plan);
// Whether a light of the frame casts shadows (Gouraud's shadowing
// varyings, and its twin, serve only then).
bool anyShadowingLight(const FramePlan& plan);
// The depth aspect as copied into a buffer of 4 bytes per texel (D16 fills
// its first half), as floats: one per 4 bytes.
std::vector<float> depthAsFloat(VkFormat format, std::span<const std::byte> copied);

// Runs a plan on softvk (what renderScene does after buildPlan).
RenderOutput executePlan(const FramePlan& plan, uint32_t workers);

// Benchmarking: everything is created and recorded once, then the command
// buffer is submitted `warmupFrames` times untimed and `frames` times timed
// (submit to fence wait each), and the image of the last frame read back.
struct ExecuteOptions {
  uint32_t workers = 2;
  uint32_t warmupFrames = 0;
  uint32_t frames = 1;
  bool avx512 = true;  // DeviceCreateInfo::avx512
  uint64_t memoryBudget = 0;  // DeviceCreateInfo::memoryBudget (0: none)
  uint64_t submitTimeoutMs = 0;  // DeviceCreateInfo::submitTimeoutMs (0: none)
  // false: the warm-up and timed frames store no depth or stencil in their
  // main passes (storeOp DONT_CARE, as a frame whose depth no one reads;
  // softvk then keeps the target in its tiles), and one more frame,
  // untimed, stores them for the output.
  bool timedFramesStoreDepth = true;
  // Called just before the first timed submit and just after the last
  // timed fence wait (e.g. to count allocations in steady state).
  std::function<void()> timedFramesBegin, timedFramesEnd;
};
RenderOutput executePlan(const FramePlan& plan, const ExecuteOptions& options);

// A plan set up on a device once and rendered again and again: what a
// viewer needs. Between frames, the camera may change (setCamera: the frame
// uniforms are rewritten; the command buffer is the same). A frame's image
// is the one executePlan gives for the plan with that camera, bit for bit.
// Anything else (modes, size, thread count) needs a new PlanRenderer.
class PlanRenderer {
 public:
  // Null, with `error` set, when the plan cannot be set up.
  static std::unique_ptr<PlanRenderer> create(FramePlan plan, const ExecuteOptions& options, std::string& error);
  ~PlanRenderer();
  PlanRenderer(const PlanRenderer&) = delete;
  PlanRenderer& operator=(const PlanRenderer&) = delete;

  const FramePlan& plan() const;
  // Empty, or what went wrong.
  std::string setCamera(const Camera& camera);
  // Renders one frame and reads back the colour, and the depth when asked.
  RenderOutput render(bool withDepth = false);

 private:
  struct Impl;
  explicit PlanRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace softvk::scene
