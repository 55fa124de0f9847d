// Frame plans (plan.hpp): a Scene turned into data, passes and pipeline
// states that any executor can run.
#include "softvk/scene/plan.hpp"
#include "softvk/scene/files.hpp"
#include "softvk/scene/shader_pairs.hpp"

#include <algorithm>
#include <cmath>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <numbers>
#include <stdexcept>

#include "softvk/pipeline/format.hpp"
#include "softvk/scene/ply.hpp"

namespace softvk::scene {
namespace {

class Failed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string resolve(const Scene& s, const std::string& file) {
  if (file.empty() || file[0] == '/' || s.baseDir.empty()) return file;
  return s.baseDir + "/" + file;
}

// resolve(), and with the sandbox on, only inside the scene's folder tree
// (symbolic links followed: one pointing out is outside too).
std::string resolve(const Scene& s, const std::string& file, bool sandbox, const std::string& field) {
  const std::string path = resolve(s, file);
  if (!sandbox) return path;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path base = fs::weakly_canonical(fs::absolute(s.baseDir.empty() ? "." : s.baseDir, ec), ec);
  const fs::path target = fs::weakly_canonical(fs::absolute(path, ec), ec);
  const auto [b, t] = std::mismatch(base.begin(), base.end(), target.begin(), target.end());
  if (ec || b != base.end() || t == target.end()) {
    throw Failed(field + ": '" + file + "' is outside the scene's folder " + base.string() + " (sandbox)");
  }
  return path;
}


// The memory a plan may take (RenderOptions::memoryLimit), counted before
// each mesh, texture and plan buffer is allocated.
class Budget {
 public:
  explicit Budget(uint64_t limit) : limit_(limit) {}
  uint64_t left() const { return limit_ - used_; }
  uint64_t used() const { return used_; }
  void reserve(uint64_t bytes, const std::string& what) {
    if (bytes > left()) {
      throw Failed(what + ": needs " + mebibytes(bytes) + " MiB, more than the " + mebibytes(left()) + " MiB left of the memory limit of " +
                   mebibytes(limit_) + " MiB (--memory-limit)");
    }
    used_ += bytes;
  }
  void release(uint64_t bytes) { used_ -= std::min(bytes, used_); }

