// Command buffers: record, then replay on the queue.
//
// Lifecycle as in Vulkan ("Command Buffer Lifecycle"): INITIAL -> begin ->
// RECORDING -> end -> EXECUTABLE -> submit -> PENDING -> (completion) ->
// EXECUTABLE; reset returns to INITIAL. Each recording call validates its
// arguments and the recording state; a failing call returns
// ErrorValidation, records nothing, and makes end() fail, so no invalid
// command buffer can be submitted (the first error is kept). Commands are
// stored as plain values, not one heap object each.
#pragma once

#include <cstdint>
#include <memory>
#include <span>

#include "softvk/handle.hpp"
#include "softvk/result.hpp"
#include "softvk/types.hpp"

namespace softvk {

namespace detail {
struct DeviceCore;
}

enum class CommandBufferState : uint8_t { Initial, Recording, Executable, Pending, Invalid };

class CommandBuffer {
 public:
  CommandBuffer() = default;

  CommandBufferHandle handle() const { return handle_; }
  explicit operator bool() const { return static_cast<bool>(handle_); }
  CommandBufferState state() const;

  // oneTimeSubmit: the buffer becomes invalid after its submission completes.
  Result begin(bool oneTimeSubmit = false);
  Result end();
  Result reset();

  Result beginRendering(const RenderingInfo& info);
  Result endRendering();

  Result bindPipeline(Pipeline pipeline);
  Result bindVertexBuffers(uint32_t firstBinding, std::span<const Buffer> buffers, std::span<const VkDeviceSize> offsets);
  Result bindIndexBuffer(Buffer buffer, VkDeviceSize offset, VkIndexType indexType);
  Result bindDescriptorSets(PipelineLayout layout, uint32_t firstSet, std::span<const DescriptorSet> sets);
  Result pushConstants(PipelineLayout layout, uint32_t offset, std::span<const std::byte> data);

  Result setViewport(const VkViewport& viewport);
  Result setScissor(const VkRect2D& scissor);
  Result setDepthBias(float constantFactor, float clamp, float slopeFactor);
  Result setBlendConstants(const std::array<float, 4>& constants);
  Result setLineWidth(float width);
  Result setStencilReference(VkStencilFaceFlags faces, uint32_t reference);
  Result setStencilCompareMask(VkStencilFaceFlags faces, uint32_t mask);
  Result setStencilWriteMask(VkStencilFaceFlags faces, uint32_t mask);

  Result draw(uint32_t vertexCount, uint32_t instanceCount = 1, uint32_t firstVertex = 0, uint32_t firstInstance = 0);
  Result drawIndexed(uint32_t indexCount, uint32_t instanceCount = 1, uint32_t firstIndex = 0, int32_t vertexOffset = 0,
                     uint32_t firstInstance = 0);

  Result pipelineBarrier(std::span<const ImageMemoryBarrier> imageBarriers);
  Result copyBuffer(Buffer src, Buffer dst, std::span<const VkBufferCopy> regions);
  Result copyBufferToImage(Buffer src, Image dst, VkImageLayout dstLayout, std::span<const VkBufferImageCopy> regions);
  Result copyImageToBuffer(Image src, VkImageLayout srcLayout, Buffer dst, std::span<const VkBufferImageCopy> regions);
  Result fillBuffer(Buffer dst, VkDeviceSize offset, VkDeviceSize size, uint32_t data);
  Result clearColorImage(Image image, VkImageLayout layout, const VkClearColorValue& color,
                         const VkImageSubresourceRange& range);
  Result clearDepthStencilImage(Image image, VkImageLayout layout, const VkClearDepthStencilValue& value,
                                const VkImageSubresourceRange& range);

 private:
  friend class Device;
  friend class Queue;
  CommandBuffer(std::shared_ptr<detail::DeviceCore> core, CommandBufferHandle h) : core_(std::move(core)), handle_(h) {}
  std::shared_ptr<detail::DeviceCore> core_;
  CommandBufferHandle handle_;
};

}  // namespace softvk
