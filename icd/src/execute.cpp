// Command replay on the queue thread: turns recorded commands into renderer
// calls and memory copies. Handles are resolved under the device lock; the
// objects cannot go away while the submission is pending.
#include <algorithm>
#include <cstring>

#include "device_core.hpp"

namespace softvk::detail {
namespace {

struct ExecutionState {
  bool rendering = false;
  Framebuffer fb;
  VkRect2D renderArea{};
  const PipelineObject* pipeline = nullptr;
  VertexBuffersView vertexBuffers;
  BufferView indexBuffer;
  VkIndexType indexType = VK_INDEX_TYPE_UINT32;
  std::array<const DescriptorSetObject*, kMaxDescriptorSets> sets{};
  std::array<std::byte, kMaxPushConstantBytes> push{};
  DynamicValues dynamic;
  ShaderResources resources;  // rebuilt per draw
  // The render pass stores neither aspect of its depth/stencil target
  // (every aspect of the format attached with storeOp DONT_CARE): its end
  // lets the renderer keep the target in the tiles (Renderer::flush).
  bool discardDepthStencil = false;
};

VkRect2D intersect(const VkRect2D& a, const VkRect2D& b) {
  const int64_t x0 = std::max<int64_t>(a.offset.x, b.offset.x), y0 = std::max<int64_t>(a.offset.y, b.offset.y);
  const int64_t x1 = std::min<int64_t>(int64_t{a.offset.x} + a.extent.width, int64_t{b.offset.x} + b.extent.width);
  const int64_t y1 = std::min<int64_t>(int64_t{a.offset.y} + a.extent.height, int64_t{b.offset.y} + b.extent.height);
  VkRect2D r{};
  r.offset = {static_cast<int32_t>(x0), static_cast<int32_t>(y0)};
  r.extent = {static_cast<uint32_t>(std::max<int64_t>(0, x1 - x0)), static_cast<uint32_t>(std::max<int64_t>(0, y1 - y0))};
  return r;
}

// Copies texels of one row between buffer bytes and an image row, for the
// given aspect (depth of D24S8 keeps the stencil byte; stencil is one byte).
void copyRow(const FormatInfo& f, VkImageAspectFlags aspect, bool toImage, std::byte* image, std::byte* buffer,
             uint32_t texels) {
  if (f.klass == FormatClass::Color || f.format != VK_FORMAT_D24_UNORM_S8_UINT) {
    if (toImage) std::memcpy(image, buffer, size_t{texels} * f.texelBytes);
    else std::memcpy(buffer, image, size_t{texels} * f.texelBytes);
    return;
  }
  for (uint32_t i = 0; i < texels; ++i) {
    uint32_t packed;
    std::memcpy(&packed, image + size_t{i} * 4, 4);
    if (aspect == VK_IMAGE_ASPECT_STENCIL_BIT) {
      if (toImage) packed = (packed & 0xffffffu) | (static_cast<uint32_t>(std::to_integer<uint8_t>(buffer[i])) << 24);
      else buffer[i] = static_cast<std::byte>(packed >> 24);
    } else {
      uint32_t d;
      if (toImage) {
        std::memcpy(&d, buffer + size_t{i} * 4, 4);
        packed = (packed & 0xff000000u) | (d & 0xffffffu);
      } else {
        d = packed & 0xffffffu;
        std::memcpy(buffer + size_t{i} * 4, &d, 4);
      }
    }
    if (toImage) std::memcpy(image + size_t{i} * 4, &packed, 4);
  }
}

class Executor {
 public:
  explicit Executor(DeviceCore& core) : core_(core) {}

  void run(const CommandBufferObject& cb) {
    ExecutionState fresh;
    st_ = &fresh;
    for (const Command& c : cb.commands) std::visit([&](const auto& cmd) { exec(cmd); }, c);
    core_.renderer.flush();  // nothing queued outlives the command buffer's state
    st_ = nullptr;
  }

 private:
  std::unique_lock<std::shared_mutex> lock() { return std::unique_lock(core_.mutex); }