 private:
  uint64_t limit_, used_ = 0;
};

uint64_t meshBytes(const Mesh& m) {
  return m.positions.size() * 12 + m.normals.size() * 12 + m.colors.size() * 16 + m.texcoords.size() * 8 + m.indices.size() * 4 +
         m.faceColors.size() * 16;
}

// A generated mesh's size before it is made: its vertices (position,
// normal, texcoord and their room) and indices.
uint64_t generatedBytes(const MeshSource& src) {
  const uint64_t seg = src.segments + 1, rings = src.rings + 1;
  const uint64_t vertices = src.generator == "cube" ? 24 : src.generator == "plane" ? (seg / 4 + 2) * (seg / 4 + 2) : seg * (rings + 4);
  return vertices * 48 + vertices * 6 * 4;
}

// A generated mesh must fit one draw (DeviceLimits::maxDrawInvocations),
// checked before it is made.
void checkGeneratedSize(const MeshSource& src, const std::string& field) {
  const uint64_t indices = src.generator == "cube" || src.generator == "plane" ? 0 : uint64_t{src.segments} * src.rings * 6;
  const uint64_t kMaxIndices = DeviceLimits{}.maxDrawInvocations;
  if (indices > kMaxIndices) {
    throw Failed(field + ".mesh: " + std::to_string(src.segments) + " x " + std::to_string(src.rings) + " segments make " +
                 std::to_string(indices) + " indices, more than the " + std::to_string(kMaxIndices) + " a draw takes");
  }
}

Mesh generateMesh(const Object& o, const StopRequested& stop) {
  const MeshSource& src = o.mesh;
  if (src.generator == "sphere") return makeSphere(src.radius, src.segments, src.rings, stop);
  if (src.generator == "torus") return makeTorus(src.radius, src.minorRadius, src.segments, src.rings, stop);
  if (src.generator == "cube") return makeCube(src.size);
  if (src.generator == "plane") return makePlane(src.size, src.size, std::max(1u, src.segments / 4), stop);
  if (src.generator == "cylinder") return makeCylinder(src.radius, src.height, src.segments, stop);
  throw Failed("object '" + o.name + "': unknown mesh generator '" + src.generator + "'");
}

// `field`: the object's path in a scene file, for errors and warnings.
// `timeUp` says when loading has run over the time limit: a generator stops
// within a row of its grid, and the object is refused.
Mesh buildMesh(const Scene& s, const Object& o, const std::string& field, std::vector<std::string>& warnings, Budget& budget,
               bool sandbox, const StopRequested& timeUp, uint64_t timeoutMs) {
  Mesh m;
  const MeshSource& src = o.mesh;
  if (!src.file.empty()) {
    const std::string path = resolve(s, src.file, sandbox, field + ".mesh.file");
    PlyResult r = loadPly(path, budget.left());
    if (!r.ok) throw Failed(field + ".mesh.file: " + r.error);
    for (const std::string& w : r.info.warnings) warnings.push_back(field + ".mesh.file: " + path + ": " + w);
    m = std::move(r.mesh);
  } else {
    checkGeneratedSize(src, field);
    budget.reserve(generatedBytes(src), field + ".mesh");
    m = generateMesh(o, timeUp);
    budget.release(generatedBytes(src));
    if (timeUp && timeUp()) {
      throw Failed(field + ".mesh: generating the mesh ran over the time limit of " + std::to_string(timeoutMs) + " ms (--timeout)");
    }
  }
  budget.reserve(meshBytes(m) + m.positions.size() * 20, field + ".mesh");  // with room for normals and texcoords
  if (src.unitFit) unitFit(m);
  if (m.normals.size() != m.positions.size()) computeNormals(m);
  const bool textured = !o.material.stages.empty();
  if ((textured && m.texcoords.empty()) || (o.material.texgen != TexGen::None && (o.material.texgenForce || m.texcoords.empty()))) {
    generateTexcoords(m, o.material.texgen == TexGen::None ? TexGen::Planar : o.material.texgen, o.material.texgenAxis);
  }
  return m;
}

SamplerCreateInfo samplerOf(const TextureStage& st, LodPrecision lod) {
  SamplerCreateInfo info;
  info.magFilter = st.magFilter;
  info.minFilter = st.minFilter;
  info.mipmapMode = st.mipmapMode;
  info.addressModeU = st.addressU;
  info.addressModeV = st.addressV;
  info.lodPrecision = lod;
  return info;
}

bool sameSampler(const SamplerCreateInfo& a, const SamplerCreateInfo& b) {
  return a.magFilter == b.magFilter && a.minFilter == b.minFilter && a.mipmapMode == b.mipmapMode && a.addressModeU == b.addressModeU &&
         a.addressModeV == b.addressModeV && a.lodPrecision == b.lodPrecision;
}

PlanTexture stageTexture(const Scene& s, const TextureStage& st, const std::string& field, Budget& budget, bool sandbox) {
  PlanTexture t;
  if (!st.file.empty()) {
    std::string error;
    const std::string path = resolve(s, st.file, sandbox, field + ".file");
    if (!loadTexture(path, st.srgb, t.image, error, budget.left())) throw Failed(field + ".file: " + error);
  } else if (st.procedural == "checker") {
    const uint64_t side = uint64_t{st.checkerSize} * st.checkerTiles;
    if (side > 16384) throw Failed(field + ": a checker of " + std::to_string(side) + " texels a side is over 16384");
    budget.reserve(side * side * 4, field);
    t.image = makeChecker(st.checkerSize, st.checkerTiles, st.colorA, st.colorB, st.srgb);
    budget.release(side * side * 4);
  } else {
    throw Failed("texture stage: give a file or procedural \"checker\"");
  }
  const uint64_t level0 = t.image.levels.empty() ? 0 : t.image.levels[0].size();
  budget.reserve(st.mipmaps ? level0 + level0 / 3 + 64 : level0, field);
  if (st.mipmaps) generateMipmaps(t.image);
  return t;
}

// The pipeline state of a draw.
struct PipelineKey {
  ShadingMode mode;
  int variant;  // 0 normal, 1 hidden-line depth pass, 2 shadow pass
  bool cull, blend, depthTest, depthWrite, shadows;
  bool texCoords = true;  // false: the material has no texture stage on, so the shaders drop the coordinates
  auto operator<=>(const PipelineKey&) const = default;
};

PlanPipeline makePipeline(const PipelineKey& key, VkFormat colorFormat) {
  PlanPipeline p;
  GraphicsPipelineCreateInfo& info = p.info;
  info.vertexBindings = {{0, sizeof(PlanVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{shaders::kPositionLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                           {shaders::kNormalLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
                           {shaders::kColorLocation, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 24},
                           {shaders::kUvLocation, 0, VK_FORMAT_R32G32_SFLOAT, 40}};
  const bool flat = key.variant == 0 && (key.mode == ShadingMode::Flat || key.mode == ShadingMode::Constant);
  if (flat) {
    info.vertexBindings.push_back({1, sizeof(PlanCorners), VK_VERTEX_INPUT_RATE_VERTEX});
    for (uint32_t k = 0; k < 3; ++k) {
      info.vertexAttributes.push_back({shaders::kCorner0Location + k, 1, VK_FORMAT_R32G32B32_SFLOAT, 12 * k});
    }
  }
  info.rasterization.cullMode = key.cull ? VK_CULL_MODE_BACK_BIT : VK_CULL_MODE_NONE;
  info.depthStencil.depthTestEnable = key.depthTest;
  info.depthStencil.depthWriteEnable = key.depthWrite;
  info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
  info.rendering.depthAttachmentFormat = VK_FORMAT_D32_SFLOAT;
  VkPipelineColorBlendAttachmentState blend{};
  blend.colorWriteMask = 0xf;
  if (key.blend) {
    blend.blendEnable = VK_TRUE;
    blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
    blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
    blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
    blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  }
  p.shadows = key.shadows;
  p.texCoords = key.texCoords;
  if (key.variant == 2) {  // shadow pass: depth only, with the light's bias
    info.rasterization.depthBiasEnable = true;
    info.dynamicStates.push_back(VK_DYNAMIC_STATE_DEPTH_BIAS);
    p.shaders = ShaderPair::Shadow;
    return p;
  }
  info.rendering.colorAttachmentFormats = {colorFormat};
  if (key.variant == 1) {  // hidden-line: fill depth only, pushed back a little
    blend.colorWriteMask = 0;
    info.rasterization.depthBiasEnable = true;
    info.rasterization.depthBiasConstantFactor = 4.0f;
    info.rasterization.depthBiasSlopeFactor = 1.0f;
  }
  info.colorBlendAttachments = {blend};
  const bool lines = key.mode == ShadingMode::Wireframe || key.mode == ShadingMode::HiddenLine;
  if (lines && key.variant == 0) {
    info.rasterization.polygonMode = VK_POLYGON_MODE_LINE;
    if (key.mode == ShadingMode::HiddenLine) info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
  }
  p.shaders = shadingModeInfo(key.mode).pair;
  return p;
}

class Planner {
 public:
  Planner(const Scene& s, const RenderOptions& o)
      : scene_(s), opt_(o), budget_(o.memoryLimit), start_(std::chrono::steady_clock::now()) {}

  FramePlan build() {
    if (scene_.lights.size() > shaders::kMaxLights) throw Failed("a scene has at most 8 lights");
    plan_.image = scene_.image;
    plan_.pcf = scene_.pcf;
    for (const Object& o : scene_.objects) {
      checkTime("objects[" + std::to_string(plan_.objects.size()) + "]");
      addObject(o);
    }
    checkTime("the frame");
    computeFrame();
    addPasses();
    plan_.bytes = budget_.used();
    return std::move(plan_);
  }

 private:
  void addObject(const Object& o) {
    PlanObject g;
    g.name = o.name;
    const ShadingMode mode = opt_.modeOverride.value_or(o.mode);
    modes_.push_back(mode);
    const std::string field = "objects[" + std::to_string(plan_.objects.size()) + "]";
    Mesh m = buildMesh(scene_, o, field, warnings_, budget_, opt_.sandbox, [this] { return timeUp(); }, opt_.timeoutMs);
    const uint64_t meshHeld = meshBytes(m) + m.positions.size() * 20;
    const bool flatMode = mode == ShadingMode::Flat || mode == ShadingMode::Constant;
    budget_.reserve(m.vertexCount() * sizeof(PlanVertex) +
                        (flatMode ? (m.vertexCount() + m.triangleCount()) * (sizeof(PlanCorners) + sizeof(PlanVertex)) : 0),
                    field + ": the plan's vertex buffers");
    plan_.triangles += m.triangleCount();
    const Mat4<float> model = o.transform.matrix();
    const Bounds b = m.bounds();
    if (b.valid) {
      Bounds ob;
      for (int k = 0; k < 8; ++k) {
        const Vec3<float> corner{(k & 1) ? b.hi.x : b.lo.x, (k & 2) ? b.hi.y : b.lo.y, (k & 4) ? b.hi.z : b.lo.z};
        const Vec3<float> w = (model * Vec4<float>(corner, 1.0f)).xyz();
        if (!ob.valid) ob = {w, w, true};
        ob.lo = min(ob.lo, w);
        ob.hi = max(ob.hi, w);
      }
      g.worldCenter = ob.center();
      if (!world_.valid) world_ = ob;
      world_.lo = min(world_.lo, ob.lo);
      world_.hi = max(world_.hi, ob.hi);
    }
    auto vertex = [&](uint32_t i) {
      PlanVertex v{};
      std::memcpy(v.position, &m.positions[i], 12);
      std::memcpy(v.normal, &m.normals[i], 12);
      const Vec4<float> c = m.colors.empty() ? Vec4<float>{1, 1, 1, 1} : m.colors[i];
      std::memcpy(v.color, &c, 16);
      if (!m.texcoords.empty()) std::memcpy(v.uv, &m.texcoords[i], 8);
      return v;
    };
    // Indexed; a mesh without triangles draws nothing (not its vertices
    // as triangles).
    if (m.triangleCount() > 0) {
      for (uint32_t i = 0; i < m.vertexCount(); ++i) g.vertices.push_back(vertex(i));
    }
    if (mode == ShadingMode::Flat || mode == ShadingMode::Constant) addProvokingVertices(m, g);
    g.indices = std::move(m.indices);
    const Material& mat = o.material;
    if (mat.stages.size() > 2) throw Failed("object '" + o.name + "': at most 2 texture stages");
    shaders::ObjectUniforms& u = g.uniforms;
    u.model = model;
    u.normalMatrix = normalMatrix(model);
    u.emission = {mat.emission, 0.0f};
    u.ambient = {mat.ambient, 0.0f};
    u.diffuse = {mat.diffuse, mat.alpha};
    u.specular = {mat.specular, mat.shininess};
    // A mesh without colours has white ones, which change nothing: the
    // shaders then leave them out (interpolated, a constant 1 is not exact).
    const bool meshColors = !m.colors.empty() || !m.faceColors.empty();
    u.params = {mat.vertexColors && meshColors ? 1.0f : 0.0f, 0.0f, 0.0f, 0.0f};
    if (mode == ShadingMode::Wireframe || mode == ShadingMode::HiddenLine) u.params.x = 0.0f;
    // Unlit modes show their texture: the first stage gives B = T (shading.md §3).
    const bool unlit = mode == ShadingMode::Wireframe || mode == ShadingMode::HiddenLine || mode == ShadingMode::Constant;
    u.params.w = unlit ? 1.0f : 0.0f;
    for (size_t k = 0; k < mat.stages.size(); ++k) {
      g.textures[k] = addTexture(mat.stages[k], field + ".material.textures[" + std::to_string(k) + "]");
      (k == 0 ? u.params.y : u.params.z) = static_cast<float>(mat.stages[k].mode);
    }
    budget_.release(meshHeld - g.indices.size() * 4);  // the mesh goes, its indices stay in the plan
    transparent_.push_back(o.blend == BlendMode::Alpha || (o.blend == BlendMode::Auto && mat.alpha < 1.0f));
    plan_.objects.push_back(std::move(g));
  }

  // Flat and constant shading take everything from each triangle's
  // provoking (first) vertex: it carries the triangle's three corners and
  // its face colour. A vertex is the provoking vertex of the first triangle
  // that starts with it; any other triangle starting with it gets a copy.
  static void addProvokingVertices(Mesh& m, PlanObject& g) {
    g.corners.assign(g.vertices.size(), PlanCorners{});
    std::vector<bool> claimed(g.vertices.size(), false);
    for (size_t t = 0; t < m.triangleCount(); ++t) {
      PlanCorners c{};
      for (int k = 0; k < 3; ++k) std::memcpy(c.p + 3 * k, &m.positions[m.indices[3 * t + k]], 12);
      uint32_t& first = m.indices[3 * t];
      if (claimed[first]) {
        g.vertices.push_back(g.vertices[first]);
        g.corners.emplace_back();
        first = static_cast<uint32_t>(g.vertices.size() - 1);
      } else {
        claimed[first] = true;
      }
      g.corners[first] = c;
      if (!m.faceColors.empty()) std::memcpy(g.vertices[first].color, &m.faceColors[t], 16);
    }
  }

  // Loading is bounded by the time limit too: object by object, and row by
  // row within a generated mesh.
  bool timeUp() const {
    return opt_.timeoutMs != 0 && std::chrono::steady_clock::now() - start_ > std::chrono::milliseconds(opt_.timeoutMs);
  }
  void checkTime(const std::string& where) const {
    if (timeUp()) {
      throw Failed(where + ": loading the scene ran over the time limit of " + std::to_string(opt_.timeoutMs) + " ms (--timeout)");
    }
  }

  // A texture file is decoded once per colour space and mip setting; stages
  // that also share the sampler share the plan texture.
  int addTexture(const TextureStage& st, const std::string& field) {
    const SamplerCreateInfo sampler = samplerOf(st, opt_.lodPrecision);
    const std::string key = st.file.empty() ? "" : resolve(scene_, st.file) + (st.srgb ? "\n1" : "\n0") + (st.mipmaps ? "1" : "0");
    const auto cached = key.empty() ? textureCache_.end() : textureCache_.find(key);
    if (cached != textureCache_.end()) {
      for (int i : cached->second) {
        if (sameSampler(plan_.textures[size_t(i)].sampler, sampler)) return i;
      }
      PlanTexture copy;
      copy.image = plan_.textures[size_t(cached->second.front())].image;
      for (const auto& level : copy.image.levels) budget_.reserve(level.size(), field);
      copy.sampler = sampler;
      plan_.textures.push_back(std::move(copy));
    } else {
      plan_.textures.push_back(stageTexture(scene_, st, field, budget_, opt_.sandbox));
      plan_.textures.back().sampler = sampler;
    }
    const int index = static_cast<int>(plan_.textures.size() - 1);
    if (!key.empty()) textureCache_[key].push_back(index);
    return index;
  }

  void computeFrame() {
    const Camera& c = scene_.camera;
    Vec3<float> eye = c.eye;
    const Vec3<float> centre = world_.valid ? world_.center() : Vec3<float>(0.0f);
    const float radius = world_.valid ? 0.5f * length(world_.hi - world_.lo) : 1.0f;
    if (c.autoFit && world_.valid) {
      const float dist = radius / std::sin(c.fovyDegrees * std::numbers::pi_v<float> / 360.0f);
      eye = centre + normalize_or(c.eye - c.target, Vec3<float>(0, 0, 1)) * dist;
    }
    Camera placed = c;
    placed.eye = eye;
    placed.target = c.autoFit ? centre : c.target;
    placed.autoFit = false;
    setPlanCamera(plan_, placed);
    plan_.boundsCentre = centre;
    plan_.boundsRadius = radius;
    shaders::FrameUniforms& f = plan_.frame;
    f.ambient = {scene_.ambient, 0.0f};
    f.params = {static_cast<float>(scene_.lights.size()), scene_.pcf ? 1.0f : 0.0f, 0.0f, 0.0f};
    eye_ = eye;
    for (size_t i = 0; i < scene_.lights.size(); ++i) {
      const Light& l = scene_.lights[i];
      shaders::LightData& ld = f.lights[i];
      ld.position = {l.position, 1.0f};
      ld.color = {l.color, 0.0f};
      ld.attenuation = {l.attenuation, l.shadows ? 1.0f : 0.0f};
      ld.shadowViewProj = Mat4<float>::identity();
      if (!l.shadows) continue;
      // shading.md §5: the light looks at the scene's bounding sphere.
      const float delta = length(l.position - centre);
      const float fovy = delta > radius ? 2.0f * std::asin(std::min(radius / delta, 1.0f)) : 120.0f * std::numbers::pi_v<float> / 180.0f;
      const float nearPlane = std::max(delta - radius, 0.01f), farPlane = delta + radius;
      const Vec3<float> dir = normalize_or(centre - l.position, Vec3<float>(0, -1, 0));
      const Vec3<float> up = std::fabs(dir.y) > 0.99f ? Vec3<float>(1, 0, 0) : Vec3<float>(0, 1, 0);
      ld.shadowViewProj = perspective(fovy, 1.0f, nearPlane, farPlane) * lookAt(l.position, centre, up);
      plan_.shadowMapSize[i] = l.shadowMapSize;
    }
  }

  uint32_t pipeline(const PipelineKey& key) {
    if (auto it = pipelineIndex_.find(key); it != pipelineIndex_.end()) return it->second;
    plan_.pipelines.push_back(makePipeline(key, scene_.image.format));
    const auto index = static_cast<uint32_t>(plan_.pipelines.size() - 1);
    pipelineIndex_[key] = index;
    return index;
  }

  void addPasses() {
    for (size_t i = 0; i < scene_.lights.size(); ++i) {
      const Light& l = scene_.lights[i];
      if (!l.shadows) continue;
      PlanPass pass;
      pass.shadowPass = true;
      pass.light = static_cast<uint32_t>(i);
      pass.width = pass.height = l.shadowMapSize;
      pass.biasConstant = l.biasConstant;
      pass.biasClamp = l.biasClamp;
      pass.biasSlope = l.biasSlope;
      pass.pushConstants = plan_.frame.lights[i].shadowViewProj;
      for (uint32_t k = 0; k < scene_.objects.size(); ++k) {
        const Object& o = scene_.objects[k];
        // Casters (shading.md §5): opaque, and drawing surfaces (a wireframe hides nothing).
        if (!o.castsShadows || transparent_[k] || modes_[k] == ShadingMode::Wireframe) continue;
        pass.draws.push_back({k, pipeline({modes_[k], 2, o.cull, false, true, true, false})});
      }
      plan_.passes.push_back(std::move(pass));
    }
    // Main pass: opaque objects, then transparent ones from back to front.
    PlanPass main;
    main.width = scene_.image.width;
    main.height = scene_.image.height;
    main.clear = scene_.image.clear;
    const bool anyShadows = std::any_of(scene_.lights.begin(), scene_.lights.end(), [](const Light& l) { return l.shadows; });
    std::vector<uint32_t> transparent;
    for (uint32_t k = 0; k < scene_.objects.size(); ++k) {
      if (transparent_[k]) transparent.push_back(k);
      else addMainDraws(main, k, anyShadows, false);
    }
    std::stable_sort(transparent.begin(), transparent.end(), [&](uint32_t a, uint32_t b) {
      return length(plan_.objects[a].worldCenter - eye_) > length(plan_.objects[b].worldCenter - eye_);
    });
    for (uint32_t k : transparent) addMainDraws(main, k, anyShadows, true);
    plan_.passes.push_back(std::move(main));
  }

  void addMainDraws(PlanPass& pass, uint32_t k, bool shadows, bool transparent) {
    const Object& o = scene_.objects[k];
    const ShadingMode mode = modes_[k];
    // The coordinates are interpolated only for a material with a stage on.
    const bool texCoords = std::any_of(o.material.stages.begin(), o.material.stages.end(),
                                       [](const TextureStage& t) { return t.mode != 0; });
    switch (mode) {
      case ShadingMode::Wireframe:  // every edge, no hidden-surface removal
        pass.draws.push_back({k, pipeline({mode, 0, false, transparent, false, false, false, texCoords})});
        return;
      case ShadingMode::HiddenLine:  // the surfaces' depth first, then the visible edges
        pass.draws.push_back({k, pipeline({mode, 1, o.cull, false, true, true, false, false})});
        pass.draws.push_back({k, pipeline({mode, 0, o.cull, transparent, true, false, false, texCoords})});
        return;
      default:
        pass.draws.push_back({k, pipeline({mode, 0, o.cull, transparent, o.depthTest, o.depthWrite && !transparent,
                                           shadows && mode != ShadingMode::Constant, texCoords})});
    }
  }

  const Scene& scene_;
  RenderOptions opt_;
  FramePlan plan_;
  Bounds world_;
  Vec3<float> eye_{0, 0, 0};
  std::vector<ShadingMode> modes_;
  std::vector<bool> transparent_;
  std::map<PipelineKey, uint32_t> pipelineIndex_;
  std::map<std::string, std::vector<int>> textureCache_;  // file, colour space, mips: plan textures of it
  Budget budget_;
  std::chrono::steady_clock::time_point start_;

 public:
  std::vector<std::string> warnings_;
};

}  // namespace

void setPlanCamera(FramePlan& plan, const Camera& c) {
  const ImageSettings& im = plan.image;
  const Mat4<float> view = lookAt(c.eye, c.target, c.up);
  const Mat4<float> proj = perspective(c.fovyDegrees * std::numbers::pi_v<float> / 180.0f,
                                       static_cast<float>(im.width) / static_cast<float>(im.height), c.nearPlane, c.farPlane);
  plan.frame.viewProj = proj * view;
  plan.frame.eye = {c.eye, 1.0f};
  plan.camera = c;
}

PlanResult buildPlan(const Scene& scene, const RenderOptions& options) {
  PlanResult r;
  try {
    Planner planner(scene, options);
    r.plan = planner.build();
    r.warnings = std::move(planner.warnings_);
    r.ok = true;
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  return r;
}

std::string checkPlanDepthFormat(const FramePlan& plan) {
  if (plan.depthFormat == VK_FORMAT_D32_SFLOAT || plan.depthFormat == VK_FORMAT_D24_UNORM_S8_UINT ||
      plan.depthFormat == VK_FORMAT_D16_UNORM) {
    return {};
  }
  return "FramePlan::depthFormat is " + std::string(formatInfo(plan.depthFormat).name) +
         "; a plan's main depth attachment must be D32_SFLOAT, D24_UNORM_S8_UINT or D16_UNORM";
}

bool anyShadowingLight(const FramePlan& plan) {
  const auto count = static_cast<uint32_t>(plan.frame.params.x);
  for (uint32_t i = 0; i < count && i < shaders::kMaxLights; ++i) {
    if (plan.frame.lights[i].attenuation.w != 0.0f) return true;
  }
  return false;
}

std::vector<float> depthAsFloat(VkFormat format, std::span<const std::byte> copied) {
  std::vector<float> out(copied.size() / 4);
  for (size_t i = 0; i < out.size(); ++i) {
    if (format == VK_FORMAT_D16_UNORM) {  // two bytes per texel at the buffer's start
      uint16_t v;
      std::memcpy(&v, copied.data() + i * 2, 2);
      out[i] = static_cast<float>(static_cast<double>(v) / 65535.0);
    } else if (format == VK_FORMAT_D24_UNORM_S8_UINT) {
      uint32_t word;
      std::memcpy(&word, copied.data() + i * 4, 4);
      out[i] = static_cast<float>(static_cast<double>(word & 0xffffffu) / 16777215.0);
    } else {
      std::memcpy(&out[i], copied.data() + i * 4, 4);
    }
  }
  return out;
}

}  // namespace softvk::scene
