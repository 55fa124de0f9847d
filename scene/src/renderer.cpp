// Scene renderer: builds device resources for a Scene, renders the shadow
// maps and the main pass (opaque objects, then transparent ones back to
// front), and reads the image back. Everything goes through the public API.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <map>
#include <numbers>

#include "softvk/readback.hpp"
#include "softvk/scene/ply.hpp"
#include "softvk/scene/scene.hpp"
#include "softvk/scene/texture.hpp"
#include "softvk/shaders/shading.hpp"
#include "softvk/softvk.hpp"

namespace softvk::scene {
namespace {

using shaders::FrameUniforms;
using shaders::ObjectUniforms;

struct SceneVertex {
  float position[3];
  float normal[3];
  float color[4];
  float uv[2];
};
struct Corners {
  float p[9];
};

class Failed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws with the device's message when a call fails (caught in renderScene).
void check(Device& d, Result r, const char* what) {
  if (r != Result::Success) throw Failed(std::string(what) + ": " + d.lastError().message);
}

std::string resolve(const Scene& s, const std::string& file) {
  if (file.empty() || file[0] == '/' || s.baseDir.empty()) return file;
  return s.baseDir + "/" + file;
}

Mesh buildMesh(const Scene& s, const Object& o) {
  Mesh m;
  const MeshSource& src = o.mesh;
  if (!src.file.empty()) {
    PlyResult r = loadPly(resolve(s, src.file));
    if (!r.ok) throw Failed(r.error);
    m = std::move(r.mesh);
  } else if (src.generator == "sphere") {
    m = makeSphere(src.radius, src.segments, src.rings);
  } else if (src.generator == "torus") {
    m = makeTorus(src.radius, src.minorRadius, src.segments, src.rings);
  } else if (src.generator == "cube") {
    m = makeCube(src.size);
  } else if (src.generator == "plane") {
    m = makePlane(src.size, src.size, std::max(1u, src.segments / 4));
  } else if (src.generator == "cylinder") {
    m = makeCylinder(src.radius, src.height, src.segments);
  } else {
    throw Failed("object '" + o.name + "': unknown mesh generator '" + src.generator + "'");
  }
  if (src.unitFit) unitFit(m);
  if (m.normals.size() != m.positions.size()) computeNormals(m);
  const bool textured = !o.material.stages.empty();
  if ((textured && m.texcoords.empty()) || (o.material.texgen != TexGen::None && (o.material.texgenForce || m.texcoords.empty()))) {
    generateTexcoords(m, o.material.texgen == TexGen::None ? TexGen::Planar : o.material.texgen, o.material.texgenAxis);
  }
  return m;
}

struct GpuObject {
  const Object* desc = nullptr;
  ShadingMode mode = ShadingMode::Phong;
  Buffer vertices, corners, indices, uniforms;
  uint32_t indexCount = 0, vertexCount = 0;
  bool flatLayout = false;  // de-indexed with per-vertex triangle corners
  DescriptorSet set;
  Vec3<float> worldCenter{0, 0, 0};
  bool transparent = false;
};

struct PipelineKey {
  ShadingMode mode;
  int variant;  // 0 normal, 1 hidden-line depth pass, 2 shadow pass
  bool cull, blend, depthTest, depthWrite, shadows;
  auto operator<=>(const PipelineKey&) const = default;
};

class Renderer {
 public:
  Renderer(const Scene& s, const RenderOptions& opt) : scene_(s), opt_(opt) {
    DeviceCreateInfo info;
    info.workerCount = opt.workers;
    device_ = Device::create(info);
    if (!device_) throw Failed("cannot create the device");
  }