  void exec(const CmdBeginRendering& c) {
    ExecutionState& s = *st_;
    s.rendering = true;
    s.renderArea = c.renderArea;
    s.fb = {};
    s.fb.width = static_cast<uint32_t>(c.renderArea.offset.x) + c.renderArea.extent.width;
    s.fb.height = static_cast<uint32_t>(c.renderArea.offset.y) + c.renderArea.extent.height;
    s.fb.colorCount = c.colorCount;
    auto l = lock();
    auto target = [&](ImageView v, std::byte** data, size_t* pitch, VkFormat* format, uint32_t* texelBytes) {
      const ImageViewObject* view = core_.imageViews.get(v);
      ImageObject* im = core_.images.get(view->info.image);
      ++im->contentVersion;  // rendering writes it
      const uint32_t level = view->info.subresourceRange.baseMipLevel;
      *data = im->texels(level, view->info.subresourceRange.baseArrayLayer);
      *pitch = im->rowPitch(level);
      *format = im->info.format;
      *texelBytes = im->format->texelBytes;
    };
    for (uint32_t i = 0; i < c.colorCount; ++i) {
      if (!c.color[i].imageView) continue;
      ColorTarget& t = s.fb.color[i];
      target(c.color[i].imageView, &t.data, &t.rowPitch, &t.format, &t.texelBytes);
    }
    const ImageView dsView = c.depth.imageView ? c.depth.imageView : c.stencil.imageView;
    s.discardDepthStencil = false;
    if (dsView) {
      DepthStencilTarget& t = s.fb.depthStencil;
      target(dsView, &t.data, &t.rowPitch, &t.format, &t.texelBytes);
      t.depthAttached = static_cast<bool>(c.depth.imageView);
      t.stencilAttached = static_cast<bool>(c.stencil.imageView);
      // An aspect the pass does not attach keeps its contents, so it counts as stored.
      auto discarded = [](const RenderingAttachmentInfo& a) { return a.imageView && a.storeOp == VK_ATTACHMENT_STORE_OP_DONT_CARE; };
      const FormatInfo& info = formatInfo(t.format);
      s.discardDepthStencil = (!info.hasDepth || discarded(c.depth)) && (!info.hasStencil || discarded(c.stencil));
    }
    l.unlock();
    Renderer& r = core_.renderer;
    for (uint32_t i = 0; i < c.colorCount; ++i) {
      if (c.color[i].imageView && c.color[i].loadOp == VK_ATTACHMENT_LOAD_OP_CLEAR) {
        r.clearColor(s.fb, i, c.color[i].clearValue.color, c.renderArea);
      }
    }
    VkImageAspectFlags clearAspects = 0;
    VkClearDepthStencilValue clear{};
    if (c.depth.imageView && c.depth.loadOp == VK_ATTACHMENT_LOAD_OP_CLEAR) {
      clearAspects |= VK_IMAGE_ASPECT_DEPTH_BIT;
      clear.depth = c.depth.clearValue.depthStencil.depth;
    }
    if (c.stencil.imageView && c.stencil.loadOp == VK_ATTACHMENT_LOAD_OP_CLEAR) {
      clearAspects |= VK_IMAGE_ASPECT_STENCIL_BIT;
      clear.stencil = c.stencil.clearValue.depthStencil.stencil;
    }
    if (clearAspects != 0) r.clearDepthStencil(s.fb, clearAspects, clear, c.renderArea);
  }
  void exec(const CmdEndRendering&) {
    core_.renderer.flush(st_->discardDepthStencil);
    st_->discardDepthStencil = false;
    st_->rendering = false;
  }
  void exec(const CmdBindPipeline& c) {
    auto l = lock();
    st_->pipeline = core_.pipelines.get(c.pipeline);
  }
  void exec(const CmdBindVertexBuffer& c) {
    auto l = lock();
    const BufferObject* b = core_.buffers.get(c.buffer);
    st_->vertexBuffers.bindings[c.binding] = {b->storage.bytes.get() + c.offset, b->info.size - c.offset};
  }
  void exec(const CmdBindIndexBuffer& c) {
    auto l = lock();
    const BufferObject* b = core_.buffers.get(c.buffer);
    st_->indexBuffer = {b->storage.bytes.get() + c.offset, b->info.size - c.offset};
    st_->indexType = c.type;
  }
  void exec(const CmdBindDescriptorSet& c) {
    auto l = lock();
    st_->sets[c.set] = core_.descriptorSets.get(c.descriptorSet);
  }
  void exec(const CmdPushConstants& c) { std::memcpy(st_->push.data() + c.offset, c.data.data(), c.size); }
  void exec(const CmdSetViewport& c) { st_->dynamic.viewport = c.viewport; }
  void exec(const CmdSetScissor& c) { st_->dynamic.scissor = c.scissor; }
  void exec(const CmdSetDepthBias& c) {
    st_->dynamic.depthBiasConstantFactor = c.constantFactor;
    st_->dynamic.depthBiasClamp = c.clamp;
    st_->dynamic.depthBiasSlopeFactor = c.slopeFactor;
  }
  void exec(const CmdSetBlendConstants& c) { st_->dynamic.blendConstants = c.constants; }
  void exec(const CmdSetLineWidth& c) { st_->dynamic.lineWidth = c.width; }
  void exec(const CmdSetStencil& c) {
    for (int face = 0; face < 2; ++face) {
      if (!(c.faces & (face == 0 ? VK_STENCIL_FACE_FRONT_BIT : VK_STENCIL_FACE_BACK_BIT))) continue;
      uint32_t* slot = c.what == CmdSetStencil::What::Reference     ? &st_->dynamic.stencilReference[face]
                       : c.what == CmdSetStencil::What::CompareMask ? &st_->dynamic.stencilCompareMask[face]
                                                                    : &st_->dynamic.stencilWriteMask[face];
      *slot = c.value;
    }
  }

