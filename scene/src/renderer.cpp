// The softvk executor of frame plans: creates the plan's resources, records
// its passes into one command buffer, submits, and reads the image back.
// Everything goes through the public API.
#include <chrono>
#include <cstring>
#include <stdexcept>

#include "softvk/readback.hpp"
#include "softvk/scene/plan.hpp"
#include "softvk/scene/shader_pairs.hpp"
#include "softvk/shaders/shading.hpp"
#include "softvk/softvk.hpp"

namespace softvk::scene {
namespace {

class Failed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws with the device's message when a call fails (caught in executePlan).
void check(Device& d, Result r, const char* what) {
  if (r == Result::Success) return;
  // The device's message starts with its call's name: not repeated when `what` is that name.
  const std::string& m = d.lastError().message;
  const std::string label = std::string(what) + ": ";
  const std::string message = m.rfind(label, 0) == 0 ? m : label + m;
  if (r == Result::ErrorOutOfDeviceMemory) {
    throw Failed(message + ", within the memory limit (RenderOptions::memoryLimit, --memory-limit)");
  }
  if (r == Result::ErrorDeviceLost) throw Failed(message + " (the frame's time limit: RenderOptions::timeoutMs, --timeout)");
  throw Failed(message);
}

struct GpuObject {
  Buffer vertices, corners, indices, uniforms;
  DescriptorSet set;
};

class Executor {
 public:
  Executor(const FramePlan& plan, const ExecuteOptions& options) : plan_(plan) {
    DeviceCreateInfo info;
    info.workerCount = options.workers;
    info.avx512 = options.avx512;
    info.memoryBudget = options.memoryBudget;
    info.submitTimeoutMs = options.submitTimeoutMs;
    device_ = Device::create(info);
    if (!device_) throw Failed("cannot create the device");
  }

  // Creates every object and records the frame's command buffers.
  void setUp(bool timedFramesStoreDepth) {
    createLayouts();
    createTextures();
    createObjects();
    createShadowMaps();
    writeFrameSets();
    createPipelines();
    record(timedFramesStoreDepth);
    check(*device_, device_->createFence({}, &fence_), "createFence");
  }

  RenderOutput run(const ExecuteOptions& options) {
    const uint32_t warmupFrames = options.warmupFrames, frames = options.frames;
    RenderOutput out;
    setUp(options.timedFramesStoreDepth);
    out.frameMs.reserve(std::max(frames, 1u));
    const uint32_t total = warmupFrames + std::max(frames, 1u);
    for (uint32_t f = 0; f < total; ++f) {
      if (f == warmupFrames && options.timedFramesBegin) options.timedFramesBegin();
      out.renderMs = submit(timedCb_);
      if (f >= warmupFrames) out.frameMs.push_back(out.renderMs);
    }
    if (options.timedFramesEnd) options.timedFramesEnd();
    if (!options.timedFramesStoreDepth) submit(cb_);  // the frame once more, storing its depth and stencil for the output
    out.statistics = device_->lastSubmissionStatistics();
    readBack(out, true);
    return out;
  }

  // One frame (the stored-depth command buffer), read back.
  RenderOutput renderOnce(bool withDepth) {
    RenderOutput out;
    out.renderMs = submit(cb_);
    out.statistics = device_->lastSubmissionStatistics();
    readBack(out, withDepth);
    return out;
  }

  // The frame uniforms rewritten (no submission is pending between frames).
  void writeFrame(const shaders::FrameUniforms& frame) {
    void* p = nullptr;
    check(*device_, device_->mapBuffer(frameBuffer_, &p), "mapBuffer(frame uniforms)");
    std::memcpy(p, &frame, sizeof frame);
    device_->unmapBuffer(frameBuffer_);
  }

 private:
  // Submits `cb` and waits: milliseconds from submit to fence.
  double submit(const CommandBuffer& cb) {
    Device& d = *device_;
    const auto t0 = std::chrono::steady_clock::now();
    check(d, d.getQueue().submit(cb, fence_), "submit");
    check(d, d.waitForFences(fence_), "waitForFences");
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    check(d, d.resetFences(fence_), "resetFences");
    return ms;
  }

