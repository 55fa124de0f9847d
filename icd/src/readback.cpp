#include "softvk/readback.hpp"

#include <cstring>

namespace softvk {
namespace {

// Records with `record`, submits, waits; frees everything it created.
template <class F>
Result submitAndWait(Device& device, F record) {
  CommandPool pool;
  if (Result r = device.createCommandPool(&pool); r != Result::Success) return r;
  CommandBuffer cb;
  Result r = device.allocateCommandBuffer(pool, &cb);
  Fence fence;
  if (r == Result::Success) r = device.createFence(false, &fence);
  if (r == Result::Success) r = cb.begin(true);
  if (r == Result::Success) r = record(cb);
  if (r == Result::Success) r = cb.end();
  if (r == Result::Success) r = device.getQueue().submit(cb, fence);
  if (r == Result::Success) r = device.waitForFence(fence);
  if (fence) (void)device.destroyFence(fence);
  (void)device.destroyCommandPool(pool);
  return r;
}

}  // namespace

Result createBufferWithData(Device& device, std::span<const std::byte> data, VkBufferUsageFlags usage, Buffer* buffer) {
  if (Result r = device.createBuffer({data.size(), usage}, buffer); r != Result::Success) return r;
  void* p = nullptr;
  if (Result r = device.mapBuffer(*buffer, &p); r != Result::Success) return r;
  std::memcpy(p, data.data(), data.size());
  return device.unmapBuffer(*buffer);
}

Result readImage(Device& device, Image image, VkImageLayout layout, VkImageAspectFlags aspect, uint32_t level,
                 uint32_t layer, VkExtent2D extent, uint32_t texelBytes, std::vector<std::byte>& out) {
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
  (void)device.destroyBuffer(staging);
  return r;
}

Result writeImage(Device& device, Image image, VkImageLayout oldLayout, VkImageLayout newLayout, uint32_t level,
                  uint32_t layer, VkExtent2D extent, std::span<const std::byte> texels) {
  Buffer staging;
  if (Result r = createBufferWithData(device, texels, VK_BUFFER_USAGE_TRANSFER_SRC_BIT, &staging); r != Result::Success) return r;
  const VkImageSubresourceRange range{VK_IMAGE_ASPECT_COLOR_BIT, level, 1, layer, 1};
  Result r = submitAndWait(device, [&](CommandBuffer& cb) {
    ImageMemoryBarrier toDst{image, oldLayout, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, range};
    if (Result e = cb.pipelineBarrier({&toDst, 1}); e != Result::Success) return e;
    VkBufferImageCopy copy{};
    copy.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, level, layer, 1};
    copy.imageExtent = {extent.width, extent.height, 1};
    if (Result e = cb.copyBufferToImage(staging, image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {&copy, 1}); e != Result::Success) return e;
    ImageMemoryBarrier toNew{image, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, newLayout, range};
    return cb.pipelineBarrier({&toNew, 1});
  });
  (void)device.destroyBuffer(staging);
  return r;
}

}  // namespace softvk
