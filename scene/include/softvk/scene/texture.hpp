// Texture images: decoded from files (PNG, JPEG, TGA, BMP through stb_image;
// Radiance HDR as float), or procedural; with mip chains made by a 2x2 box
// filter in linear space (shading.md §6).
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/math.hpp"

namespace softvk::scene {

struct TextureImage {
  VkFormat format = VK_FORMAT_R8G8B8A8_SRGB;  // R8G8B8A8_SRGB/UNORM or R32G32B32A32_SFLOAT
  uint32_t width = 0, height = 0;
  std::vector<std::vector<std::byte>> levels;  // level 0 first, tightly packed, row 0 at the top
};

// Decodes `path`; 8-bit images become R8G8B8A8_SRGB (or _UNORM when !srgb),
// HDR images R32G32B32A32_SFLOAT. Images over 16384 texels on a side are
// rejected before decoding, and so are images whose decoding needs more
// than `memoryLimit` bytes (loadTexture: the file's included). Returns false
// with `error` set on failure.
bool loadTexture(const std::string& path, bool srgb, TextureImage& out, std::string& error, uint64_t memoryLimit = UINT64_MAX);
// The same from an encoded image in memory; `name` is used in errors.
bool decodeTexture(std::span<const std::byte> encoded, const std::string& name, bool srgb, TextureImage& out, std::string& error,
                   uint64_t memoryLimit = UINT64_MAX);

// A checkerboard of `tiles`×`tiles` squares of `size` texels, colours given
// as sRGB-encoded values.
TextureImage makeChecker(uint32_t size, uint32_t tiles, const Vec3<float>& a, const Vec3<float>& b, bool srgb);

// Appends the mip chain down to 1x1 (each level the 2x2 box average of the
// one above, computed on linear values).
void generateMipmaps(TextureImage& image);

}  // namespace softvk::scene
