#include "image_checks.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <string_view>

namespace softvk::scene::detail {
namespace {

uint32_t le16(const uint8_t* p) { return uint32_t{p[0]} | uint32_t{p[1]} << 8; }
uint32_t le32(const uint8_t* p) { return le16(p) | le16(p + 2) << 16; }

std::string shortBy(size_t have, uint64_t need) {
  return "truncated: the header needs " + std::to_string(need) + " bytes, the file has " + std::to_string(have);
}

std::string checkBmp(const uint8_t* p, size_t n, int width, int height) {
  if (n < 30) return shortBy(n, 30);
  const uint64_t offset = le32(p + 10);
  const uint32_t bits = le16(p + 28);
  const uint32_t compression = n >= 34 ? le32(p + 30) : 0;
  if (compression != 0 && compression != 3) return {};  // stb refuses the RLE modes itself
  const uint64_t stride = (uint64_t(width) * bits + 31) / 32 * 4;
  const uint64_t need = offset + stride * uint64_t(height);
  return n < need ? shortBy(n, need) : std::string();
}

// Uncompressed TGA: header, id, palette, pixels; RLE: the packets walked
// until they cover every pixel.
std::string checkTga(const uint8_t* p, size_t n, int width, int height) {
  if (n < 18) return shortBy(n, 18);
  const uint32_t type = p[2];
  const uint64_t palette = p[1] ? uint64_t(le16(p + 5)) * ((p[7] + 7) / 8) : 0;
  const uint64_t pixelBytes = (p[16] + 7) / 8;
  uint64_t at = 18 + uint64_t(p[0]) + palette;
  const uint64_t pixels = uint64_t(width) * uint64_t(height);
  if (pixelBytes == 0) return {};
  if (type < 8) {
    const uint64_t need = at + pixels * pixelBytes;
    return n < need ? shortBy(n, need) : std::string();
  }
  for (uint64_t covered = 0; covered < pixels;) {
    if (at >= n) return "truncated: the run-length data ends after " + std::to_string(covered) + " of " + std::to_string(pixels) + " pixels";
    const uint8_t packet = p[at++];
    const uint64_t count = (packet & 0x7f) + 1;
    at += (packet & 0x80) ? pixelBytes : count * pixelBytes;
    covered += count;
  }
  return at > n ? shortBy(n, at) : std::string();
}


// The header's next line (without its '\n'), or false at the end.
bool headerLine(const uint8_t* p, size_t n, size_t& at, std::string_view& line) {
  if (at >= n) return false;
  const size_t start = at;
  while (at < n && p[at] != '\n') ++at;
  if (at >= n) return false;
  line = {reinterpret_cast<const char*>(p) + start, at - start};
  ++at;
  return true;
}

// One scanline of RGBE: flat, or stb's run-length form (2, 2, width).
// Once a scanline is flat, so is the rest of the image (as stb reads it).
bool hdrScanline(const uint8_t* p, size_t n, size_t& at, int width, bool& flat, uint8_t* rgbe, std::string& error) {
  flat = flat || width < 8 || width >= 32768 || n - at < 4 || p[at] != 2 || p[at + 1] != 2 || (p[at + 2] & 0x80);
  if (flat) {
    const size_t bytes = size_t(width) * 4;
    if (n - at < bytes) return (error = "truncated: a scanline needs " + std::to_string(bytes) + " bytes, " + std::to_string(n - at) + " are left", false);
    std::memcpy(rgbe, p + at, bytes);
    at += bytes;
    return true;
  }
  if (int((p[at + 2] << 8) | p[at + 3]) != width) return (error = "a run-length scanline's length is not the width", false);
  at += 4;
  for (int c = 0; c < 4; ++c) {
    for (int x = 0; x < width;) {
      if (at >= n) return (error = "truncated in a run-length scanline", false);
      int count = p[at++];
      const bool run = count > 128;
      if (run) count -= 128;
      if (count == 0 || count > width - x) return (error = "a run of " + std::to_string(count) + " does not fit the scanline", false);
      if (n - at < size_t(run ? 1 : count)) return (error = "truncated in a run-length scanline", false);
      for (int k = 0; k < count; ++k) rgbe[size_t(x + k) * 4 + c] = p[run ? at : at + k];
      at += run ? 1 : count;
      x += count;
    }
  }
  return true;
}

}  // namespace

ImageKind imageKind(std::span<const std::byte> file) {
  const auto* p = reinterpret_cast<const uint8_t*>(file.data());
  const size_t n = file.size();
  auto starts = [&](std::string_view magic) { return n >= magic.size() && std::memcmp(p, magic.data(), magic.size()) == 0; };
  if (starts("\x89PNG\r\n\x1a\n")) return ImageKind::Png;
  if (n >= 3 && p[0] == 0xff && p[1] == 0xd8 && p[2] == 0xff) return ImageKind::Jpeg;
  if (starts("BM")) return ImageKind::Bmp;
  if (starts("#?RADIANCE\n") || starts("#?RGBE\n")) return ImageKind::Hdr;
  if (starts("GIF8") || starts("8BPS") || starts("\x53\x80\xf6\x34") || starts("P5") || starts("P6")) return ImageKind::Unsupported;
  return ImageKind::Tga;
}

std::string checkImageLength(ImageKind kind, std::span<const std::byte> file, int width, int height) {
  const auto* p = reinterpret_cast<const uint8_t*>(file.data());
  switch (kind) {
    case ImageKind::Bmp: return checkBmp(p, file.size(), width, height);
    case ImageKind::Tga: return checkTga(p, file.size(), width, height);
    default: return {};
  }
}

bool decodeHdr(std::span<const std::byte> file, uint64_t maxTexels, int& width, int& height, std::vector<float>& rgba, std::string& error) {
  const auto* p = reinterpret_cast<const uint8_t*>(file.data());
  const size_t n = file.size();
  size_t at = 0;
  std::string_view line;
  bool format = false, blank = false;
  while (!blank && headerLine(p, n, at, line)) {
    blank = line.empty();
    format = format || line == "FORMAT=32-bit_rle_rgbe";
  }
  if (!blank) return (error = "truncated: the header does not end", false);
  if (!format) return (error = "not a FORMAT=32-bit_rle_rgbe file", false);
  if (!headerLine(p, n, at, line)) return (error = "truncated: no resolution line", false);
  char extra = 0;
  const std::string resolution(line);
  if (std::sscanf(resolution.c_str(), "-Y %d +X %d%c", &height, &width, &extra) != 2 || width <= 0 || height <= 0) {
    return (error = "the resolution line is not '-Y <height> +X <width>'", false);
  }
  if (width > 16384 || height > 16384 || uint64_t(width) * uint64_t(height) > maxTexels) {
    return (error = std::to_string(width) + "x" + std::to_string(height) + " is too large", false);
  }
  rgba.resize(size_t(width) * size_t(height) * 4);
  std::vector<uint8_t> rgbe(size_t(width) * 4);
  bool flat = false;
  for (int y = 0; y < height; ++y) {
    if (!hdrScanline(p, n, at, width, flat, rgbe.data(), error)) return (error = "row " + std::to_string(y) + ": " + error, false);
    float* out = rgba.data() + size_t(y) * size_t(width) * 4;
    for (int x = 0; x < width; ++x, out += 4) {
      const uint8_t* e = &rgbe[size_t(x) * 4];
      const float f = e[3] != 0 ? std::ldexp(1.0f, int(e[3]) - (128 + 8)) : 0.0f;
      out[0] = float(e[0]) * f;
      out[1] = float(e[1]) * f;
      out[2] = float(e[2]) * f;
      out[3] = 1.0f;
    }
  }
  return true;
}

}  // namespace softvk::scene::detail
