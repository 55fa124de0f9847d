// Test harness: a device, render targets, buffers and a one-call render
// through the public API. Failures throw with the device's validation
// message, which GoogleTest reports as a test failure.
#pragma once

#include <cstring>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <unordered_map>
#include <vector>

#include "softvk/readback.hpp"
#include "softvk/softvk.hpp"

namespace softvk::test {

class Harness {
 public:
  explicit Harness(uint32_t workers = 0, uint64_t memoryBudget = 0) {
    DeviceCreateInfo info;
    info.workerCount = workers;
    info.memoryBudget = memoryBudget;
    device_ = Device::create(info);
    if (!device_) throw std::runtime_error("Device::create failed");
    check(device_->createPipelineLayout({}, &emptyLayout_), "createPipelineLayout");
  }

  Device& device() { return *device_; }
  PipelineLayout emptyLayout() const { return emptyLayout_; }

  void check(Result r, const std::string& what) const {
    if (r != Result::Success) {
      throw std::runtime_error(what + " failed: " + std::string(resultName(r)) + ": " + device_->lastError().message);
    }
  }

  template <class T>
  Buffer buffer(const std::vector<T>& data, VkBufferUsageFlags usage = VK_BUFFER_USAGE_VERTEX_BUFFER_BIT) {
    Buffer b;
    check(createBufferWithData(*device_, std::as_bytes(std::span(data)), usage, &b), "createBufferWithData");
    return b;
  }

  struct Target {
    uint32_t width = 0, height = 0;
    std::vector<VkFormat> colorFormats;
    VkFormat depthFormat = VK_FORMAT_UNDEFINED;
    std::vector<Image> color;
    std::vector<ImageView> colorViews;
    Image depth;
    ImageView depthView;
  };

