// libFuzzer target: random command streams through the public API (create,
// map and write, record, submit, wait, destroy on live, destroyed, null and
// made-up handles); see command_stream.hpp for what is checked.
#include <cstddef>
#include <cstdint>
#include <cstdio>

#include "command_stream.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const softvk::fuzz::CommandStreamResult r = softvk::fuzz::runCommandStream({data, size});
  if (!r.ok) {
    std::fprintf(stderr, "command stream: %s (after %u calls)\n", r.failure.c_str(), r.calls);
    __builtin_trap();
  }
  return 0;
}
