// libFuzzer target: the PLY reader on arbitrary bytes. Every input must give
// either a mesh or an error naming the problem; a crash, a sanitizer report,
// a hang or an allocation beyond libFuzzer's limit is a bug.
#include <cstddef>
#include <cstdint>
#include <span>

#include "softvk/scene/ply.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto bytes = std::as_bytes(std::span(data, size));
  const softvk::scene::PlyResult r = softvk::scene::parsePly(bytes, "fuzz.ply");
  if (!r.ok && r.error.empty()) __builtin_trap();  // an error must say what is wrong
  return 0;
}
