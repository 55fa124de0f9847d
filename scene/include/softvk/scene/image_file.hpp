// Image files: writing rendered images (PNG, PFM) and converting softvk
// images to 8-bit RGBA for them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan_core.h>

namespace softvk::scene {

// Writes 8-bit RGBA pixels (row 0 at the top) as a PNG. Returns false and
// sets `error` when the file cannot be written.
bool writePng(const std::string& path, uint32_t width, uint32_t height, std::span<const uint8_t> rgba,
              std::string* error = nullptr);

// Writes single-channel float values (row 0 at the top) as a little-endian
// PFM ("Pf"), whose rows go bottom to top as the format requires.
bool writePfm(const std::string& path, uint32_t width, uint32_t height, std::span<const float> values,
              std::string* error = nullptr);

// Converts tightly packed texels of `format` to 8-bit RGBA (UNORM encoding of
// the decoded linear values; sRGB formats keep their encoded bytes).
std::vector<uint8_t> toRgba8(VkFormat format, std::span<const std::byte> texels, uint32_t width, uint32_t height);

}  // namespace softvk::scene
