// libFuzzer target: texture decoding (PNG, JPEG, TGA, BMP, HDR through
// stb_image) and the mip chain on whatever decodes. stb itself comes from
// Debian's libstb and is not instrumented, so the fuzzer's coverage is that
// of softvk's wrapper; AddressSanitizer still checks every buffer softvk
// hands to and takes from the decoder.
#include <cstddef>
#include <cstdint>
#include <span>
#include <string>

#include "softvk/scene/texture.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  softvk::scene::TextureImage image;
  std::string error;
  if (!softvk::scene::decodeTexture(std::as_bytes(std::span(data, size)), "fuzz.img", true, image, error)) {
    if (error.empty()) __builtin_trap();
    return 0;
  }
  if (uint64_t{image.width} * image.height <= 1024 * 1024) softvk::scene::generateMipmaps(image);
  return 0;
}
