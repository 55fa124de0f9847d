#include "softvk/readback.hpp"

#include <algorithm>
#include <cstring>

#include "softvk/pipeline/format.hpp"

namespace softvk {
namespace {

// Records with `record`, submits, waits; frees everything it created.
template <class F>
Result submitAndWait(Device& device, F record) {
  CommandPool pool;
  if (Result r = device.createCommandPool({}, &pool); r != Result::Success) return r;
  CommandBuffer cb;
  Result r = device.allocateCommandBuffers({pool, 1}, &cb);
  Fence fence;
  if (r == Result::Success) r = device.createFence({}, &fence);
  if (r == Result::Success) r = cb.begin(true);
  if (r == Result::Success) r = record(cb);
  if (r == Result::Success) r = cb.end();
  if (r == Result::Success) r = device.getQueue().submit(cb, fence);
  if (r == Result::Success) r = device.waitForFences(fence);
  device.destroyFence(fence);
  device.destroyCommandPool(pool);
  return r;
}

// The extent of the subresource's level and the bytes per texel of its
// aspect in a buffer (Vulkan's copy sizes: a stencil texel is one byte).
Result levelOf(Device& device, Image image, const VkImageSubresource& sub, VkExtent2D& extent, uint32_t& texelBytes) {
  ImageCreateInfo info;
  if (Result r = device.getImageCreateInfo(image, &info); r != Result::Success) return r;
  extent = {std::max(1u, info.extent.width >> std::min(sub.mipLevel, 31u)), std::max(1u, info.extent.height >> std::min(sub.mipLevel, 31u))};
  texelBytes = sub.aspectMask == VK_IMAGE_ASPECT_STENCIL_BIT ? 1 : formatInfo(info.format).texelBytes;
  return Result::Success;
}

}  // namespace

Result createBufferWithData(Device& device, std::span<const std::byte> data, VkBufferUsageFlags usage, Buffer* buffer) {
  if (Result r = device.createBuffer({data.size(), usage}, buffer); r != Result::Success) return r;
  void* p = nullptr;
  if (Result r = device.mapBuffer(*buffer, &p); r != Result::Success) return r;
  std::memcpy(p, data.data(), data.size());
  return device.unmapBuffer(*buffer);
}

Result readImage(Device& device, Image image, VkImageLayout layout, const VkImageSubresource& subresource,
                 std::vector<std::byte>& out) {
  const VkImageAspectFlags aspect = subresource.aspectMask;
  const uint32_t level = subresource.mipLevel, layer = subresource.arrayLayer;
  VkExtent2D extent;
  uint32_t texelBytes;
  if (Result r = levelOf(device, image, subresource, extent, texelBytes); r != Result::Success) return r;
  const VkDeviceSize size = VkDeviceSize{extent.width} * extent.height * texelBytes;
  Buffer staging;
  if (Result r = device.createBuffer({size, VK_BUFFER_USAGE_TRANSFER_DST_BIT}, &staging); r != Result::Success) return r;
  const VkImageSubresourceRange range{aspect, level, 1, layer, 1};
  Result r = submitAndWait(device, [&](CommandBuffer& cb) {
    ImageMemoryBarrier toSrc{image, layout, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, range};
    if (Result e = cb.pipelineBarrier({&toSrc, 1}); e != Result::Success) return e;
    VkBufferImageCopy copy{};
    copy.imageSubresource = {aspect, level, layer, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
    if (Result e = cb.copyImageToBuffer(image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, staging, {&copy, 1}); e != Result::Success) return e;
    if (layout == VK_IMAGE_LAYOUT_UNDEFINED) return Result::Success;
    ImageMemoryBarrier back{image, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, layout, range};
    return cb.pipelineBarrier({&back, 1});
  });
  if (r == Result::Success) {
    void* p = nullptr;
    r = device.mapBuffer(staging, &p);
    if (r == Result::Success) {
      out.resize(size);
      std::memcpy(out.data(), p, size);
      r = device.unmapBuffer(staging);
    }
  }
  device.destroyBuffer(staging);
  return r;
}

Result writeImage(Device& device, Image image, VkImageLayout oldLayout, VkImageLayout newLayout,
                  const VkImageSubresource& subresource, std::span<const std::byte> texels) {
  const uint32_t level = subresource.mipLevel, layer = subresource.arrayLayer;
  VkExtent2D extent;
  uint32_t texelBytes;
  if (Result r = levelOf(device, image, subresource, extent, texelBytes); r != Result::Success) return r;
  if (texels.size() != size_t{extent.width} * extent.height * texelBytes) return Result::ErrorValidation;
  Buffer staging;
  if (Result r = createBufferWithData(device, texels, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, &staging); r != Result::Success) return r;
  const VkImageSubresourceRange range{subresource.aspectMask, level, 1, layer, 1};
  Result r = submitAndWait(device, [&](CommandBuffer& cb) {
    ImageMemoryBarrier toDst{image, oldLayout, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, range};
    if (Result e = cb.pipelineBarrier({&toDst, 1}); e != Result::Success) return e;
    VkBufferImageCopy copy{};
    copy.imageSubresource = {subresource.aspectMask, level, layer, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
    if (Result e = cb.copyBufferToImage(staging, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {&copy, 1}); e != Result::Success) return e;
    ImageMemoryBarrier toNew{image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, newLayout, range};
    return cb.pipelineBarrier({&toNew, 1});
  });
  device.destroyBuffer(staging);
  return r;
}

}  // namespace softvk