  void readBack(RenderOutput& out, bool withDepth) {
    Device& d = *device_;
    const ImageSettings& im = plan_.image;
    out.width = im.width;
    out.height = im.height;
    out.format = im.format;
    out.triangles = plan_.triangles;
    check(d, readImage(d, color_, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, out.color), "readImage(colour)");
    if (withDepth) {
      std::vector<std::byte> depth;
      check(d, readImage(d, depth_, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0}, depth), "readImage(depth)");
      out.depth = depthAsFloat(plan_.depthFormat, depth);
      if (formatInfo(plan_.depthFormat).hasStencil) {
        std::vector<std::byte> stencil;
        check(d, readImage(d, depth_, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_STENCIL_BIT, 0, 0}, stencil),
              "readImage(stencil)");
        out.stencil.resize(stencil.size());
        std::memcpy(out.stencil.data(), stencil.data(), stencil.size());
      }
    }
    out.ok = true;
  }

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
    check(d, d.createPipelineLayout({{frameLayout_, objectLayout_}, kPlanPushConstantBytes}, &layout_), "pipeline layout");
    // Stand-ins for unused bindings: a white texture and a depth map at 1.0.
    PlanTexture white;
    white.image = makeChecker(1, 1, {1, 1, 1}, {1, 1, 1}, false);
    white_ = uploadTexture(white);
    SamplerCreateInfo cmp;
    cmp.compareEnable = true;
    cmp.compareOp = VK_COMPARE_OP_LESS_OR_EQUAL;
    cmp.addressModeU = cmp.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
    cmp.magFilter = cmp.minFilter = plan_.pcf ? VK_FILTER_LINEAR : VK_FILTER_NEAREST;
    check(d, d.createSampler(cmp, &shadowSampler_), "shadow sampler");
    check(d, d.createImage({VK_FORMAT_D32_SFLOAT, {1, 1}, 1, 1, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &noShadow_),
          "stand-in shadow map");
    clearDepthForSampling(noShadow_, 1.0f);
    check(d, d.createImageView({noShadow_}, &noShadowView_), "stand-in shadow view");
  }