  Target target(uint32_t w, uint32_t h, std::vector<VkFormat> colorFormats = {VK_FORMAT_R8G8B8A8_UNORM},
                VkFormat depthFormat = VK_FORMAT_UNDEFINED) {
    Target t;
    t.width = w;
    t.height = h;
    t.colorFormats = colorFormats;
    t.depthFormat = depthFormat;
    for (VkFormat f : colorFormats) {
      Image im;
      check(device_->createImage({f, {w, h}, 1, 1,
                                  VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT |
                                      VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                                 &im),
            "createImage(colour)");
      ImageView v;
      check(device_->createImageView({im}, &v), "createImageView(colour)");
      t.color.push_back(im);
      t.colorViews.push_back(v);
    }
    if (depthFormat != VK_FORMAT_UNDEFINED) {
      check(device_->createImage({depthFormat, {w, h}, 1, 1,
                                  VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
                                 &t.depth),
            "createImage(depth)");
      check(device_->createImageView({t.depth}, &t.depthView), "createImageView(depth)");
    }
    return t;
  }

  // A pipeline create-info for `t`'s formats with the dynamic viewport/scissor.
  GraphicsPipelineCreateInfo pipelineInfo(const Target& t) const {
    GraphicsPipelineCreateInfo info;
    info.rendering.colorAttachmentFormats = t.colorFormats;
    info.rendering.depthAttachmentFormat = t.depthFormat;
    if (formatInfo(t.depthFormat).hasStencil) info.rendering.stencilAttachmentFormat = t.depthFormat;
    info.layout = emptyLayout_;
    return info;
  }

  template <class VS, class FS>
  Pipeline pipeline(const GraphicsPipelineCreateInfo& info, VS vs = {}, FS fs = {}) {
    Pipeline p;
    check(device_->createGraphicsPipeline(info, vs, fs, &p), "createGraphicsPipeline");
    return p;
  }

  struct Clear {
    std::array<float, 4> color{0, 0, 0, 0};
    float depth = 1.0f;
    uint32_t stencil = 0;
    bool load = false;  // keep the previous contents instead of clearing
    bool keepStencil = false;  // load the stencil aspect even when clearing depth
    std::optional<VkRect2D> area;  // the render area (default: the whole target)
    bool discardDepth = false;     // depth (and stencil) storeOp DONT_CARE instead of STORE
  };

  // Records one rendering pass over the whole target, with `draws` recorded
  // inside it after the viewport and scissor are set; submits and waits.
  void render(Target& t, const std::function<void(CommandBuffer&)>& draws) { render(t, draws, Clear{}); }
  void render(Target& t, const std::function<void(CommandBuffer&)>& draws, const Clear& clear) {
    CommandPool pool;
    check(device_->createCommandPool({}, &pool), "createCommandPool");
    CommandBuffer cb;
    check(device_->allocateCommandBuffers({pool, 1}, &cb), "allocateCommandBuffers");
    check(cb.begin(), "begin");
    std::vector<ImageMemoryBarrier> toAttachment;
    for (Image im : t.color) {
      toAttachment.push_back({im, layoutOf(im), VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                              {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}});
    }
    if (t.depth) {
      toAttachment.push_back({t.depth, layoutOf(t.depth), VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL,
                              {aspects(t.depthFormat), 0, 1, 0, 1}});
    }
    check(cb.pipelineBarrier(toAttachment), "pipelineBarrier");
    RenderingInfo ri;
    ri.renderArea = clear.area.value_or(VkRect2D{{0, 0}, {t.width, t.height}});
    for (ImageView v : t.colorViews) {
      RenderingAttachmentInfo a;
      a.imageView = v;
      a.loadOp = clear.load ? VK_ATTACHMENT_LOAD_OP_LOAD : VK_ATTACHMENT_LOAD_OP_CLEAR;
      std::memcpy(a.clearValue.color.float32, clear.color.data(), sizeof(float) * 4);
      ri.colorAttachments.push_back(a);
    }
    if (t.depthView) {
      RenderingAttachmentInfo a;
      a.imageView = t.depthView;  // imageLayout left at its default: DEPTH_STENCIL_ATTACHMENT_OPTIMAL for depth
      a.loadOp = clear.load ? VK_ATTACHMENT_LOAD_OP_LOAD : VK_ATTACHMENT_LOAD_OP_CLEAR;
      a.clearValue.depthStencil = {clear.depth, clear.stencil};
      a.storeOp = clear.discardDepth ? VK_ATTACHMENT_STORE_OP_DONT_CARE : VK_ATTACHMENT_STORE_OP_STORE;
      ri.depthAttachment = a;
      if (formatInfo(t.depthFormat).hasStencil) {
        ri.stencilAttachment = a;
        if (clear.keepStencil) ri.stencilAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
      }
    }
    check(cb.beginRendering(ri), "beginRendering");
    check(cb.setViewport({0, 0, static_cast<float>(t.width), static_cast<float>(t.height), 0, 1}), "setViewport");
    check(cb.setScissor({{0, 0}, {t.width, t.height}}), "setScissor");
    draws(cb);
    check(cb.endRendering(), "endRendering");
    check(cb.end(), "end");
    Fence fence;
    check(device_->createFence({}, &fence), "createFence");
    check(device_->getQueue().submit(cb, fence), "submit");
    check(device_->waitForFences(fence), "waitForFences");
    check(device_->destroyFence(fence), "destroyFence");
    check(device_->destroyCommandPool(pool), "destroyCommandPool");
    for (Image im : t.color) layouts_[im] = VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL;
    if (t.depth) layouts_[t.depth] = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  }

  // Colour attachment `i` as raw texels.
  std::vector<std::byte> readColor(const Target& t, size_t i = 0) {
    std::vector<std::byte> out;
    check(readImage(*device_, t.color[i], layoutOf(t.color[i]), {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, out),
          "readImage(colour)");
    return out;
  }
  // RGBA8 colour attachment as bytes.
  std::vector<uint8_t> readRgba8(const Target& t, size_t i = 0) {
    const std::vector<std::byte> raw = readColor(t, i);
    std::vector<uint8_t> out(raw.size());
    std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  }
  // Depth values decoded to float.
  std::vector<float> readDepth(const Target& t) {
    std::vector<std::byte> raw;
    check(readImage(*device_, t.depth, layoutOf(t.depth), {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0}, raw),
          "readImage(depth)");
    std::vector<float> out(size_t{t.width} * t.height);
    for (size_t i = 0; i < out.size(); ++i) {
      std::byte texel[4]{};
      std::memcpy(texel, raw.data() + i * formatInfo(t.depthFormat).texelBytes, formatInfo(t.depthFormat).texelBytes);
      out[i] = loadDepth(t.depthFormat, texel);
    }
    return out;
  }
  std::vector<uint8_t> readStencil(const Target& t) {
    std::vector<std::byte> raw;
    check(readImage(*device_, t.depth, layoutOf(t.depth), {VK_IMAGE_ASPECT_STENCIL_BIT, 0, 0}, raw),
          "readImage(stencil)");
    std::vector<uint8_t> out(raw.size());
    std::memcpy(out.data(), raw.data(), raw.size());
    return out;
  }

  static VkImageAspectFlags aspects(VkFormat f) {
    const FormatInfo& i = formatInfo(f);
    VkImageAspectFlags a = 0;
    if (i.hasDepth) a |= VK_IMAGE_ASPECT_DEPTH_BIT;
    if (i.hasStencil) a |= VK_IMAGE_ASPECT_STENCIL_BIT;
    return a ? a : VkImageAspectFlags{VK_IMAGE_ASPECT_COLOR_BIT};
  }

 private:
  VkImageLayout layoutOf(Image im) const {
    auto it = layouts_.find(im);
    return it == layouts_.end() ? VK_IMAGE_LAYOUT_UNDEFINED : it->second;
  }

  std::unique_ptr<Device> device_;
  PipelineLayout emptyLayout_;
  std::unordered_map<Image, VkImageLayout> layouts_;
};

// Vertex with a clip-space position and a colour (matches shaders/basic.hpp).
struct ColorVertex {
  float x, y, z, w;
  float r, g, b, a;
};

inline GraphicsPipelineCreateInfo withColorVertexInput(GraphicsPipelineCreateInfo info) {
  info.vertexBindings = {{0, sizeof(ColorVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
  return info;
}

// Converts a pixel position (in pixels, y down) of a w×h target to clip space.
inline ColorVertex pixelVertex(float px, float py, uint32_t w, uint32_t h, float z = 0.5f,
                               std::array<float, 4> color = {1, 1, 1, 1}, float clipW = 1.0f) {
  const float x = (px / static_cast<float>(w)) * 2.0f - 1.0f;
  const float y = (py / static_cast<float>(h)) * 2.0f - 1.0f;
  return {x * clipW, y * clipW, z * clipW, clipW, color[0], color[1], color[2], color[3]};
}

}  // namespace softvk::test