  RenderOutput run() {
    RenderOutput out;
    const auto t0 = std::chrono::steady_clock::now();
    Device& d = *device_;
    if (scene_.lights.size() > shaders::kMaxLights) throw Failed("a scene has at most 8 lights");
    createLayouts();
    createObjects(out);
    const auto t1 = std::chrono::steady_clock::now();
    out.loadMs = std::chrono::duration<double, std::milli>(t1 - t0).count();
    computeFrame();
    createShadowMaps();
    writeFrameSet();
    record();
    Fence fence;
    check(d, d.createFence(false, &fence), "createFence");
    check(d, d.getQueue().submit(cb_, fence), "submit");
    check(d, d.waitForFence(fence), "waitForFence");
    out.renderMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    const ImageSettings& im = scene_.image;
    out.width = im.width;
    out.height = im.height;
    out.format = im.format;
    check(d, readImage(d, color_, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_COLOR_BIT, 0, 0,
                       {im.width, im.height}, formatInfo(im.format).texelBytes, out.color), "readImage(colour)");
    std::vector<std::byte> depth;
    check(d, readImage(d, depth_, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0,
                       {im.width, im.height}, 4, depth), "readImage(depth)");
    out.depth.resize(depth.size() / 4);
    std::memcpy(out.depth.data(), depth.data(), depth.size());
    out.ok = true;
    return out;
  }