  void exec(const CmdDraw& c) {
    ExecutionState& s = *st_;
    const PipelineObject& p = *s.pipeline;
    const GraphicsState& g = p.state;
    DrawCall call;
    call.program = &p.program;
    call.state = &g;
    // Effective values: the pipeline's static ones, replaced by dynamic ones.
    DynamicValues d = g.staticValues;
    const uint32_t m = g.dynamicMask;
    if (m & kDynamicViewport) d.viewport = s.dynamic.viewport;
    if (m & kDynamicScissor) d.scissor = s.dynamic.scissor;
    if (m & kDynamicDepthBias) {
      d.depthBiasConstantFactor = s.dynamic.depthBiasConstantFactor;
      d.depthBiasClamp = s.dynamic.depthBiasClamp;
      d.depthBiasSlopeFactor = s.dynamic.depthBiasSlopeFactor;
    }
    if (m & kDynamicBlendConstants) d.blendConstants = s.dynamic.blendConstants;
    if (m & kDynamicLineWidth) d.lineWidth = s.dynamic.lineWidth;
    for (int f = 0; f < 2; ++f) {
      if (m & kDynamicStencilReference) d.stencilReference[f] = s.dynamic.stencilReference[f];
      if (m & kDynamicStencilCompareMask) d.stencilCompareMask[f] = s.dynamic.stencilCompareMask[f];
      if (m & kDynamicStencilWriteMask) d.stencilWriteMask[f] = s.dynamic.stencilWriteMask[f];
    }
    d.scissor = intersect(d.scissor, s.renderArea);  // nothing is drawn outside the render area
    call.dynamic = d;
    buildResources(p);
    call.resources = &s.resources;
    call.vertexBuffers = s.vertexBuffers;
    call.indexed = c.indexed;
    call.indexBuffer = s.indexBuffer;
    call.indexType = s.indexType;
    call.count = c.count;
    call.instanceCount = c.instanceCount;
    call.first = c.first;
    call.vertexOffset = c.vertexOffset;
    call.firstInstance = c.firstInstance;
    core_.renderer.draw(call, s.fb);
  }

  void buildResources(const PipelineObject& p) {
    ShaderResources& r = st_->resources;
    r.sets = {};
    r.pushConstantData = st_->push;
    auto l = lock();
    for (size_t si = 0; si < p.layoutInfo->setInfo.size(); ++si) {
      const DescriptorSetObject* set = st_->sets[si];
      if (set == nullptr) continue;
      for (uint32_t b = 0; b < kMaxBindingsPerSet; ++b) {
        const DescriptorSlot& slot = set->slots[b];
        DescriptorBinding& out = r.sets[si][b];
        if (slot.type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER) {
          const BufferObject* buf = core_.buffers.get(slot.buffer.buffer);
          if (buf == nullptr) continue;
          out.kind = DescriptorBinding::Kind::UniformBuffer;
          out.uniform = {buf->storage.bytes.get() + slot.buffer.offset, slot.buffer.range};
        } else if (slot.type == VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER) {
          ImageViewObject* v = core_.imageViews.get(slot.image.imageView);
          const SamplerObject* smp = core_.samplers.get(slot.image.sampler);
          if (v == nullptr || smp == nullptr) continue;
          refreshDecodedTexels(*v, smp->state);
          out.kind = DescriptorBinding::Kind::CombinedImageSampler;
          out.image = {&v->texture, &smp->state, planSampling(v->texture, smp->state)};
        }
      }
    }
  }

  // Keeps the view's decoded copy as current as its image (called under the
  // device lock), for a sampler that reads it (DecodedTexels::servesSampler).
  // Draws are queued only within a render pass, and nothing writes an image
  // between two draws of one pass, so no queued draw still reads the copy
  // that decoding replaces.
  void refreshDecodedTexels(ImageViewObject& v, const SamplerState& smp) {
    if (!DecodedTexels::servesSampler(smp) || !DecodedTexels::applies(v.texture)) return;
    const ImageObject* im = core_.images.get(v.info.image);
    if (im == nullptr || v.decodedVersion == im->contentVersion) return;
    v.decoded.decode(v.texture);
    v.decodedVersion = im->contentVersion;
  }

