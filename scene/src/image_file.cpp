#include "softvk/scene/image_file.hpp"

#include <climits>
#include <cstring>

#include <stb_image_write.h>

#include "softvk/pipeline/format.hpp"
#include "softvk/scene/files.hpp"

namespace softvk::scene {
namespace {
void setError(std::string* error, const std::string& text) {
  if (error != nullptr) *error = text;
}
}  // namespace

bool writePng(const std::string& path, uint32_t width, uint32_t height, std::span<const uint8_t> rgba, std::string* error) {
  if (width == 0 || height == 0 || rgba.size() != size_t{width} * height * 4) {
    setError(error, "writePng: " + std::to_string(rgba.size()) + " bytes do not make a " + std::to_string(width) + "x" +
                        std::to_string(height) + " RGBA image");
    return false;
  }
  if (width > INT32_MAX / 4 || height > INT32_MAX) {
    setError(error, "writePng: " + std::to_string(width) + "x" + std::to_string(height) + " is too large for a PNG");
    return false;
  }
  std::vector<std::byte> png;
  auto append = [](void* context, void* data, int size) {
    auto* out = static_cast<std::vector<std::byte>*>(context);
    const auto* p = static_cast<const std::byte*>(data);
    out->insert(out->end(), p, p + size);
  };
  if (stbi_write_png_to_func(append, &png, static_cast<int>(width), static_cast<int>(height), 4, rgba.data(),
                             static_cast<int>(width * 4)) == 0) {
    setError(error, "writePng: cannot encode '" + path + "'");
    return false;
  }
  const std::string failed = writeFile(path, png);
  if (!failed.empty()) setError(error, "writePng: " + failed);
  return failed.empty();
}

bool writePfm(const std::string& path, uint32_t width, uint32_t height, std::span<const float> values, std::string* error) {
  if (width == 0 || height == 0 || values.size() != size_t{width} * height) {
    setError(error, "writePfm: value count does not match the size");
    return false;
  }
  const std::string header = "Pf\n" + std::to_string(width) + " " + std::to_string(height) + "\n-1.0\n";  // negative scale: little-endian
  std::vector<std::byte> pfm(header.size() + values.size_bytes());
  std::memcpy(pfm.data(), header.data(), header.size());
  std::byte* row = pfm.data() + header.size();
  for (uint32_t y = height; y-- > 0; row += size_t{width} * sizeof(float)) {
    std::memcpy(row, values.data() + size_t{y} * width, size_t{width} * sizeof(float));
  }
  const std::string failed = writeFile(path, pfm);
  if (!failed.empty()) setError(error, "writePfm: " + failed);
  return failed.empty();
}

std::vector<uint8_t> toRgba8(VkFormat format, std::span<const std::byte> texels, uint32_t width, uint32_t height) {
  const FormatInfo& info = formatInfo(format);
  std::vector<uint8_t> out(size_t{width} * height * 4);
  const size_t n = size_t{width} * height;
  if (info.texelBytes == 0 || texels.size() < n * info.texelBytes) return out;
  for (size_t i = 0; i < n; ++i) {
    const std::byte* t = texels.data() + i * info.texelBytes;
    if (format == VK_FORMAT_R8G8B8A8_UNORM || format == VK_FORMAT_R8G8B8A8_SRGB) {
      std::memcpy(&out[i * 4], t, 4);
      continue;
    }
    if (format == VK_FORMAT_B8G8R8A8_UNORM || format == VK_FORMAT_B8G8R8A8_SRGB) {
      const auto* b = reinterpret_cast<const uint8_t*>(t);
      out[i * 4 + 0] = b[2];
      out[i * 4 + 1] = b[1];
      out[i * 4 + 2] = b[0];
      out[i * 4 + 3] = b[3];
      continue;
    }
    Vec4<float> c = info.hasDepth ? Vec4<float>{loadDepth(format, t), loadDepth(format, t), loadDepth(format, t), 1.0f}
                                  : loadColor(format, t);
    for (int k = 0; k < 4; ++k) out[i * 4 + static_cast<size_t>(k)] = static_cast<uint8_t>(floatToUnorm(c[k], 8));
  }
  return out;
}

}  // namespace softvk::scene
