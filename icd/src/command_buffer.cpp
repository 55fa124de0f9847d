// Command pools, command buffers and recording (with record-time validation).
#include <cmath>
#include <cstring>

#include "device_core.hpp"
#include "softvk/device.hpp"
#include "softvk/pipeline/blend.hpp"

namespace softvk {

using detail::DeviceCore;

namespace {

// Holds the device lock shared for one recording call (command buffers are
// recorded in parallel; each is synchronized by the application) and checks
// the common rules.
class Recorder {
 public:
  Recorder(DeviceCore* core, CommandBufferHandle h, std::string_view fn) : core_(core), fn_(fn) {
    if (core_ == nullptr) {
      result_ = Result::ErrorValidation;
      return;
    }
    lock_ = std::shared_lock(core_->mutex);
    if (core_->deviceLost) {
      result_ = core_->lost(fn);
      return;
    }
    cb_ = core_->commandBuffers.get(h);
    if (cb_ == nullptr) {
      result_ = core_->fail(ValidationId::InvalidHandle, fn, "commandBuffer");
    } else if (cb_->state != CommandBufferState::Recording) {
      result_ = core_->fail(ValidationId::CommandBufferNotRecording, fn, "state " + detail::describe(cb_->state));
    }
  }
  bool ok() const { return result_ == Result::Success; }
  Result result() const { return result_; }
  detail::CommandBufferObject& cb() { return *cb_; }
  DeviceCore& core() { return *core_; }

  // Reports a recording error; the first one makes end() fail.
  Result fail(ValidationId id, const std::string& details) {
    const Result r = core_->fail(id, fn_, details);
    if (cb_ != nullptr && cb_->firstError.id == ValidationId::None) cb_->firstError = {id, r, lastMessage(id, details)};
    return r;
  }
  Result record(detail::Command c) {
    cb_->commands.push_back(std::move(c));
    return Result::Success;
  }
  Result outsideRendering() {
    return cb_->record.rendering ? fail(ValidationId::RenderingCommandInside, "") : Result::Success;
  }

