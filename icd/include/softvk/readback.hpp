// Convenience transfers built only on the public API: upload data into a
// new buffer, and read an image subresource back to host memory. Each call
// records a command buffer, submits it and waits, so it is for set-up,
// tests and tools, not for per-frame work.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "softvk/device.hpp"

namespace softvk {

// Creates a buffer of `usage` holding `data`.
[[nodiscard]] Result createBufferWithData(Device& device, std::span<const std::byte> data, VkBufferUsageFlags usage,
                                          Buffer* buffer);

// Copies one level and layer of one aspect of `image` into `out`, tightly
// packed rows, top row first (the level's extent and the aspect's texel size
// come from the image). `layout` is the image's current layout; the image is
// returned to it afterwards. Needs TRANSFER_SRC usage.
[[nodiscard]] Result readImage(Device& device, Image image, VkImageLayout layout, const VkImageSubresource& subresource,
                               std::vector<std::byte>& out);

// Uploads tightly packed texels into one level and layer of one aspect of
// `image`; the image goes from `oldLayout` to `newLayout`. `texels` must be
// exactly the level's size (else ErrorValidation, with lastError() left as
// it was). Needs TRANSFER_DST usage.
[[nodiscard]] Result writeImage(Device& device, Image image, VkImageLayout oldLayout, VkImageLayout newLayout,
                                const VkImageSubresource& subresource, std::span<const std::byte> texels);

}  // namespace softvk
