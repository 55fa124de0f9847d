// What stb_image does not check: whether a file holds the data its header
// claims (stb reads zeros past the end and decodes garbage), and Radiance
// HDR run lengths (a run of 0 makes stb loop forever). HDR files are
// decoded here instead, with every length checked.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace softvk::scene::detail {

enum class ImageKind { Png, Jpeg, Bmp, Tga, Hdr, Unsupported };

// The format by its magic bytes (TGA has none: what is not another format).
ImageKind imageKind(std::span<const std::byte> file);

// Empty, or why a BMP or TGA file is shorter than its `width`×`height`
// header needs (PNG checks its own chunks; JPEG: decodeJpeg).
std::string checkImageLength(ImageKind kind, std::span<const std::byte> file, int width, int height);

// A Radiance HDR file as RGBA floats (alpha 1), row 0 at the top, as stb
// decodes it (at most 16384 per side and `maxTexels`); or false with
// `error` set.
bool decodeHdr(std::span<const std::byte> file, uint64_t maxTexels, int& width, int& height, std::vector<float>& rgba,
               std::string& error);

// A JPEG file as RGBA8 by libjpeg-turbo (stb's decoder reads out of
// bounds on some corrupt files): every libjpeg warning (corrupt or cut
// data) is an error too.
bool decodeJpeg(std::span<const std::byte> file, uint64_t maxTexels, uint64_t memoryLimit, int& width, int& height,
                std::vector<uint8_t>& rgba, std::string& error);

}  // namespace softvk::scene::detail
