// Recorded commands: plain values in a std::variant, replayed by the queue
// with std::visit (a missing case fails to compile). Multi-region calls are
// recorded as one command per region, so no command owns heap memory.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <variant>

#include <vulkan/vulkan_core.h>

#include "softvk/handle.hpp"
#include "softvk/pipeline/state.hpp"
#include "softvk/types.hpp"

namespace softvk::detail {

struct CmdBeginRendering {
  VkRect2D renderArea{};
  uint32_t colorCount = 0;
  std::array<RenderingAttachmentInfo, kMaxColorAttachments> color{};
  RenderingAttachmentInfo depth;
  RenderingAttachmentInfo stencil;
};
struct CmdEndRendering {};
struct CmdBindPipeline { Pipeline pipeline; };
struct CmdBindVertexBuffer { uint32_t binding = 0; Buffer buffer; VkDeviceSize offset = 0; };
struct CmdBindIndexBuffer { Buffer buffer; VkDeviceSize offset = 0; VkIndexType type = VK_INDEX_TYPE_UINT32; };
struct CmdBindDescriptorSet { uint32_t set = 0; DescriptorSet descriptorSet; };
struct CmdPushConstants {
  uint32_t offset = 0, size = 0;
  std::array<std::byte, kMaxPushConstantBytes> data{};
};
struct CmdSetViewport { VkViewport viewport{}; };
struct CmdSetScissor { VkRect2D scissor{}; };
struct CmdSetDepthBias { float constantFactor = 0, clamp = 0, slopeFactor = 0; };
struct CmdSetBlendConstants { std::array<float, 4> constants{}; };
struct CmdSetLineWidth { float width = 1.0f; };
struct CmdSetStencil {
  enum class What : uint8_t { Reference, CompareMask, WriteMask } what = What::Reference;
  VkStencilFaceFlags faces = 0;
  uint32_t value = 0;
};
struct CmdDraw {
  bool indexed = false;
  uint32_t count = 0, instanceCount = 1, first = 0, firstInstance = 0;
  int32_t vertexOffset = 0;
};
struct CmdImageBarrier { ImageMemoryBarrier barrier; };
struct CmdCopyBuffer { Buffer src, dst; VkBufferCopy region{}; };
struct CmdCopyBufferImage {
  bool toImage = true;
  Buffer buffer;
  Image image;
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkBufferImageCopy region{};
};
struct CmdFillBuffer { Buffer dst; VkDeviceSize offset = 0, size = 0; uint32_t data = 0; };
struct CmdClearImage {
  Image image;
  VkImageLayout layout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkClearValue value{};
  bool depthStencil = false;
  VkImageSubresourceRange range{};
};

using Command = std::variant<CmdBeginRendering, CmdEndRendering, CmdBindPipeline, CmdBindVertexBuffer,
                             CmdBindIndexBuffer, CmdBindDescriptorSet, CmdPushConstants, CmdSetViewport, CmdSetScissor,
                             CmdSetDepthBias, CmdSetBlendConstants, CmdSetLineWidth, CmdSetStencil, CmdDraw,
                             CmdImageBarrier, CmdCopyBuffer, CmdCopyBufferImage, CmdFillBuffer, CmdClearImage>;

}  // namespace softvk::detail