  void exec(const CmdImageBarrier&) {}  // layouts were tracked at submit; memory is always coherent here

  void exec(const CmdCopyBuffer& c) {
    auto l = lock();
    const BufferObject* src = core_.buffers.get(c.src);
    const BufferObject* dst = core_.buffers.get(c.dst);
    l.unlock();
    std::memmove(dst->storage.bytes.get() + c.region.dstOffset, src->storage.bytes.get() + c.region.srcOffset, c.region.size);
  }

  void exec(const CmdCopyBufferImage& c) {
    auto l = lock();
    const BufferObject* buf = core_.buffers.get(c.buffer);
    ImageObject* im = core_.images.get(c.image);
    if (c.toImage) ++im->contentVersion;
    l.unlock();
    const VkBufferImageCopy& r = c.region;
    const VkImageSubresourceLayers& sub = r.imageSubresource;
    const FormatInfo& f = *im->format;
    const size_t bufTexel = sub.aspectMask == VK_IMAGE_ASPECT_STENCIL_BIT ? 1 : f.texelBytes;
    const size_t rowLength = r.bufferRowLength == 0 ? r.imageExtent.width : r.bufferRowLength;
    const size_t imageHeight = r.bufferImageHeight == 0 ? r.imageExtent.height : r.bufferImageHeight;
    for (uint32_t layer = 0; layer < sub.layerCount; ++layer) {
      std::byte* base = im->texels(sub.mipLevel, sub.baseArrayLayer + layer);
      const size_t pitch = im->rowPitch(sub.mipLevel);
      for (uint32_t y = 0; y < r.imageExtent.height; ++y) {
        std::byte* imageRow = base + (static_cast<size_t>(r.imageOffset.y) + y) * pitch +
                              static_cast<size_t>(r.imageOffset.x) * f.texelBytes;
        std::byte* bufferRow = buf->storage.bytes.get() + r.bufferOffset + (layer * imageHeight + y) * rowLength * bufTexel;
        copyRow(f, sub.aspectMask, c.toImage, imageRow, bufferRow, r.imageExtent.width);
      }
    }
  }

  void exec(const CmdFillBuffer& c) {
    auto l = lock();
    const BufferObject* b = core_.buffers.get(c.dst);
    l.unlock();
    std::byte* p = b->storage.bytes.get() + c.offset;
    for (VkDeviceSize i = 0; i < c.size; i += 4) std::memcpy(p + i, &c.data, 4);
  }

  void exec(const CmdClearImage& c) {
    auto l = lock();
    ImageObject* im = core_.images.get(c.image);
    ++im->contentVersion;
    l.unlock();
    VkImageSubresourceRange r = c.range;
    if (r.levelCount == VK_REMAINING_MIP_LEVELS) r.levelCount = im->info.mipLevels - r.baseMipLevel;
    if (r.layerCount == VK_REMAINING_ARRAY_LAYERS) r.layerCount = im->info.arrayLayers - r.baseArrayLayer;
    for (uint32_t m = r.baseMipLevel; m < r.baseMipLevel + r.levelCount; ++m) {
      for (uint32_t a = r.baseArrayLayer; a < r.baseArrayLayer + r.layerCount; ++a) {
        Framebuffer fb;
        fb.width = im->width(m);
        fb.height = im->height(m);
        const VkRect2D rect{{0, 0}, {fb.width, fb.height}};
        if (c.depthStencil) {
          fb.depthStencil = {im->texels(m, a), im->rowPitch(m), im->info.format, im->format->texelBytes};
          const VkImageAspectFlags aspects = c.range.aspectMask == 0 ? VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT : c.range.aspectMask;
          core_.renderer.clearDepthStencil(fb, aspects, c.value.depthStencil, rect);
        } else {
          fb.colorCount = 1;
          fb.color[0] = {im->texels(m, a), im->rowPitch(m), im->info.format, im->format->texelBytes};
          core_.renderer.clearColor(fb, 0, c.value.color, rect);
        }
      }
    }
    core_.renderer.flush();  // the commands after this one see the cleared texels
  }

  DeviceCore& core_;
  ExecutionState* st_ = nullptr;
};

}  // namespace

void DeviceCore::execute(const Submission& s) {
  Executor ex(*this);
  for (CommandBufferHandle h : s.commandBuffers) {
    const CommandBufferObject* cb;
    {
      std::lock_guard lock(mutex);
      cb = commandBuffers.get(h);
    }
    if (cb != nullptr) ex.run(*cb);
  }
}

}  // namespace softvk::detail