  void clearDepthForSampling(Image image, float value) {
    Device& d = *device_;
    CommandPool pool;
    CommandBuffer cb;
    check(d, d.createCommandPool({}, &pool), "pool");
    check(d, d.allocateCommandBuffers({pool, 1}, &cb), "command buffer");
    check(d, cb.begin(true), "begin");
    const VkImageSubresourceRange range{VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
    ImageMemoryBarrier b0{image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, range};
    check(d, cb.pipelineBarrier({&b0, 1}), "barrier");
    check(d, cb.clearDepthStencilImage(image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {value, 0}, range), "clear");
    ImageMemoryBarrier b1{image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, range};
    check(d, cb.pipelineBarrier({&b1, 1}), "barrier");
    check(d, cb.end(), "end");
    check(d, d.getQueue().submit(cb), "submit");
    check(d, d.waitIdle(), "waitIdle");
    check(d, d.destroyCommandPool(pool), "destroyCommandPool");
  }

  std::pair<ImageView, Sampler> uploadTexture(const PlanTexture& t) {
    Device& d = *device_;
    const TextureImage& img = t.image;
    Image image;
    const auto levels = static_cast<uint32_t>(img.levels.size());
    check(d, d.createImage({img.format, {img.width, img.height}, levels, 1,
                            VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &image), "texture image");
    for (uint32_t l = 0; l < levels; ++l) {
      check(d, writeImage(d, image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, l, 0}, img.levels[l]),
            "texture upload");
    }
    ImageView view;
    check(d, d.createImageView({image, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_UNDEFINED, {VK_IMAGE_ASPECT_COLOR_BIT, 0, levels, 0, 1}}, &view),
          "texture view");
    Sampler sampler;
    check(d, d.createSampler(t.sampler, &sampler), "texture sampler");
    return {view, sampler};
  }

  void createTextures() {
    for (const PlanTexture& t : plan_.textures) textures_.push_back(uploadTexture(t));
  }

  void createObjects() {
    Device& d = *device_;
    for (const PlanObject& o : plan_.objects) {
      GpuObject g;
      if (!o.vertices.empty()) {
        check(d, createBufferWithData(d, std::as_bytes(std::span(o.vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &g.vertices), "vertices");
      }
      if (!o.corners.empty()) {
        check(d, createBufferWithData(d, std::as_bytes(std::span(o.corners)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &g.corners), "corners");
      }
      if (!o.indices.empty()) {
        check(d, createBufferWithData(d, std::as_bytes(std::span(o.indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, &g.indices), "indices");
      }
      check(d, createBufferWithData(d, std::as_bytes(std::span(&o.uniforms, 1)), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &g.uniforms),
            "object uniforms");
      check(d, d.allocateDescriptorSets({{objectLayout_}}, &g.set), "object set");
      std::vector<WriteDescriptorSet> writes(3);
      writes[0].dstSet = g.set;
      writes[0].bufferInfo = {g.uniforms, 0, VK_WHOLE_SIZE};
      for (uint32_t k = 0; k < 2; ++k) {
        const auto& [view, sampler] = o.textures[k] >= 0 ? textures_[static_cast<size_t>(o.textures[k])] : white_;
        writes[k + 1].dstSet = g.set;
        writes[k + 1].dstBinding = shaders::kTextureBinding + k;
        writes[k + 1].descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
        writes[k + 1].imageInfo = {sampler, view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
      }
      check(d, d.updateDescriptorSets(writes), "object descriptors");
      objects_.push_back(g);
    }
  }

  void createShadowMaps() {
    Device& d = *device_;
    shadowViews_.assign(shaders::kMaxLights, noShadowView_);
    shadowImages_.assign(shaders::kMaxLights, Image{});
    for (uint32_t i = 0; i < shaders::kMaxLights; ++i) {
      const uint32_t size = plan_.shadowMapSize[i];
      if (size == 0) continue;
      check(d, d.createImage({VK_FORMAT_D32_SFLOAT, {size, size}, 1, 1,
                              VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT}, &shadowImages_[i]),
            "shadow map");
      check(d, d.createImageView({shadowImages_[i]}, &shadowViews_[i]), "shadow map view");
    }
  }

  // Two frame sets: the main pass's reads the shadow maps; the shadow pass's
  // points at the stand-in, since a map is an attachment while it is drawn.
  void writeFrameSets() {
    Device& d = *device_;
    check(d, createBufferWithData(d, std::as_bytes(std::span(&plan_.frame, 1)), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &frameBuffer_),
          "frame uniforms");
    for (DescriptorSet* set : {&frameSet_, &shadowPassSet_}) {
      check(d, d.allocateDescriptorSets({{frameLayout_}}, set), "frame set");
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

  void createPipelines() {
    Device& d = *device_;
    for (const PlanPipeline& pp : plan_.pipelines) {
      GraphicsPipelineCreateInfo info = pp.info;
      info.layout = layout_;
      Pipeline p;
      // Without texture stages the vertex stage without texture coordinates
      // gives the same image with less to interpolate.
      const Result r = visitShaderPair(pp, anyShadowingLight(plan_), [&](auto texturedVS, auto untexturedVS, auto fs) {
        return pp.texCoords ? d.createGraphicsPipeline(info, texturedVS, fs, &p) : d.createGraphicsPipeline(info, untexturedVS, fs, &p);
      });
      check(d, r, "createGraphicsPipeline");
      pipelines_.push_back(p);
    }
  }

  void beginPass(ImageView colorView, ImageView depthView, uint32_t w, uint32_t h, const Vec4<float>& clear,
                 bool stencil = false, uint8_t clearStencil = 0, bool storeDepth = true) {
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
    ri.depthAttachment.storeOp = storeDepth ? VK_ATTACHMENT_STORE_OP_STORE : VK_ATTACHMENT_STORE_OP_DONT_CARE;
    if (stencil) {
      ri.stencilAttachment = ri.depthAttachment;
      ri.stencilAttachment.clearValue.depthStencil = {1.0f, clearStencil};
    }
    check(*device_, cb_.beginRendering(ri), "beginRendering");
    check(*device_, cb_.setViewport({0, 0, static_cast<float>(w), static_cast<float>(h), 0, 1}), "setViewport");
    check(*device_, cb_.setScissor({{0, 0}, {w, h}}), "setScissor");
  }

  void draw(const PlanPass& pass, const PlanDraw& dr) {
    Device& d = *device_;
    const PlanObject& o = plan_.objects[dr.object];
    const GpuObject& g = objects_[dr.object];
    if (o.vertices.empty()) return;
    const PlanPipeline& pp = plan_.pipelines[dr.pipeline];
    check(d, cb_.bindPipeline(pipelines_[dr.pipeline]), "bindPipeline");
    const DescriptorSet sets[2] = {pass.shadowPass ? shadowPassSet_ : frameSet_, g.set};
    check(d, cb_.bindDescriptorSets(layout_, 0, sets), "bindDescriptorSets");
    const VkDeviceSize zero[2] = {0, 0};
    if (pp.info.vertexBindings.size() == 2) {
      const Buffer bufs[2] = {g.vertices, g.corners};
      check(d, cb_.bindVertexBuffers(0, bufs, zero), "bindVertexBuffers");
    } else {
      check(d, cb_.bindVertexBuffers(0, {&g.vertices, 1}, {zero, 1}), "bindVertexBuffers");
    }
    const std::string what = "object '" + o.name + "': draw";
    if (o.indices.empty()) {
      check(d, cb_.draw(static_cast<uint32_t>(o.vertices.size())), what.c_str());
    } else {
      check(d, cb_.bindIndexBuffer(g.indices, 0, VK_INDEX_TYPE_UINT32), "bindIndexBuffer");
      check(d, cb_.drawIndexed(static_cast<uint32_t>(o.indices.size())), what.c_str());
    }
  }

  // The frame's command buffer (cb_), and the one the warm-up and timed
  // frames submit (timedCb_: cb_ itself, or, without timedStoreDepth, one
  // whose main passes store no depth or stencil).
  void record(bool timedStoreDepth) {
    Device& d = *device_;
    const ImageSettings& im = plan_.image;
    check(d, d.createImage({im.format, {im.width, im.height}, 1, 1, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &color_),
          "colour image");
    check(d, d.createImage({plan_.depthFormat, {im.width, im.height}, 1, 1,
                            VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &depth_), "depth image");
    ImageView colorView, depthView;
    check(d, d.createImageView({color_}, &colorView), "colour view");
    check(d, d.createImageView({depth_}, &depthView), "depth view");
    CommandPool pool;
    check(d, d.createCommandPool({}, &pool), "pool");
    if (!timedStoreDepth) {
      recordFrame(pool, colorView, depthView, false);
      timedCb_ = cb_;
    }
    recordFrame(pool, colorView, depthView, true);
    if (timedStoreDepth) timedCb_ = cb_;
  }

  // Records the frame's passes into a new command buffer, cb_.
  void recordFrame(CommandPool pool, ImageView colorView, ImageView depthView, bool storeDepth) {
    Device& d = *device_;
    const bool stencil = formatInfo(plan_.depthFormat).hasStencil;
    check(d, d.allocateCommandBuffers({pool, 1}, &cb_), "command buffer");
    check(d, cb_.begin(), "begin");
    const VkImageSubresourceRange depthRange{VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1};
    const VkImageSubresourceRange mainDepthRange{
        static_cast<VkImageAspectFlags>(VK_IMAGE_ASPECT_DEPTH_BIT | (stencil ? VK_IMAGE_ASPECT_STENCIL_BIT : 0)), 0, 1, 0, 1};
    for (const PlanPass& pass : plan_.passes) {
      if (pass.shadowPass) {
        const Image map = shadowImages_[pass.light];
        ImageMemoryBarrier toAttachment{map, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, depthRange};
        check(d, cb_.pipelineBarrier({&toAttachment, 1}), "barrier");
        beginPass({}, shadowViews_[pass.light], pass.width, pass.height, {});
        check(d, cb_.setDepthBias(pass.biasConstant, pass.biasClamp, pass.biasSlope), "setDepthBias");
        check(d, cb_.pushConstants(layout_, 0, std::as_bytes(std::span(&pass.pushConstants, 1))), "pushConstants");
        for (const PlanDraw& dr : pass.draws) draw(pass, dr);
        check(d, cb_.endRendering(), "endRendering");
        ImageMemoryBarrier toSampled{map, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, depthRange};
        check(d, cb_.pipelineBarrier({&toSampled, 1}), "barrier");
        continue;
      }
      const ImageMemoryBarrier toAttachment[] = {
          {color_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}},
          {depth_, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, mainDepthRange}};
      check(d, cb_.pipelineBarrier(toAttachment), "barrier");
      beginPass(colorView, depthView, pass.width, pass.height, pass.clear, stencil, pass.clearStencil, storeDepth);
      for (const PlanDraw& dr : pass.draws) draw(pass, dr);
      check(d, cb_.endRendering(), "endRendering");
    }
    check(d, cb_.end(), "end");
  }

  const FramePlan& plan_;
  std::unique_ptr<Device> device_;
  DescriptorSetLayout frameLayout_, objectLayout_;
  PipelineLayout layout_;
  std::pair<ImageView, Sampler> white_;
  Image noShadow_;
  ImageView noShadowView_;
  Sampler shadowSampler_;
  std::vector<std::pair<ImageView, Sampler>> textures_;
  std::vector<GpuObject> objects_;
  std::vector<Image> shadowImages_;
  std::vector<ImageView> shadowViews_;
  Buffer frameBuffer_;
  DescriptorSet frameSet_, shadowPassSet_;
  std::vector<Pipeline> pipelines_;
  Image color_, depth_;
  CommandBuffer cb_, timedCb_;
  Fence fence_;
};

}  // namespace

RenderOutput executePlan(const FramePlan& plan, uint32_t workers) {
  ExecuteOptions options;
  options.workers = workers;
  return executePlan(plan, options);
}

RenderOutput executePlan(const FramePlan& plan, const ExecuteOptions& options) {
  if (std::string why = checkPlanDepthFormat(plan); !why.empty()) {
    RenderOutput out;
    out.error = why;
    return out;
  }
  try {
    return Executor(plan, options).run(options);
  } catch (const std::exception& e) {
    RenderOutput out;
    out.error = e.what();
    return out;
  }
}

struct PlanRenderer::Impl {
  FramePlan plan;
  std::unique_ptr<Executor> executor;  // refers to `plan`
};

PlanRenderer::PlanRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
PlanRenderer::~PlanRenderer() = default;

std::unique_ptr<PlanRenderer> PlanRenderer::create(FramePlan plan, const ExecuteOptions& options, std::string& error) {
  if (std::string why = checkPlanDepthFormat(plan); !why.empty()) {
    error = why;
    return nullptr;
  }
  auto impl = std::make_unique<Impl>();
  impl->plan = std::move(plan);
  try {
    impl->executor = std::make_unique<Executor>(impl->plan, options);
    impl->executor->setUp(true);
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
  return std::unique_ptr<PlanRenderer>(new PlanRenderer(std::move(impl)));
}

const FramePlan& PlanRenderer::plan() const { return impl_->plan; }

std::string PlanRenderer::setCamera(const Camera& camera) {
  setPlanCamera(impl_->plan, camera);
  try {
    impl_->executor->writeFrame(impl_->plan.frame);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

RenderOutput PlanRenderer::render(bool withDepth) {
  try {
    return impl_->executor->renderOnce(withDepth);
  } catch (const std::exception& e) {
    RenderOutput out;
    out.error = e.what();
    return out;
  }
}

RenderOutput renderScene(const Scene& scene, const RenderOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult p = buildPlan(scene, options);
  if (!p.ok) {
    RenderOutput out;
    out.error = p.error;
    return out;
  }
  const double loadMs = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ExecuteOptions run;
  run.workers = options.workers;
  // The device's buffers and images within what the plan left of the limit.
  run.memoryBudget = std::max<uint64_t>(1, options.memoryLimit - std::min(options.memoryLimit, p.plan.bytes));
  // What loading left of the time limit (buildPlan checked it).
  const auto loaded = static_cast<uint64_t>(loadMs);
  run.submitTimeoutMs = options.timeoutMs == 0 ? 0 : std::max<uint64_t>(1, options.timeoutMs - std::min(options.timeoutMs, loaded));
  RenderOutput out = executePlan(p.plan, run);
  out.loadMs = loadMs;
  out.warnings = std::move(p.warnings);
  return out;
}

}  // namespace softvk::scene
