#include "softvk/scene/files.hpp"
#include "softvk/scene/texture.hpp"

#include <algorithm>
#include <climits>
#include <cstring>
#include <fstream>
#include <memory>
#include <vector>

#include <stb_image.h>

#include "image_checks.hpp"
#include "softvk/pipeline/format.hpp"

namespace softvk::scene {

// At most this many texels in a decoded image (256 MiB of RGBA8), whatever
// the header claims: a hostile file cannot make the decoder allocate more.
constexpr uint64_t kMaxTexels = uint64_t{1} << 26;

namespace {

std::string dimensionsError(int w, int h) {
  if (w > 0 && h > 0 && w <= 16384 && h <= 16384 && uint64_t(w) * uint64_t(h) <= kMaxTexels) return {};
  return std::to_string(w) + "x" + std::to_string(h) + " is outside 1..16384 texels per side or over " + std::to_string(kMaxTexels) +
         " texels";
}

// The decoder's output and softvk's copy of it are held at once.
std::string memoryError(int w, int h, uint64_t texelBytes, uint64_t limit) {
  const uint64_t need = 2 * uint64_t(w) * uint64_t(h) * texelBytes;
  if (need <= limit) return {};
  return std::to_string(w) + "x" + std::to_string(h) + " needs " + mebibytes(need) + " MiB to decode, more than the " + mebibytes(limit) +
         " MiB left of the memory limit";
}

bool decodeJpegTexture(std::span<const std::byte> encoded, const std::string& name, bool srgb, TextureImage& out, std::string& error,
                       uint64_t memoryLimit) {
  int w = 0, h = 0;
  std::vector<uint8_t> rgba;
  std::string failed;
  if (!detail::decodeJpeg(encoded, kMaxTexels, memoryLimit / 2, w, h, rgba, failed)) {
    error = name + ": " + failed;
    return false;
  }
  out.format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
  out.width = uint32_t(w);
  out.height = uint32_t(h);
  out.levels.emplace_back(rgba.size());
  std::memcpy(out.levels[0].data(), rgba.data(), rgba.size());
  return true;
}

bool decodeRadiance(std::span<const std::byte> encoded, const std::string& name, TextureImage& out, std::string& error, uint64_t memoryLimit) {
  int w = 0, h = 0;
  std::vector<float> rgba;
  std::string failed;
  if (!stbi_info_from_memory(reinterpret_cast<const stbi_uc*>(encoded.data()), int(encoded.size()), &w, &h, nullptr) ||
      !(failed = dimensionsError(w, h)).empty() || !(failed = memoryError(w, h, 16, memoryLimit)).empty() || !detail::decodeHdr(encoded, kMaxTexels, w, h, rgba, failed)) {
    error = name + ": HDR: " + (failed.empty() ? std::string("cannot read the header") : failed);
    return false;
  }
  out.format = VK_FORMAT_R32G32B32A32_SFLOAT;
  out.width = uint32_t(w);
  out.height = uint32_t(h);
  out.levels.emplace_back(rgba.size() * sizeof(float));
  std::memcpy(out.levels[0].data(), rgba.data(), rgba.size() * sizeof(float));
  return true;
}

}  // namespace

bool decodeTexture(std::span<const std::byte> encoded, const std::string& name, bool srgb, TextureImage& out, std::string& error,
                   uint64_t memoryLimit) {
  if (encoded.size() > static_cast<size_t>(INT32_MAX)) {
    error = name + ": larger than 2 GiB";
    return false;
  }
  out = {};
  const detail::ImageKind kind = detail::imageKind(encoded);
  if (kind == detail::ImageKind::Unsupported) {
    error = name + ": not a PNG, JPEG, TGA, BMP or HDR file";
    return false;
  }
  if (kind == detail::ImageKind::Hdr) return decodeRadiance(encoded, name, out, error, memoryLimit);  // stb's can loop forever
  if (kind == detail::ImageKind::Jpeg) return decodeJpegTexture(encoded, name, srgb, out, error, memoryLimit);
  const auto* bytes = reinterpret_cast<const stbi_uc*>(encoded.data());
  const int length = static_cast<int>(encoded.size());
  int w = 0, h = 0, n = 0;
  if (stbi_info_from_memory(bytes, length, &w, &h, &n) == 0) {
    error = name + ": cannot read as an image: " + (stbi_failure_reason() ? stbi_failure_reason() : "unknown format");
    return false;
  }
  if (kind == detail::ImageKind::Bmp && h < 0 && h > -16385) h = -h;  // top-down rows
  if (std::string e = dimensionsError(w, h); !e.empty()) {
    error = name + ": " + e;
    return false;
  }
  if (std::string e = memoryError(w, h, 4, memoryLimit); !e.empty()) {
    error = name + ": " + e;
    return false;
  }
  if (std::string e = detail::checkImageLength(kind, encoded, w, h); !e.empty()) {
    error = name + ": " + e;
    return false;
  }
  out.width = static_cast<uint32_t>(w);
  out.height = static_cast<uint32_t>(h);
  const size_t texels = size_t{out.width} * out.height;
  std::unique_ptr<stbi_uc, void (*)(void*)> data(stbi_load_from_memory(bytes, length, &w, &h, &n, 4), stbi_image_free);
  if (!data || size_t(w) * size_t(h) != texels) {
    error = name + ": decode failed: " + (stbi_failure_reason() ? stbi_failure_reason() : "size changed");
    return false;
  }
  out.format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
  out.levels.emplace_back(texels * 4);
  std::memcpy(out.levels[0].data(), data.get(), texels * 4);
  return true;
}

bool loadTexture(const std::string& path, bool srgb, TextureImage& out, std::string& error, uint64_t memoryLimit) {
  std::vector<std::byte> bytes;
  error = readFile(path, std::min(kMaxTextureFileBytes, memoryLimit), bytes);
  return error.empty() && decodeTexture(bytes, path, srgb, out, error, memoryLimit - bytes.size());
}

TextureImage makeChecker(uint32_t size, uint32_t tiles, const Vec3<float>& a, const Vec3<float>& b, bool srgb) {
  TextureImage t;
  t.format = srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM;
  t.width = t.height = std::max(1u, size * tiles);
  t.levels.emplace_back(size_t{t.width} * t.height * 4);
  auto* p = reinterpret_cast<uint8_t*>(t.levels[0].data());
  for (uint32_t y = 0; y < t.height; ++y) {
    for (uint32_t x = 0; x < t.width; ++x) {
      const Vec3<float>& c = ((x / std::max(1u, size)) + (y / std::max(1u, size))) % 2 == 0 ? a : b;
      uint8_t* q = p + (size_t{y} * t.width + x) * 4;
      q[0] = static_cast<uint8_t>(floatToUnorm(c.x, 8));
      q[1] = static_cast<uint8_t>(floatToUnorm(c.y, 8));
      q[2] = static_cast<uint8_t>(floatToUnorm(c.z, 8));
      q[3] = 255;
    }
  }
  return t;
}

void generateMipmaps(TextureImage& t) {
  if (t.levels.empty()) return;
  t.levels.resize(1);
  const uint32_t bytes = formatInfo(t.format).texelBytes;
  uint32_t w = t.width, h = t.height;
  while (w > 1 || h > 1) {
    const uint32_t nw = std::max(1u, w / 2), nh = std::max(1u, h / 2);
    const std::vector<std::byte>& src = t.levels.back();
    std::vector<std::byte> dst(size_t{nw} * nh * bytes);
    for (uint32_t y = 0; y < nh; ++y) {
      for (uint32_t x = 0; x < nw; ++x) {
        Vec4<float> sum{0, 0, 0, 0};
        for (uint32_t k = 0; k < 4; ++k) {
          const uint32_t sx = std::min(w - 1, 2 * x + (k & 1u)), sy = std::min(h - 1, 2 * y + (k >> 1));
          sum = sum + loadColor(t.format, src.data() + (size_t{sy} * w + sx) * bytes);  // linear values
        }
        storeColor(t.format, dst.data() + (size_t{y} * nw + x) * bytes, sum * 0.25f);
      }
    }
    t.levels.push_back(std::move(dst));
    w = nw;
    h = nh;
  }
}

}  // namespace softvk::scene