 private:
  void createLayouts() {
    Device& d = *device_;
    DescriptorSetLayoutCreateInfo frame;
    frame.bindings.push_back({0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER});
    for (uint32_t i = 0; i < shaders::kMaxLights; ++i) {
      frame.bindings.push_back({shaders::kShadowMapBinding + i, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER});
    }
    check(d, d.createDescriptorSetLayout(frame, &frameLayout_), "frame set layout");
    DescriptorSetLayoutCreateInfo object;
    object.bindings = {{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER},
                       {shaders::kTextureBinding, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER},
                       {shaders::kTextureBinding + 1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER}};
    check(d, d.createDescriptorSetLayout(object, &objectLayout_), "object set layout");
    check(d, d.createPipelineLayout({{frameLayout_, objectLayout_}, sizeof(Mat4<float>)}, &layout_), "pipeline layout");
    // Stand-ins for unused bindings: a white texture and a depth map at 1.0.
    white_ = uploadTexture(makeChecker(1, 1, {1, 1, 1}, {1, 1, 1}, false));
    SamplerCreateInfo plain;
    check(d, d.createSampler(plain, &plainSampler_), "sampler");
    SamplerCreateInfo cmp;
    cmp.compareEnable = true;
    cmp.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    cmp.addressModeU = cmp.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    cmp.magFilter = cmp.minFilter = scene_.pcf ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    check(d, d.createSampler(cmp, &shadowSampler_), "shadow sampler");
    check(d, d.createImage({VK_FORMAT_D32_SFLOAT, {1, 1}, 1, 1, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &noShadow_),
          "dummy shadow map");
    const float one = 1.0f;
    check(d, writeDepth(noShadow_, one), "dummy shadow map upload");
    check(d, d.createImageView({noShadow_}, &noShadowView_), "dummy shadow view");
  }

  Result writeDepth(Image image, float value) {
    Device& d = *device_;
    CommandPool pool;
    CommandBuffer cb;
    check(d, d.createCommandPool(&pool), "pool");
    check(d, d.allocateCommandBuffer(pool, &cb), "cb");
    (void)cb.begin(true);
    const VkImageSubresourceRange range{VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
    ImageMemoryBarrier b0{image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, range};
    (void)cb.pipelineBarrier({&b0, 1});
    (void)cb.clearDepthStencilImage(image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {value, 0}, range);
    ImageMemoryBarrier b1{image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, range};
    (void)cb.pipelineBarrier({&b1, 1});
    Result r = cb.end();
    if (r == Result::Success) r = d.getQueue().submit(cb);
    if (r == Result::Success) r = d.waitIdle();
    (void)d.destroyCommandPool(pool);
    return r;
  }

  ImageView uploadTexture(TextureImage t) {
    Device& d = *device_;
    Image image;
    check(d, d.createImage({t.format, {t.width, t.height}, static_cast<uint32_t>(t.levels.size()), 1,
                            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &image), "texture image");
    for (uint32_t l = 0; l < t.levels.size(); ++l) {
      const uint32_t w = std::max(1u, t.width >> l), h = std::max(1u, t.height >> l);
      check(d, writeImage(d, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, l, 0, {w, h}, t.levels[l]),
            "texture upload");
    }
    ImageView view;
    check(d, d.createImageView({image, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_UNDEFINED,
                                {VK_IMAGE_ASPECT_COLOR_BIT, 0, static_cast<uint32_t>(t.levels.size()), 0, 1}}, &view),
          "texture view");
    return view;
  }

  std::pair<ImageView, Sampler> stageTexture(const TextureStage& st) {
    TextureImage t;
    if (!st.file.empty()) {
      std::string error;
      if (!loadTexture(resolve(scene_, st.file), st.srgb, t, error)) throw Failed(error);
    } else if (st.procedural == "checker") {
      t = makeChecker(st.checkerSize, st.checkerTiles, st.colorA, st.colorB, st.srgb);
    } else {
      throw Failed("texture stage: give a file or procedural \"checker\"");
    }
    if (st.mipmaps) generateMipmaps(t);
    SamplerCreateInfo si;
    si.magFilter = st.magFilter;
    si.minFilter = st.minFilter;
    si.mipmapMode = st.mipmapMode;
    si.addressModeU = st.addressU;
    si.addressModeV = st.addressV;
    Sampler smp;
    check(*device_, device_->createSampler(si, &smp), "texture sampler");
    return {uploadTexture(std::move(t)), smp};
  }

  void createObjects(RenderOutput& out) {
    Device& d = *device_;
    Bounds world;
    for (const Object& o : scene_.objects) {
      GpuObject g;
      g.desc = &o;
      g.mode = opt_.modeOverride.value_or(o.mode);
      Mesh m = buildMesh(scene_, o);
      out.triangles += m.triangleCount();
      const Mat4<float> model = o.transform.matrix();
      // World bounds (for the camera, shadows and transparency sorting).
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
        if (!world.valid) world = ob;
        world.lo = min(world.lo, ob.lo);
        world.hi = max(world.hi, ob.hi);
      }
      // Vertex data; flat shading de-indexes so each corner knows its triangle.
      std::vector<SceneVertex> verts;
      auto vertex = [&](uint32_t i) {
        SceneVertex v{};
        std::memcpy(v.position, &m.positions[i], 12);
        std::memcpy(v.normal, &m.normals[i], 12);
        const Vec4<float> c = m.colors.empty() ? Vec4<float>{1, 1, 1, 1} : m.colors[i];
        std::memcpy(v.color, &c, 16);
        if (!m.texcoords.empty()) std::memcpy(v.uv, &m.texcoords[i], 8);
        return v;
      };
      g.flatLayout = g.mode == ShadingMode::Flat || g.mode == ShadingMode::Constant;
      if (g.flatLayout) {
        std::vector<Corners> corners;
        for (size_t t = 0; t < m.triangleCount(); ++t) {
          Corners c{};
          for (int k = 0; k < 3; ++k) std::memcpy(c.p + 3 * k, &m.positions[m.indices[3 * t + k]], 12);
          for (int k = 0; k < 3; ++k) {
            SceneVertex v = vertex(m.indices[3 * t + k]);
            if (!m.faceColors.empty()) std::memcpy(v.color, &m.faceColors[t], 16);
            verts.push_back(v);
            corners.push_back(c);
          }
        }
        g.vertexCount = static_cast<uint32_t>(verts.size());
        if (!corners.empty()) {
          check(d, createBufferWithData(d, std::as_bytes(std::span(corners)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &g.corners), "corners");
        }
      } else {
        for (uint32_t i = 0; i < m.vertexCount(); ++i) verts.push_back(vertex(i));
        g.indexCount = static_cast<uint32_t>(m.indices.size());
        if (g.indexCount > 0) {
          check(d, createBufferWithData(d, std::as_bytes(std::span(m.indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, &g.indices), "indices");
        }
      }
      if (!verts.empty()) {
        check(d, createBufferWithData(d, std::as_bytes(std::span(verts)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &g.vertices), "vertices");
      }
      // Object uniforms and descriptor set.
      const Material& mat = o.material;
      if (mat.stages.size() > 2) throw Failed("object '" + o.name + "': at most 2 texture stages");
      ObjectUniforms u{};
      u.model = model;
      u.normalMatrix = normalMatrix(model);
      u.emission = {mat.emission, 0.0f};
      u.ambient = {mat.ambient, 0.0f};
      u.diffuse = {mat.diffuse, mat.alpha};
      u.specular = {mat.specular, mat.shininess};
      u.params = {mat.vertexColors ? 1.0f : 0.0f, 0.0f, 0.0f, 0.0f};
      if (g.mode == ShadingMode::Wireframe || g.mode == ShadingMode::HiddenLine) u.params.x = 0.0f;
      std::array<std::pair<ImageView, Sampler>, 2> textures{{{white_, plainSampler_}, {white_, plainSampler_}}};
      for (size_t k = 0; k < mat.stages.size(); ++k) {
        textures[k] = stageTexture(mat.stages[k]);
        (k == 0 ? u.params.y : u.params.z) = static_cast<float>(mat.stages[k].mode);
      }
      g.transparent = o.blend == BlendMode::Alpha || (o.blend == BlendMode::Auto && mat.alpha < 1.0f);
      check(d, createBufferWithData(d, std::as_bytes(std::span(&u, 1)), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &g.uniforms), "object uniforms");
      check(d, d.allocateDescriptorSet(objectLayout_, &g.set), "object set");
      std::vector<WriteDescriptorSet> writes(3);
      writes[0].dstSet = g.set;
      writes[0].bufferInfo = {g.uniforms, 0, VK_WHOLE_SIZE};
      for (uint32_t k = 0; k < 2; ++k) {
        writes[k + 1].dstSet = g.set;
        writes[k + 1].dstBinding = shaders::kTextureBinding + k;
        writes[k + 1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        writes[k + 1].imageInfo = {textures[k].second, textures[k].first, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      }
      check(d, d.updateDescriptorSets(writes), "object descriptors");
      objects_.push_back(g);
    }
    worldBounds_ = world;
  }

  void computeFrame() {
    const Camera& c = scene_.camera;
    const ImageSettings& im = scene_.image;
    Vec3<float> eye = c.eye;
    const Vec3<float> centre = worldBounds_.valid ? worldBounds_.center() : Vec3<float>(0.0f);
    const float radius = worldBounds_.valid ? 0.5f * length(worldBounds_.hi - worldBounds_.lo) : 1.0f;
    if (c.autoFit && worldBounds_.valid) {
      const float dist = radius / std::sin(c.fovyDegrees * std::numbers::pi_v<float> / 360.0f);
      eye = centre + normalize_or(c.eye - c.target, Vec3<float>(0, 0, 1)) * dist;
    }
    const Vec3<float> target = c.autoFit ? centre : c.target;
    const Mat4<float> view = lookAt(eye, target, c.up);
    const Mat4<float> proj = perspective(c.fovyDegrees * std::numbers::pi_v<float> / 180.0f,
                                         static_cast<float>(im.width) / static_cast<float>(im.height), c.nearPlane, c.farPlane);
    frame_.viewProj = proj * view;
    frame_.eye = {eye, 1.0f};
    frame_.ambient = {scene_.ambient, 0.0f};
    frame_.params = {static_cast<float>(scene_.lights.size()), scene_.pcf ? 1.0f : 0.0f, 0.0f, 0.0f};
    eye_ = eye;
    for (size_t i = 0; i < scene_.lights.size(); ++i) {
      const Light& l = scene_.lights[i];
      shaders::LightData& ld = frame_.lights[i];
      ld.position = {l.position, 1.0f};
      ld.color = {l.color, 0.0f};
      ld.attenuation = {l.attenuation, l.shadows ? 1.0f : 0.0f};
      ld.shadowViewProj = Mat4<float>::identity();
      if (!l.shadows) continue;
      // SHADING.md §5: the light looks at the scene's bounding sphere.
      const float delta = length(l.position - centre);
      const float fovy = delta > radius ? 2.0f * std::asin(std::min(radius / delta, 1.0f)) : 120.0f * std::numbers::pi_v<float> / 180.0f;
      const float nearPlane = std::max(delta - radius, 0.01f), farPlane = delta + radius;
      const Vec3<float> dir = normalize_or(centre - l.position, Vec3<float>(0, -1, 0));
      const Vec3<float> up = std::fabs(dir.y) > 0.99f ? Vec3<float>(1, 0, 0) : Vec3<float>(0, 1, 0);
      ld.shadowViewProj = perspective(fovy, 1.0f, nearPlane, farPlane) * lookAt(l.position, centre, up);
    }
  }

  void createShadowMaps() {
    Device& d = *device_;
    shadowViews_.assign(shaders::kMaxLights, noShadowView_);
    shadowImages_.assign(shaders::kMaxLights, Image{});
    for (size_t i = 0; i < scene_.lights.size(); ++i) {
      const Light& l = scene_.lights[i];
      if (!l.shadows) continue;
      check(d, d.createImage({VK_FORMAT_D32_SFLOAT, {l.shadowMapSize, l.shadowMapSize}, 1, 1,
                              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT}, &shadowImages_[i]),
            "shadow map");
      check(d, d.createImageView({shadowImages_[i]}, &shadowViews_[i]), "shadow map view");
    }
  }

  // Two frame sets: the main pass's reads the shadow maps; the shadow pass's
  // points at the stand-in, since a map is an attachment while it is drawn.
  void writeFrameSet() {
    Device& d = *device_;
    check(d, createBufferWithData(d, std::as_bytes(std::span(&frame_, 1)), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &frameBuffer_), "frame uniforms");
    for (DescriptorSet* set : {&frameSet_, &shadowPassSet_}) {
      check(d, d.allocateDescriptorSet(frameLayout_, set), "frame set");
      std::vector<WriteDescriptorSet> writes(1 + shaders::kMaxLights);
      writes[0].dstSet = *set;
      writes[0].bufferInfo = {frameBuffer_, 0, VK_WHOLE_SIZE};
      for (uint32_t i = 0; i < shaders::kMaxLights; ++i) {
        WriteDescriptorSet& w = writes[1 + i];
        w.dstSet = *set;
        w.dstBinding = shaders::kShadowMapBinding + i;
        w.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        w.imageInfo = {shadowSampler_, set == &frameSet_ ? shadowViews_[i] : noShadowView_, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      }
      check(d, d.updateDescriptorSets(writes), "frame descriptors");
    }
  }

  Pipeline pipeline(const PipelineKey& key) {
    if (auto it = pipelines_.find(key); it != pipelines_.end()) return it->second;
    GraphicsPipelineCreateInfo info;
    info.vertexBindings = {{0, sizeof(SceneVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
    info.vertexAttributes = {{shaders::kPositionLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 0},
                             {shaders::kNormalLocation, 0, VK_FORMAT_R32G32B32_SFLOAT, 12},
                             {shaders::kColorLocation, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 24},
                             {shaders::kUvLocation, 0, VK_FORMAT_R32G32_SFLOAT, 40}};
    const bool flat = key.variant == 0 && (key.mode == ShadingMode::Flat || key.mode == ShadingMode::Constant);
    if (flat) {
      info.vertexBindings.push_back({1, sizeof(Corners), VK_VERTEX_INPUT_RATE_VERTEX});
      for (uint32_t k = 0; k < 3; ++k) info.vertexAttributes.push_back({shaders::kCorner0Location + k, 1, VK_FORMAT_R32G32B32_SFLOAT, 12 * k});
    }
    info.layout = layout_;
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
    Device& d = *device_;
    Pipeline p;
    Result r = Result::ErrorValidation;
    if (key.variant == 2) {  // shadow pass: depth only, with the light's bias
      info.rasterization.depthBiasEnable = true;
      info.dynamicStates.push_back(VK_DYNAMIC_STATE_DEPTH_BIAS);
      r = d.createGraphicsPipeline(info, shaders::ShadowVS{}, shaders::ShadowFS{}, &p);
    } else {
      info.rendering.colorAttachmentFormats = {scene_.image.format};
      if (key.variant == 1) {  // hidden-line: fill depth only, pushed back a little
        blend.colorWriteMask = 0;
        info.rasterization.depthBiasEnable = true;
        info.rasterization.depthBiasConstantFactor = 4.0f;
        info.rasterization.depthBiasSlopeFactor = 1.0f;
      }
      info.colorBlendAttachments = {blend};
      switch (key.mode) {
        case ShadingMode::Wireframe:
        case ShadingMode::HiddenLine:
          if (key.variant == 0) {
            info.rasterization.polygonMode = VK_POLYGON_MODE_LINE;
            if (key.mode == ShadingMode::HiddenLine) info.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
          }
          r = d.createGraphicsPipeline(info, shaders::SurfaceVS{}, shaders::UnlitFS{}, &p);
          break;
        case ShadingMode::Constant: r = d.createGraphicsPipeline(info, shaders::ConstantVS{}, shaders::FlatFS{}, &p); break;
        case ShadingMode::Flat: r = d.createGraphicsPipeline(info, shaders::FlatVS{key.shadows}, shaders::FlatFS{}, &p); break;
        case ShadingMode::Gouraud: r = d.createGraphicsPipeline(info, shaders::GouraudVS{}, shaders::GouraudFS{key.shadows}, &p); break;
        case ShadingMode::Phong: r = d.createGraphicsPipeline(info, shaders::SurfaceVS{}, shaders::PhongFS{key.shadows}, &p); break;
        case ShadingMode::Cel: r = d.createGraphicsPipeline(info, shaders::SurfaceVS{}, shaders::CelFS{key.shadows}, &p); break;
      }
    }
    check(d, r, "createGraphicsPipeline");
    pipelines_[key] = p;
    return p;
  }

  void draw(const GpuObject& g, const PipelineKey& key) {
    if (g.vertexCount == 0 && g.indexCount == 0) return;
    const VkDeviceSize zero[2] = {0, 0};
    check(*device_, cb_.bindPipeline(pipeline(key)), "bindPipeline");
    const DescriptorSet sets[2] = {key.variant == 2 ? shadowPassSet_ : frameSet_, g.set};
    check(*device_, cb_.bindDescriptorSets(layout_, 0, sets), "bindDescriptorSets");
    if (g.flatLayout && key.variant == 0) {
      const Buffer bufs[2] = {g.vertices, g.corners};
      check(*device_, cb_.bindVertexBuffers(0, bufs, zero), "bindVertexBuffers");
      check(*device_, cb_.draw(g.vertexCount), "draw");
    } else if (g.flatLayout) {
      check(*device_, cb_.bindVertexBuffers(0, {&g.vertices, 1}, {zero, 1}), "bindVertexBuffers");
      check(*device_, cb_.draw(g.vertexCount), "draw");
    } else {
      check(*device_, cb_.bindVertexBuffers(0, {&g.vertices, 1}, {zero, 1}), "bindVertexBuffers");
      check(*device_, cb_.bindIndexBuffer(g.indices, 0, VK_INDEX_TYPE_UINT32), "bindIndexBuffer");
      check(*device_, cb_.drawIndexed(g.indexCount), "drawIndexed");
    }
  }

  void beginPass(ImageView colorView, ImageView depthView, uint32_t w, uint32_t h, const Vec4<float>& clear) {
    RenderingInfo ri;
    ri.renderArea = {{0, 0}, {w, h}};
    if (colorView) {
      RenderingAttachmentInfo a;
      a.imageView = colorView;
      a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      a.clearValue.color = {{clear.x, clear.y, clear.z, clear.w}};
      ri.colorAttachments = {a};
    }
    ri.depthAttachment.imageView = depthView;
    ri.depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
    ri.depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    ri.depthAttachment.clearValue.depthStencil = {1.0f, 0};
    check(*device_, cb_.beginRendering(ri), "beginRendering");
    check(*device_, cb_.setViewport({0, 0, static_cast<float>(w), static_cast<float>(h), 0, 1}), "setViewport");
    check(*device_, cb_.setScissor({{0, 0}, {w, h}}), "setScissor");
  }

  void record() {
    Device& d = *device_;
    const ImageSettings& im = scene_.image;
    check(d, d.createImage({im.format, {im.width, im.height}, 1, 1, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &color_),
          "colour image");
    check(d, d.createImage({VK_FORMAT_D32_SFLOAT, {im.width, im.height}, 1, 1,
                            VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &depth_), "depth image");
    ImageView colorView, depthView;
    check(d, d.createImageView({color_}, &colorView), "colour view");
    check(d, d.createImageView({depth_}, &depthView), "depth view");
    CommandPool pool;
    check(d, d.createCommandPool(&pool), "pool");
    check(d, d.allocateCommandBuffer(pool, &cb_), "command buffer");
    check(d, cb_.begin(), "begin");
    const VkImageSubresourceRange depthRange{VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
    // Shadow maps.
    for (size_t i = 0; i < scene_.lights.size(); ++i) {
      const Light& l = scene_.lights[i];
      if (!l.shadows) continue;
      ImageMemoryBarrier toAttachment{shadowImages_[i], VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, depthRange};
      check(d, cb_.pipelineBarrier({&toAttachment, 1}), "barrier");
      beginPass({}, shadowViews_[i], l.shadowMapSize, l.shadowMapSize, {});
      check(d, cb_.setDepthBias(l.biasConstant, l.biasClamp, l.biasSlope), "setDepthBias");
      const Mat4<float>& lightViewProj = frame_.lights[i].shadowViewProj;
      check(d, cb_.pushConstants(layout_, 0, std::as_bytes(std::span(&lightViewProj, 1))), "pushConstants");
      for (const GpuObject& g : objects_) {
        if (!g.desc->castsShadows || g.transparent) continue;
        draw(g, {g.mode, 2, g.desc->cull, false, true, true, false});
      }
      check(d, cb_.endRendering(), "endRendering");
      ImageMemoryBarrier toSampled{shadowImages_[i], VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, depthRange};
      check(d, cb_.pipelineBarrier({&toSampled, 1}), "barrier");
    }
    // Main pass: opaque objects, then transparent ones from back to front.
    const ImageMemoryBarrier toAttachment[] = {
        {color_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}},
        {depth_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, depthRange}};
    check(d, cb_.pipelineBarrier(toAttachment), "barrier");
    beginPass(colorView, depthView, im.width, im.height, im.clear);
    const bool anyShadows = std::any_of(scene_.lights.begin(), scene_.lights.end(), [](const Light& l) { return l.shadows; });
    std::vector<const GpuObject*> transparent;
    for (const GpuObject& g : objects_) {
      if (g.transparent) {
        transparent.push_back(&g);
        continue;
      }
      drawMain(g, anyShadows, false);
    }
    std::stable_sort(transparent.begin(), transparent.end(), [&](const GpuObject* a, const GpuObject* b) {
      return length(a->worldCenter - eye_) > length(b->worldCenter - eye_);
    });
    for (const GpuObject* g : transparent) drawMain(*g, anyShadows, true);
    check(d, cb_.endRendering(), "endRendering");
    check(d, cb_.end(), "end");
  }

  void drawMain(const GpuObject& g, bool shadows, bool transparent) {
    const Object& o = *g.desc;
    switch (g.mode) {
      case ShadingMode::Wireframe:  // every edge, no hidden-surface removal
        draw(g, {g.mode, 0, false, transparent, false, false, false});
        return;
      case ShadingMode::HiddenLine:  // depth of the surfaces first, then the visible edges
        draw(g, {g.mode, 1, o.cull, false, true, true, false});
        draw(g, {g.mode, 0, o.cull, transparent, true, false, false});
        return;
      default:
        draw(g, {g.mode, 0, o.cull, transparent, o.depthTest, o.depthWrite && !transparent, shadows && g.mode != ShadingMode::Constant});
    }
  }

  const Scene& scene_;
  RenderOptions opt_;
  std::unique_ptr<Device> device_;
  DescriptorSetLayout frameLayout_, objectLayout_;
  PipelineLayout layout_;
  ImageView white_, noShadowView_;
  Image noShadow_;
  Sampler plainSampler_, shadowSampler_;
  std::vector<GpuObject> objects_;
  Bounds worldBounds_;
  FrameUniforms frame_{};
  Vec3<float> eye_{0, 0, 0};
  std::vector<Image> shadowImages_;
  std::vector<ImageView> shadowViews_;
  Buffer frameBuffer_;
  DescriptorSet frameSet_, shadowPassSet_;
  std::map<PipelineKey, Pipeline> pipelines_;
  Image color_, depth_;
  CommandBuffer cb_;
};

}  // namespace

RenderOutput renderScene(const Scene& scene, const RenderOptions& options) {
  try {
    Renderer r(scene, options);
    return r.run();
  } catch (const Failed& e) {
    RenderOutput out;
    out.error = e.what();
    return out;
  } catch (const std::bad_alloc&) {
    RenderOutput out;
    out.error = "out of memory";
    return out;
  }
}

}  // namespace softvk::scene
