#include "image_checks.hpp"

#include <csetjmp>
#include <cstdio>

#include <jpeglib.h>

namespace softvk::scene::detail {
namespace {

// libjpeg reports errors by longjmp; warnings (corrupt or cut data, which
// it would decode as grey) are errors here too.
struct ErrorManager {
  jpeg_error_mgr base;
  std::jmp_buf jump;
  char message[JMSG_LENGTH_MAX];
};

[[noreturn]] void onError(j_common_ptr info) {
  auto* e = reinterpret_cast<ErrorManager*>(info->err);
  info->err->format_message(info, e->message);
  std::longjmp(e->jump, 1);
}

void onMessage(j_common_ptr info, int level) {
  if (level < 0) onError(info);  // a warning: the data is corrupt
}

}  // namespace

bool decodeJpeg(std::span<const std::byte> file, uint64_t maxTexels, uint64_t memoryLimit, int& width, int& height,
                std::vector<uint8_t>& rgba, std::string& error) {
  jpeg_decompress_struct info{};
  ErrorManager e{};
  info.err = jpeg_std_error(&e.base);
  e.base.error_exit = onError;
  e.base.emit_message = onMessage;
  // Only trivially destructible locals live across the setjmp.
  if (setjmp(e.jump) != 0) {
    jpeg_destroy_decompress(&info);
    error = std::string("JPEG: ") + e.message;
    return false;
  }
  jpeg_create_decompress(&info);
  jpeg_mem_src(&info, reinterpret_cast<const unsigned char*>(file.data()), static_cast<unsigned long>(file.size()));
  jpeg_read_header(&info, TRUE);
  width = static_cast<int>(info.image_width);
  height = static_cast<int>(info.image_height);
  const uint64_t texels = uint64_t(info.image_width) * info.image_height;
  if (info.image_width == 0 || info.image_height == 0 || info.image_width > 16384 || info.image_height > 16384 || texels > maxTexels) {
    jpeg_destroy_decompress(&info);
    error = std::to_string(width) + "x" + std::to_string(height) + " is outside 1..16384 texels per side or over " +
            std::to_string(maxTexels) + " texels";
    return false;
  }
  if (texels * 4 > memoryLimit) {
    jpeg_destroy_decompress(&info);
    error = std::to_string(width) + "x" + std::to_string(height) + " needs more than the memory limit left";
    return false;
  }
  info.out_color_space = JCS_EXT_RGBA;
  jpeg_start_decompress(&info);
  rgba.resize(texels * 4);
  while (info.output_scanline < info.output_height) {
    JSAMPROW row = rgba.data() + size_t(info.output_scanline) * info.output_width * 4;
    jpeg_read_scanlines(&info, &row, 1);
  }
  jpeg_finish_decompress(&info);
  jpeg_destroy_decompress(&info);
  return true;
}

}  // namespace softvk::scene::detail
