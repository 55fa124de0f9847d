// A random command stream through softvk's public API: the bytes are read as
// a sequence of calls (create, map and write, record, submit, wait, destroy)
// on a small pool of live, destroyed, null and made-up handles, with
// parameters that are mostly plausible and sometimes wrong. It is what the
// command-stream fuzzer (fuzz/api_fuzzer.cpp) runs and what the regression
// test replays (tests/icd/command_stream_test.cpp).
//
// Checked on every call: a call that fails with ErrorValidation has recorded
// a ValidationId and a message (and the debug callback saw it); no call
// returns a result outside the API's contract. At the end: after waitIdle
// and destroying every object, no device memory is left in use, and the
// device still clears and reads back an image correctly. Anything else
// (a crash, a hang, a sanitizer report) is the fuzzer's to catch.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace softvk::fuzz {

struct CommandStreamResult {
  bool ok = true;
  std::string failure;     // the broken invariant, when !ok
  uint32_t calls = 0;      // API calls made
  uint32_t failedCalls = 0;
  uint32_t submissions = 0;  // successful submits
};

CommandStreamResult runCommandStream(std::span<const uint8_t> bytes);

}  // namespace softvk::fuzz