 private:
  std::string lastMessage(ValidationId id, const std::string& details) const {
    std::string m = std::string(fn_) + ": " + std::string(validationIdRule(id));
    if (!details.empty()) m += " (" + details + ")";
    return m;
  }
  DeviceCore* core_;
  std::string_view fn_;
  std::shared_lock<std::shared_mutex> lock_;
  detail::CommandBufferObject* cb_ = nullptr;
  Result result_ = Result::Success;
};

bool colorAttachmentLayout(VkImageLayout l) {
  return l == VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL || l == VK_IMAGE_LAYOUT_GENERAL || l == VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL;
}
bool depthAttachmentLayout(VkImageLayout l) {
  return l == VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL || l == VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL ||
         l == VK_IMAGE_LAYOUT_STENCIL_ATTACHMENT_OPTIMAL || l == VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL ||
         l == VK_IMAGE_LAYOUT_GENERAL;
}
// An attachment's imageLayout left UNDEFINED (the default): its kind's own.
RenderingAttachmentInfo withLayout(RenderingAttachmentInfo a, bool color) {
  if (a.imageView && a.imageLayout == VK_IMAGE_LAYOUT_UNDEFINED) {
    a.imageLayout = color ? VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL : VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  }
  return a;
}
bool validLoadStore(const RenderingAttachmentInfo& a) {
  return a.loadOp >= VK_ATTACHMENT_LOAD_OP_LOAD && a.loadOp <= VK_ATTACHMENT_LOAD_OP_DONT_CARE &&
         (a.storeOp == VK_ATTACHMENT_STORE_OP_STORE || a.storeOp == VK_ATTACHMENT_STORE_OP_DONT_CARE ||
          a.storeOp == VK_ATTACHMENT_STORE_OP_NONE);
}
bool knownLayout(VkImageLayout l) {
  switch (l) {
    case VK_IMAGE_LAYOUT_UNDEFINED:
    case VK_IMAGE_LAYOUT_GENERAL:
    case VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL:
    case VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_STENCIL_ATTACHMENT_OPTIMAL:
    case VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL:
    case VK_IMAGE_LAYOUT_ATTACHMENT_OPTIMAL: return true;
    default: return false;
  }
}

bool sameSetLayout(const detail::DescriptorSetLayoutObject& a, const detail::DescriptorSetLayoutObject& b) {
  return a.present == b.present && a.type == b.type;
}

// Bytes per texel of `aspect` in a buffer (Vulkan's copy formats).
uint32_t copyTexelBytes(const FormatInfo& f, VkImageAspectFlags aspect) {
  if (aspect == VK_IMAGE_ASPECT_STENCIL_BIT) return 1;
  return f.texelBytes;
}

}  // namespace

// -------------------------------------------------------- pools and buffers --

Result Device::createCommandPool(const CommandPoolCreateInfo&, CommandPool* pool) {
  if (pool == nullptr) return core_->fail(ValidationId::NullPointer, "createCommandPool", "pool");
  std::lock_guard lock(core_->mutex);
  *pool = core_->commandPools.add(std::make_unique<detail::CommandPoolObject>());
  return Result::Success;
}

Result Device::destroyCommandPool(CommandPool pool) {
  if (!pool) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  detail::CommandPoolObject* p = core_->commandPools.get(pool);
  if (p == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyCommandPool", "pool");
  for (CommandBufferHandle h : p->buffers) {
    const detail::CommandBufferObject* cb = core_->commandBuffers.get(h);
    if (cb != nullptr && cb->state == CommandBufferState::Pending) {
      return core_->fail(ValidationId::ObjectInUse, "destroyCommandPool", "one of its command buffers is pending");
    }
  }
  for (CommandBufferHandle h : p->buffers) core_->commandBuffers.remove(h);
  core_->commandPools.remove(pool);
  return Result::Success;
}

Result Device::allocateCommandBuffers(const CommandBufferAllocateInfo& info, CommandBuffer* commandBuffers) {
  constexpr std::string_view fn = "allocateCommandBuffers";
  if (commandBuffers == nullptr && info.commandBufferCount != 0) return core_->fail(ValidationId::NullPointer, fn, "commandBuffers");
  std::lock_guard lock(core_->mutex);
  detail::CommandPoolObject* p = core_->commandPools.get(info.commandPool);
  if (p == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, "commandPool");
  for (uint32_t i = 0; i < info.commandBufferCount; ++i) {
    auto obj = std::make_unique<detail::CommandBufferObject>();
    obj->pool = info.commandPool;
    const CommandBufferHandle h = core_->commandBuffers.add(std::move(obj));
    p->buffers.push_back(h);
    commandBuffers[i] = CommandBuffer(core_, h);
  }
  return Result::Success;
}

Result Device::freeCommandBuffers(CommandPool pool, ArrayProxy<const CommandBuffer> commandBuffers) {
  constexpr std::string_view fn = "freeCommandBuffers";
  std::lock_guard lock(core_->mutex);
  detail::CommandPoolObject* p = core_->commandPools.get(pool);
  if (p == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, "commandPool");
  for (size_t i = 0; i < commandBuffers.size(); ++i) {
    const CommandBuffer& c = commandBuffers[i];
    if (!c) continue;
    const std::string which = "commandBuffers[" + std::to_string(i) + "]";
    const detail::CommandBufferObject* cb = c.core_ == core_ ? core_->commandBuffers.get(c.handle()) : nullptr;
    if (cb == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, which);
    if (cb->pool != pool) return core_->fail(ValidationId::InvalidHandle, fn, which + ": allocated from another pool");
    if (cb->state == CommandBufferState::Pending) return core_->fail(ValidationId::ObjectInUse, fn, which + " is pending");
  }
  for (const CommandBuffer& c : commandBuffers) {
    if (!c || core_->commandBuffers.get(c.handle()) == nullptr) continue;  // listed twice
    std::erase(p->buffers, c.handle());
    core_->commandBuffers.remove(c.handle());
  }
  return Result::Success;
}

CommandBufferState CommandBuffer::state() const {
  if (!core_) return CommandBufferState::Invalid;
  std::shared_lock lock(core_->mutex);
  const detail::CommandBufferObject* cb = core_->commandBuffers.get(handle_);
  return cb == nullptr || core_->deviceLost ? CommandBufferState::Invalid : cb->state;
}

// ------------------------------------------------------------- lifecycle --

Result CommandBuffer::begin(bool oneTimeSubmit) {
  if (!core_) return Result::ErrorValidation;
  std::shared_lock lock(core_->mutex);
  if (core_->deviceLost) return core_->lost("begin");
  detail::CommandBufferObject* cb = core_->commandBuffers.get(handle_);
  if (cb == nullptr) return core_->fail(ValidationId::InvalidHandle, "begin", "commandBuffer");
  if (cb->state == CommandBufferState::Recording || cb->state == CommandBufferState::Pending) {
    return core_->fail(ValidationId::CommandBufferNotInitial, "begin",
                       cb->state == CommandBufferState::Pending ? "it is pending" : "it is already recording");
  }
  cb->commands.clear();  // begin implicitly resets an executable or invalid buffer
  cb->record = {};
  cb->firstError = {};
  cb->oneTimeSubmit = oneTimeSubmit;
  cb->state = CommandBufferState::Recording;
  return Result::Success;
}

Result CommandBuffer::end() {
  Recorder r(core_.get(), handle_, "end");
  if (!r.ok()) return r.result();
  detail::CommandBufferObject& cb = r.cb();
  if (cb.firstError.id != ValidationId::None) {
    cb.state = CommandBufferState::Invalid;
    return r.core().fail(ValidationId::CommandBufferRecordingFailed, "end", "first error: " + cb.firstError.message);
  }
  if (cb.record.rendering) return r.fail(ValidationId::RenderingActive, "endRendering was not recorded");
  cb.state = CommandBufferState::Executable;
  return Result::Success;
}

Result CommandBuffer::reset() {
  if (!core_) return Result::ErrorValidation;
  std::shared_lock lock(core_->mutex);
  if (core_->deviceLost) return core_->lost("reset");
  detail::CommandBufferObject* cb = core_->commandBuffers.get(handle_);
  if (cb == nullptr) return core_->fail(ValidationId::InvalidHandle, "reset", "commandBuffer");
  if (cb->state == CommandBufferState::Pending) return core_->fail(ValidationId::CommandBufferPending, "reset", "");
  cb->commands.clear();
  cb->record = {};
  cb->firstError = {};
  cb->state = CommandBufferState::Initial;
  return Result::Success;
}

// ------------------------------------------------------------- rendering --

Result CommandBuffer::beginRendering(const RenderingInfo& info) {
  Recorder r(core_.get(), handle_, "beginRendering");
  if (!r.ok()) return r.result();
  DeviceCore& core = r.core();
  detail::RecordState& rs = r.cb().record;
  if (rs.rendering) return r.fail(ValidationId::RenderingActive, "");
  if (info.colorAttachments.size() > kMaxColorAttachments) return r.fail(ValidationId::RenderingAttachmentInvalid, "more than 8 colour attachments");
  const VkRect2D& area = info.renderArea;
  if (area.extent.width == 0 || area.extent.height == 0 || area.offset.x < 0 || area.offset.y < 0) {
    return r.fail(ValidationId::RenderingAttachmentInvalid, "the render area is empty or has a negative offset");
  }
  detail::CmdBeginRendering cmd;
  cmd.renderArea = area;
  detail::RecordState next = rs;
  next.colorCount = static_cast<uint32_t>(info.colorAttachments.size());
  next.colorFormats.fill(VK_FORMAT_UNDEFINED);
  // Checks one attachment view; returns its format or UNDEFINED after failing.
  auto checkView = [&](const RenderingAttachmentInfo& a, const std::string& what, bool color, VkFormat* format) -> Result {
    *format = VK_FORMAT_UNDEFINED;
    if (!a.imageView) return Result::Success;
    const detail::ImageViewObject* v = core.imageViews.get(a.imageView);
    if (v == nullptr) return r.fail(ValidationId::InvalidHandle, what + ": imageView");
    const detail::ImageObject* im = core.images.get(v->info.image);
    if (im == nullptr) return r.fail(ValidationId::InvalidHandle, what + ": the view's image");
    const VkImageUsageFlags need = color ? VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT : VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;
    if (!(im->info.usage & need)) return r.fail(ValidationId::ImageUsageMissing, what + ": attachment usage");
    const VkImageSubresourceRange& sr = v->info.subresourceRange;
    const uint32_t w = im->width(sr.baseMipLevel), h = im->height(sr.baseMipLevel);
    if (sr.levelCount != 1 || sr.layerCount != 1 ||
        uint64_t(area.offset.x) + area.extent.width > w || uint64_t(area.offset.y) + area.extent.height > h) {
      return r.fail(ValidationId::RenderingAttachmentInvalid,
                    what + ": one level and layer, and a render area inside its " + std::to_string(w) + "x" + std::to_string(h));
    }
    if (!(color ? colorAttachmentLayout(a.imageLayout) : depthAttachmentLayout(a.imageLayout))) {
      return r.fail(ValidationId::ImageLayoutInvalid, what + ": imageLayout " + detail::describe(a.imageLayout));
    }
    if (!validLoadStore(a)) return r.fail(ValidationId::RenderingAttachmentInvalid, what + ": loadOp/storeOp");
    *format = v->info.format;
    return Result::Success;
  };
  for (size_t i = 0; i < info.colorAttachments.size(); ++i) {
    const RenderingAttachmentInfo a = withLayout(info.colorAttachments[i], true);
    VkFormat f;
    if (Result res = checkView(a, "colorAttachments[" + std::to_string(i) + "]", true, &f); res != Result::Success) return res;
    next.colorFormats[i] = f;
    cmd.color[i] = a;
  }
  cmd.colorCount = next.colorCount;
  VkFormat df, sf;
  const RenderingAttachmentInfo depth = withLayout(info.depthAttachment, false), stencil = withLayout(info.stencilAttachment, false);
  if (Result res = checkView(depth, "depthAttachment", false, &df); res != Result::Success) return res;
  if (Result res = checkView(stencil, "stencilAttachment", false, &sf); res != Result::Success) return res;
  if (df != VK_FORMAT_UNDEFINED && !formatInfo(df).hasDepth) return r.fail(ValidationId::RenderingAttachmentInvalid, "depthAttachment has no depth aspect");
  if (sf != VK_FORMAT_UNDEFINED && !formatInfo(sf).hasStencil) return r.fail(ValidationId::RenderingAttachmentInvalid, "stencilAttachment has no stencil aspect");
  if (info.depthAttachment.imageView && info.stencilAttachment.imageView &&
      !(info.depthAttachment.imageView == info.stencilAttachment.imageView)) {
    return r.fail(ValidationId::RenderingAttachmentInvalid, "depth and stencil attachments must be the same view");
  }
  next.depthFormat = df;
  next.stencilFormat = sf;
  next.rendering = true;
  cmd.depth = depth;
  cmd.stencil = stencil;
  rs = next;
  return r.record(cmd);
}

Result CommandBuffer::endRendering() {
  Recorder r(core_.get(), handle_, "endRendering");
  if (!r.ok()) return r.result();
  if (!r.cb().record.rendering) return r.fail(ValidationId::RenderingNotActive, "");
  r.cb().record.rendering = false;
  return r.record(detail::CmdEndRendering{});
}

// --------------------------------------------------------------- binding --

Result CommandBuffer::bindPipeline(Pipeline pipeline) {
  Recorder r(core_.get(), handle_, "bindPipeline");
  if (!r.ok()) return r.result();
  if (r.core().pipelines.get(pipeline) == nullptr) return r.fail(ValidationId::InvalidHandle, "pipeline");
  r.cb().record.pipeline = pipeline;
  return r.record(detail::CmdBindPipeline{pipeline});
}

Result CommandBuffer::bindVertexBuffers(uint32_t firstBinding, std::span<const Buffer> buffers,
                                        std::span<const VkDeviceSize> offsets) {
  Recorder r(core_.get(), handle_, "bindVertexBuffers");
  if (!r.ok()) return r.result();
  if (buffers.size() != offsets.size() || firstBinding >= kMaxVertexBindings || buffers.size() > kMaxVertexBindings - firstBinding) {
    return r.fail(ValidationId::DeviceLimitExceeded, "firstBinding + count must be <= maxVertexInputBindings, one offset per buffer");
  }
  for (size_t i = 0; i < buffers.size(); ++i) {
    const detail::BufferObject* b = r.core().buffers.get(buffers[i]);
    const std::string what = "buffers[" + std::to_string(i) + "]";
    if (b == nullptr) return r.fail(ValidationId::InvalidHandle, what);
    if (!(b->info.usage & VK_BUFFER_USAGE_VERTEX_BUFFER_BIT)) return r.fail(ValidationId::BufferUsageMissing, what + ": VERTEX_BUFFER usage");
    if (offsets[i] >= b->info.size) return r.fail(ValidationId::BufferRangeOutOfBounds, what + ": offset " + std::to_string(offsets[i]));
  }
  for (size_t i = 0; i < buffers.size(); ++i) {
    const uint32_t binding = firstBinding + static_cast<uint32_t>(i);
    r.cb().record.vertexBuffersBound |= 1u << binding;
    (void)r.record(detail::CmdBindVertexBuffer{binding, buffers[i], offsets[i]});
  }
  return Result::Success;
}

Result CommandBuffer::bindIndexBuffer(Buffer buffer, VkDeviceSize offset, VkIndexType indexType) {
  Recorder r(core_.get(), handle_, "bindIndexBuffer");
  if (!r.ok()) return r.result();
  const detail::BufferObject* b = r.core().buffers.get(buffer);
  if (b == nullptr) return r.fail(ValidationId::InvalidHandle, "buffer");
  if (!(b->info.usage & VK_BUFFER_USAGE_INDEX_BUFFER_BIT)) return r.fail(ValidationId::BufferUsageMissing, "INDEX_BUFFER usage");
  if (indexType != VK_INDEX_TYPE_UINT16 && indexType != VK_INDEX_TYPE_UINT32) return r.fail(ValidationId::IndexTypeInvalid, detail::describe(indexType));
  const VkDeviceSize size = indexType == VK_INDEX_TYPE_UINT16 ? 2 : 4;
  if (offset >= b->info.size || offset % size != 0) {
    return r.fail(ValidationId::BufferRangeOutOfBounds, "offset " + std::to_string(offset) + " must be inside and a multiple of the index size");
  }
  r.cb().record.indexBufferBound = true;
  return r.record(detail::CmdBindIndexBuffer{buffer, offset, indexType});
}

Result CommandBuffer::bindDescriptorSets(PipelineLayout layout, uint32_t firstSet, std::span<const DescriptorSet> sets) {
  Recorder r(core_.get(), handle_, "bindDescriptorSets");
  if (!r.ok()) return r.result();
  const auto* lp = r.core().pipelineLayouts.get(layout);
  if (lp == nullptr) return r.fail(ValidationId::InvalidHandle, "layout");
  const detail::PipelineLayoutObject& l = **lp;
  if (firstSet > l.setLayouts.size() || sets.size() > l.setLayouts.size() - firstSet) {
    return r.fail(ValidationId::DescriptorSetIndexOutOfRange,
                  "firstSet " + std::to_string(firstSet) + " + " + std::to_string(sets.size()) + " > " + std::to_string(l.setLayouts.size()));
  }
  for (size_t i = 0; i < sets.size(); ++i) {
    const std::string what = "sets[" + std::to_string(i) + "]";
    const detail::DescriptorSetObject* s = r.core().descriptorSets.get(sets[i]);
    if (s == nullptr) return r.fail(ValidationId::InvalidHandle, what);
    if (!sameSetLayout(*s->layoutInfo, *l.setInfo[firstSet + i])) return r.fail(ValidationId::DescriptorSetNotBound, what + ": incompatible layout");
    for (uint32_t b = 0; b < kMaxBindingsPerSet; ++b) {
      if (s->layoutInfo->present[b] && s->slots[b].type == VK_DESCRIPTOR_TYPE_MAX_ENUM) {
        return r.fail(ValidationId::DescriptorNotWritten, what + ", binding " + std::to_string(b));
      }
    }
  }
  for (size_t i = 0; i < sets.size(); ++i) {
    const uint32_t index = firstSet + static_cast<uint32_t>(i);
    r.cb().record.sets[index] = sets[i];
    (void)r.record(detail::CmdBindDescriptorSet{index, sets[i]});
  }
  return Result::Success;
}

Result CommandBuffer::pushConstants(PipelineLayout layout, uint32_t offset, std::span<const std::byte> data) {
  Recorder r(core_.get(), handle_, "pushConstants");
  if (!r.ok()) return r.result();
  const auto* lp = r.core().pipelineLayouts.get(layout);
  if (lp == nullptr) return r.fail(ValidationId::InvalidHandle, "layout");
  const uint64_t size = data.size();
  if (offset % 4 != 0 || size % 4 != 0 || size == 0 || offset + size > (*lp)->pushConstantSize) {
    return r.fail(ValidationId::PushConstantRangeInvalid, "offset " + std::to_string(offset) + " size " + std::to_string(size) +
                                                              " in a range of " + std::to_string((*lp)->pushConstantSize));
  }
  detail::CmdPushConstants cmd;
  cmd.offset = offset;
  cmd.size = static_cast<uint32_t>(size);
  std::memcpy(cmd.data.data(), data.data(), size);
  return r.record(cmd);
}

// --------------------------------------------------------- dynamic state --

Result CommandBuffer::setViewport(const VkViewport& vp) {
  Recorder r(core_.get(), handle_, "setViewport");
  if (!r.ok()) return r.result();
  const DeviceLimits& lim = r.core().properties.limits;
  const float lo = lim.viewportBoundsRange[0], hi = lim.viewportBoundsRange[1];
  const bool ok = vp.width > 0.0f && vp.width <= static_cast<float>(lim.maxViewportDimensions[0]) &&
                  std::fabs(vp.height) > 0.0f && std::fabs(vp.height) <= static_cast<float>(lim.maxViewportDimensions[1]) &&
                  vp.x >= lo && vp.x + vp.width <= hi && vp.y >= lo && vp.y <= hi && vp.y + vp.height >= lo &&
                  vp.y + vp.height <= hi && vp.minDepth >= 0.0f && vp.minDepth <= 1.0f && vp.maxDepth >= 0.0f &&
                  vp.maxDepth <= 1.0f;
  if (!ok) {
    return r.fail(ValidationId::ViewportInvalid, "x " + std::to_string(vp.x) + " y " + std::to_string(vp.y) + " w " +
                                                     std::to_string(vp.width) + " h " + std::to_string(vp.height) +
                                                     " depth " + std::to_string(vp.minDepth) + ".." + std::to_string(vp.maxDepth));
  }
  r.cb().record.dynamicSet |= kDynamicViewport;
  return r.record(detail::CmdSetViewport{vp});
}

Result CommandBuffer::setScissor(const VkRect2D& sc) {
  Recorder r(core_.get(), handle_, "setScissor");
  if (!r.ok()) return r.result();
  if (sc.offset.x < 0 || sc.offset.y < 0 || int64_t{sc.offset.x} + sc.extent.width > INT32_MAX ||
      int64_t{sc.offset.y} + sc.extent.height > INT32_MAX) {
    return r.fail(ValidationId::ScissorInvalid, "offset " + std::to_string(sc.offset.x) + "," + std::to_string(sc.offset.y));
  }
  r.cb().record.dynamicSet |= kDynamicScissor;
  return r.record(detail::CmdSetScissor{sc});
}

Result CommandBuffer::setDepthBias(float constantFactor, float clamp, float slopeFactor) {
  Recorder r(core_.get(), handle_, "setDepthBias");
  if (!r.ok()) return r.result();
  if (!std::isfinite(constantFactor) || !std::isfinite(slopeFactor) || std::isinf(clamp)) {
    return r.fail(ValidationId::PipelineRasterizationInvalid, "depth bias factors must be finite");
  }
  r.cb().record.dynamicSet |= kDynamicDepthBias;
  return r.record(detail::CmdSetDepthBias{constantFactor, clamp, slopeFactor});
}

Result CommandBuffer::setBlendConstants(const std::array<float, 4>& constants) {
  Recorder r(core_.get(), handle_, "setBlendConstants");
  if (!r.ok()) return r.result();
  r.cb().record.dynamicSet |= kDynamicBlendConstants;
  return r.record(detail::CmdSetBlendConstants{constants});
}

Result CommandBuffer::setLineWidth(float width) {
  Recorder r(core_.get(), handle_, "setLineWidth");
  if (!r.ok()) return r.result();
  const DeviceLimits& lim = r.core().properties.limits;
  if (!(width >= lim.lineWidthRange[0] && width <= lim.lineWidthRange[1])) {
    return r.fail(ValidationId::DeviceLimitExceeded, "lineWidth " + std::to_string(width) + " outside lineWidthRange");
  }
  r.cb().record.dynamicSet |= kDynamicLineWidth;
  return r.record(detail::CmdSetLineWidth{width});
}

namespace {
Result recordStencil(const std::shared_ptr<DeviceCore>& core, CommandBufferHandle h, std::string_view fn,
                     detail::CmdSetStencil::What what, uint32_t bit, VkStencilFaceFlags faces, uint32_t value) {
  Recorder r(core.get(), h, fn);
  if (!r.ok()) return r.result();
  if (faces == 0 || (faces & ~VkStencilFaceFlags{VK_STENCIL_FACE_FRONT_AND_BACK}) != 0) {
    return r.fail(ValidationId::PipelineDepthStencilInvalid, "faceMask " + std::to_string(faces));
  }
  r.cb().record.dynamicSet |= bit;
  return r.record(detail::CmdSetStencil{what, faces, value});
}
}  // namespace

Result CommandBuffer::setStencilReference(VkStencilFaceFlags faces, uint32_t reference) {
  return recordStencil(core_, handle_, "setStencilReference", detail::CmdSetStencil::What::Reference,
                       kDynamicStencilReference, faces, reference);
}
Result CommandBuffer::setStencilCompareMask(VkStencilFaceFlags faces, uint32_t mask) {
  return recordStencil(core_, handle_, "setStencilCompareMask", detail::CmdSetStencil::What::CompareMask,
                       kDynamicStencilCompareMask, faces, mask);
}
Result CommandBuffer::setStencilWriteMask(VkStencilFaceFlags faces, uint32_t mask) {
  return recordStencil(core_, handle_, "setStencilWriteMask", detail::CmdSetStencil::What::WriteMask,
                       kDynamicStencilWriteMask, faces, mask);
}

// ----------------------------------------------------------------- draws --

namespace {

Result validateDraw(Recorder& r, bool indexed, uint32_t count, uint32_t instanceCount) {
  const detail::RecordState& rs = r.cb().record;
  DeviceCore& core = r.core();
  if (!rs.rendering) return r.fail(ValidationId::RenderingNotActive, "");
  const detail::PipelineObject* p = core.pipelines.get(rs.pipeline);
  if (p == nullptr) return r.fail(ValidationId::NoPipelineBound, rs.pipeline ? "the bound pipeline was destroyed" : "");
  const DeviceLimits& lim = core.properties.limits;
  if (count > lim.maxDrawCount || instanceCount > lim.maxInstanceCount ||
      uint64_t{count} * instanceCount > lim.maxDrawInvocations) {
    return r.fail(ValidationId::DrawCountTooLarge,
                  "count " + std::to_string(count) + ", instances " + std::to_string(instanceCount) + "; limits: maxDrawCount " +
                      std::to_string(lim.maxDrawCount) + ", maxInstanceCount " + std::to_string(lim.maxInstanceCount) +
                      ", maxDrawInvocations " + std::to_string(lim.maxDrawInvocations));
  }
  // Attachment formats must match the pipeline's rendering formats.
  const PipelineRenderingInfo& pr = p->rendering;
  bool match = pr.colorAttachmentFormats.size() == rs.colorCount && pr.depthAttachmentFormat == rs.depthFormat &&
               pr.stencilAttachmentFormat == rs.stencilFormat;
  for (uint32_t i = 0; match && i < rs.colorCount; ++i) {
    match = rs.colorFormats[i] == VK_FORMAT_UNDEFINED || pr.colorAttachmentFormats[i] == rs.colorFormats[i];
  }
  if (!match) {
    std::string d = "pipeline: " + std::to_string(pr.colorAttachmentFormats.size()) + " colour";
    for (VkFormat f : pr.colorAttachmentFormats) d += " " + std::string(formatName(f));
    d += ", depth " + std::string(formatName(pr.depthAttachmentFormat)) + "; rendering: " + std::to_string(rs.colorCount) + " colour";
    for (uint32_t i = 0; i < rs.colorCount; ++i) d += " " + std::string(formatName(rs.colorFormats[i]));
    d += ", depth " + std::string(formatName(rs.depthFormat));
    return r.fail(ValidationId::PipelineFormatMismatch, d);
  }
  // Dynamic state the pipeline reads must have been set.
  const GraphicsState& st = p->state;
  uint32_t needed = st.dynamicMask & (kDynamicViewport | kDynamicScissor);
  if (st.rasterization.depthBiasEnable) needed |= st.dynamicMask & kDynamicDepthBias;
  if (st.depthStencil.stencilTestEnable) {
    needed |= st.dynamicMask & (kDynamicStencilReference | kDynamicStencilCompareMask | kDynamicStencilWriteMask);
  }
  needed |= st.dynamicMask & kDynamicLineWidth & ((st.inputAssembly.topology <= VK_PRIMITIVE_TOPOLOGY_LINE_STRIP ||
                                                   st.rasterization.polygonMode == VK_POLYGON_MODE_LINE) ? ~0u : 0u);
  for (uint32_t i = 0; i < st.colorBlend.attachmentCount; ++i) {
    const auto& a = st.colorBlend.attachments[i];
    if (a.blendEnable && (usesBlendConstants(a.srcColorBlendFactor) || usesBlendConstants(a.dstColorBlendFactor) ||
                          usesBlendConstants(a.srcAlphaBlendFactor) || usesBlendConstants(a.dstAlphaBlendFactor))) {
      needed |= st.dynamicMask & kDynamicBlendConstants;
    }
  }
  if (const uint32_t missing = needed & ~rs.dynamicSet; missing != 0) {
    return r.fail(ValidationId::DynamicStateNotSet, "missing dynamic state mask " + std::to_string(missing));
  }
  for (uint32_t i = 0; i < st.vertexInput.bindingCount; ++i) {
    const uint32_t b = st.vertexInput.bindings[i].binding;
    if (!(rs.vertexBuffersBound & (1u << b))) return r.fail(ValidationId::VertexBufferNotBound, "binding " + std::to_string(b));
  }
  if (indexed && !rs.indexBufferBound) return r.fail(ValidationId::IndexBufferNotBound, "");
  const detail::PipelineLayoutObject& layout = *p->layoutInfo;
  for (size_t s = 0; s < layout.setInfo.size(); ++s) {
    const detail::DescriptorSetObject* set = core.descriptorSets.get(rs.sets[s]);
    if (set == nullptr || !sameSetLayout(*set->layoutInfo, *layout.setInfo[s])) {
      return r.fail(ValidationId::DescriptorSetNotBound, "set " + std::to_string(s));
    }
  }
  return Result::Success;
}

}  // namespace

Result CommandBuffer::draw(uint32_t vertexCount, uint32_t instanceCount, uint32_t firstVertex, uint32_t firstInstance) {
  Recorder r(core_.get(), handle_, "draw");
  if (!r.ok()) return r.result();
  if (Result res = validateDraw(r, false, vertexCount, instanceCount); res != Result::Success) return res;
  return r.record(detail::CmdDraw{false, vertexCount, instanceCount, firstVertex, firstInstance, 0});
}

Result CommandBuffer::drawIndexed(uint32_t indexCount, uint32_t instanceCount, uint32_t firstIndex, int32_t vertexOffset,
                                  uint32_t firstInstance) {
  Recorder r(core_.get(), handle_, "drawIndexed");
  if (!r.ok()) return r.result();
  if (Result res = validateDraw(r, true, indexCount, instanceCount); res != Result::Success) return res;
  return r.record(detail::CmdDraw{true, indexCount, instanceCount, firstIndex, firstInstance, vertexOffset});
}

// ------------------------------------------------------ transfer/barriers --

namespace {

Result checkRange(Recorder& r, const detail::ImageObject& im, const VkImageSubresourceRange& range, const std::string& what) {
  const uint32_t levels = range.levelCount == VK_REMAINING_MIP_LEVELS ? im.info.mipLevels - std::min(range.baseMipLevel, im.info.mipLevels) : range.levelCount;
  const uint32_t layers = range.layerCount == VK_REMAINING_ARRAY_LAYERS ? im.info.arrayLayers - std::min(range.baseArrayLayer, im.info.arrayLayers) : range.layerCount;
  if (levels == 0 || layers == 0 || range.baseMipLevel >= im.info.mipLevels || levels > im.info.mipLevels - range.baseMipLevel ||
      range.baseArrayLayer >= im.info.arrayLayers || layers > im.info.arrayLayers - range.baseArrayLayer) {
    return r.fail(ValidationId::SubresourceRangeInvalid, what);
  }
  return Result::Success;
}

Result checkBufferImageRegion(Recorder& r, const detail::BufferObject& b, const detail::ImageObject& im,
                              const VkBufferImageCopy& c, const std::string& what) {
  const VkImageSubresourceLayers& sub = c.imageSubresource;
  const FormatInfo& f = *im.format;
  const VkImageAspectFlags aspect = sub.aspectMask;
  const bool aspectOk = f.klass == FormatClass::Color ? aspect == VK_IMAGE_ASPECT_COLOR_BIT
                                                      : (aspect == VK_IMAGE_ASPECT_DEPTH_BIT && f.hasDepth) ||
                                                            (aspect == VK_IMAGE_ASPECT_STENCIL_BIT && f.hasStencil);
  if (!aspectOk) return r.fail(ValidationId::CopyAspectInvalid, what + ": aspectMask " + detail::describeAspects(aspect));
  if (sub.mipLevel >= im.info.mipLevels || sub.layerCount == 0 || sub.baseArrayLayer >= im.info.arrayLayers ||
      sub.layerCount > im.info.arrayLayers - sub.baseArrayLayer) {
    return r.fail(ValidationId::SubresourceRangeInvalid, what + ": imageSubresource");
  }
  const uint32_t w = im.width(sub.mipLevel), h = im.height(sub.mipLevel);
  const VkOffset3D& o = c.imageOffset;
  const VkExtent3D& e = c.imageExtent;
  if (o.x < 0 || o.y < 0 || o.z != 0 || e.depth != 1 || e.width == 0 || e.height == 0 ||
      uint64_t(o.x) + e.width > w || uint64_t(o.y) + e.height > h) {
    return r.fail(ValidationId::CopyRegionInvalid, what + ": image region outside the " + std::to_string(w) + "x" +
                                                       std::to_string(h) + " level");
  }
  const uint64_t rowLength = c.bufferRowLength == 0 ? e.width : c.bufferRowLength;
  const uint64_t imageHeight = c.bufferImageHeight == 0 ? e.height : c.bufferImageHeight;
  if (rowLength < e.width || imageHeight < e.height) return r.fail(ValidationId::CopyRegionInvalid, what + ": bufferRowLength/ImageHeight");
  const uint64_t texel = copyTexelBytes(f, aspect);
  const uint64_t last = c.bufferOffset + ((uint64_t(sub.layerCount) - 1) * imageHeight * rowLength +
                                          (uint64_t(e.height) - 1) * rowLength + e.width) * texel;
  if (c.bufferOffset % texel != 0 || last > b.info.size) {
    return r.fail(ValidationId::CopyRegionInvalid, what + ": needs " + std::to_string(last) + " bytes of a " +
                                                       std::to_string(b.info.size) + "-byte buffer");
  }
  return Result::Success;
}

Result recordBufferImageCopy(const std::shared_ptr<DeviceCore>& core, CommandBufferHandle h, bool toImage, Buffer buffer,
                             Image image, VkImageLayout layout, std::span<const VkBufferImageCopy> regions) {
  const std::string_view fn = toImage ? "copyBufferToImage" : "copyImageToBuffer";
  Recorder r(core.get(), h, fn);
  if (!r.ok()) return r.result();
  if (Result res = r.outsideRendering(); res != Result::Success) return res;
  const detail::BufferObject* b = r.core().buffers.get(buffer);
  const detail::ImageObject* im = r.core().images.get(image);
  if (b == nullptr) return r.fail(ValidationId::InvalidHandle, "buffer");
  if (im == nullptr) return r.fail(ValidationId::InvalidHandle, "image");
  const VkBufferUsageFlags bufferUse = toImage ? VK_BUFFER_USAGE_TRANSFER_SRC_BIT : VK_BUFFER_USAGE_TRANSFER_DST_BIT;
  const VkImageUsageFlags imageUse = toImage ? VK_IMAGE_USAGE_TRANSFER_DST_BIT : VK_IMAGE_USAGE_TRANSFER_SRC_BIT;
  if (!(b->info.usage & bufferUse)) return r.fail(ValidationId::BufferUsageMissing, toImage ? "TRANSFER_SRC" : "TRANSFER_DST");
  if (!(im->info.usage & imageUse)) return r.fail(ValidationId::ImageUsageMissing, toImage ? "TRANSFER_DST" : "TRANSFER_SRC");
  const VkImageLayout want = toImage ? VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL : VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  if (layout != want && layout != VK_IMAGE_LAYOUT_GENERAL) return r.fail(ValidationId::ImageLayoutInvalid, "layout " + detail::describe(layout));
  for (size_t i = 0; i < regions.size(); ++i) {
    if (Result res = checkBufferImageRegion(r, *b, *im, regions[i], "regions[" + std::to_string(i) + "]"); res != Result::Success) return res;
  }
  for (const VkBufferImageCopy& c : regions) (void)r.record(detail::CmdCopyBufferImage{toImage, buffer, image, layout, c});
  return Result::Success;
}

}  // namespace

Result CommandBuffer::pipelineBarrier(std::span<const ImageMemoryBarrier> barriers) {
  Recorder r(core_.get(), handle_, "pipelineBarrier");
  if (!r.ok()) return r.result();
  if (Result res = r.outsideRendering(); res != Result::Success) return res;
  for (size_t i = 0; i < barriers.size(); ++i) {
    const ImageMemoryBarrier& b = barriers[i];
    const std::string what = "imageBarriers[" + std::to_string(i) + "]";
    const detail::ImageObject* im = r.core().images.get(b.image);
    if (im == nullptr) return r.fail(ValidationId::InvalidHandle, what + ": image");
    if (!knownLayout(b.oldLayout) || !knownLayout(b.newLayout) || b.newLayout == VK_IMAGE_LAYOUT_UNDEFINED) {
      return r.fail(ValidationId::BarrierInvalid, what + ": layouts " + detail::describe(b.oldLayout) + " -> " + detail::describe(b.newLayout));
    }
    if (Result res = checkRange(r, *im, b.subresourceRange, what + ": subresourceRange"); res != Result::Success) return res;
  }
  for (const ImageMemoryBarrier& b : barriers) (void)r.record(detail::CmdImageBarrier{b});
  return Result::Success;
}

Result CommandBuffer::copyBuffer(Buffer src, Buffer dst, std::span<const VkBufferCopy> regions) {
  Recorder r(core_.get(), handle_, "copyBuffer");
  if (!r.ok()) return r.result();
  if (Result res = r.outsideRendering(); res != Result::Success) return res;
  const detail::BufferObject* s = r.core().buffers.get(src);
  const detail::BufferObject* d = r.core().buffers.get(dst);
  if (s == nullptr || d == nullptr) return r.fail(ValidationId::InvalidHandle, s == nullptr ? "src" : "dst");
  if (!(s->info.usage & VK_BUFFER_USAGE_TRANSFER_SRC_BIT) || !(d->info.usage & VK_BUFFER_USAGE_TRANSFER_DST_BIT)) {
    return r.fail(ValidationId::BufferUsageMissing, "src needs TRANSFER_SRC, dst TRANSFER_DST");
  }
  for (size_t i = 0; i < regions.size(); ++i) {
    const VkBufferCopy& c = regions[i];
    if (c.size == 0 || c.srcOffset >= s->info.size || c.size > s->info.size - c.srcOffset || c.dstOffset >= d->info.size ||
        c.size > d->info.size - c.dstOffset) {
      return r.fail(ValidationId::CopyRegionInvalid, "regions[" + std::to_string(i) + "]");
    }
  }
  for (const VkBufferCopy& c : regions) (void)r.record(detail::CmdCopyBuffer{src, dst, c});
  return Result::Success;
}

Result CommandBuffer::copyBufferToImage(Buffer src, Image dst, VkImageLayout dstLayout, std::span<const VkBufferImageCopy> regions) {
  return recordBufferImageCopy(core_, handle_, true, src, dst, dstLayout, regions);
}

Result CommandBuffer::copyImageToBuffer(Image src, VkImageLayout srcLayout, Buffer dst, std::span<const VkBufferImageCopy> regions) {
  return recordBufferImageCopy(core_, handle_, false, dst, src, srcLayout, regions);
}

Result CommandBuffer::fillBuffer(Buffer dst, VkDeviceSize offset, VkDeviceSize size, uint32_t data) {
  Recorder r(core_.get(), handle_, "fillBuffer");
  if (!r.ok()) return r.result();
  if (Result res = r.outsideRendering(); res != Result::Success) return res;
  const detail::BufferObject* d = r.core().buffers.get(dst);
  if (d == nullptr) return r.fail(ValidationId::InvalidHandle, "dst");
  if (!(d->info.usage & VK_BUFFER_USAGE_TRANSFER_DST_BIT)) return r.fail(ValidationId::BufferUsageMissing, "TRANSFER_DST");
  if (size == VK_WHOLE_SIZE && offset < d->info.size) size = (d->info.size - offset) & ~VkDeviceSize{3};
  if (offset % 4 != 0 || size % 4 != 0 || size == 0 || offset >= d->info.size || size > d->info.size - offset) {
    return r.fail(ValidationId::BufferRangeOutOfBounds, "offset " + std::to_string(offset) + " size " + std::to_string(size));
  }
  return r.record(detail::CmdFillBuffer{dst, offset, size, data});
}

namespace {
Result recordClearImage(const std::shared_ptr<DeviceCore>& core, CommandBufferHandle h, bool depthStencil, Image image,
                        VkImageLayout layout, const VkClearValue& value, const VkImageSubresourceRange& range) {
  Recorder r(core.get(), h, depthStencil ? "clearDepthStencilImage" : "clearColorImage");
  if (!r.ok()) return r.result();
  if (Result res = r.outsideRendering(); res != Result::Success) return res;
  const detail::ImageObject* im = r.core().images.get(image);
  if (im == nullptr) return r.fail(ValidationId::InvalidHandle, "image");
  if (!(im->info.usage & VK_IMAGE_USAGE_TRANSFER_DST_BIT)) return r.fail(ValidationId::ImageUsageMissing, "TRANSFER_DST");
  if ((im->format->klass == FormatClass::Color) == depthStencil) {
    return r.fail(ValidationId::ImageFormatUnsupported, "the image's format is " + detail::describeFormat(im->info.format));
  }
  if (layout != VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL && layout != VK_IMAGE_LAYOUT_GENERAL) {
    return r.fail(ValidationId::ImageLayoutInvalid, "layout " + detail::describe(layout));
  }
  if (Result res = checkRange(r, *im, range, "range"); res != Result::Success) return res;
  return r.record(detail::CmdClearImage{image, layout, value, depthStencil, range});
}
}  // namespace

Result CommandBuffer::clearColorImage(Image image, VkImageLayout layout, const VkClearColorValue& color,
                                      const VkImageSubresourceRange& range) {
  VkClearValue v{};
  v.color = color;
  return recordClearImage(core_, handle_, false, image, layout, v, range);
}

Result CommandBuffer::clearDepthStencilImage(Image image, VkImageLayout layout, const VkClearDepthStencilValue& value,
                                             const VkImageSubresourceRange& range) {
  VkClearValue v{};
  v.depthStencil = value;
  return recordClearImage(core_, handle_, true, image, layout, v, range);
}

}  // namespace softvk
