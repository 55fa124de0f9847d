// The command-stream interpreter of the API fuzzer (fuzz/command_stream.hpp)
// in every build: the inputs the fuzzer found a problem with
// (tests/fuzz-regressions/api/), and a fixed set of random streams, so the
// ASan and TSan builds also run random create/record/submit/destroy
// sequences on devices with 0, 1 and 2 workers.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <vector>

#include "command_stream.hpp"

namespace softvk::fuzz {
namespace {

namespace fs = std::filesystem;

TEST(CommandStream, FuzzRegressionsRunClean) {
  const fs::path dir = fs::path(SOFTVK_FUZZ_REGRESSIONS) / "api";
  ASSERT_TRUE(fs::is_directory(dir)) << dir;
  int files = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".md") continue;
    std::ifstream in(e.path(), std::ios::binary);
    const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), {});
    const CommandStreamResult r = runCommandStream(bytes);
    EXPECT_TRUE(r.ok) << e.path().filename() << ": " << r.failure;
    ++files;
  }
  EXPECT_GT(files, 0);
}

TEST(CommandStream, RandomStreamsKeepTheContract) {
  std::mt19937 rng(20261212);
  uint64_t calls = 0, failed = 0, submissions = 0;
  for (int i = 0; i < 300; ++i) {
    std::vector<uint8_t> bytes(512 + rng() % 4096);
    for (uint8_t& b : bytes) b = static_cast<uint8_t>(rng());
    const CommandStreamResult r = runCommandStream(bytes);
    ASSERT_TRUE(r.ok) << "stream " << i << ": " << r.failure;
    calls += r.calls;
    failed += r.failedCalls;
    submissions += r.submissions;
  }
  // The streams exercise both sides of the contract.
  EXPECT_GT(calls, 10000u);
  EXPECT_GT(failed, 1000u);
  EXPECT_GT(calls - failed, 1000u);
  std::printf("random streams: %llu calls, %llu failed as they should, %llu submissions\n",
              static_cast<unsigned long long>(calls), static_cast<unsigned long long>(failed),
              static_cast<unsigned long long>(submissions));
}

}  // namespace
}  // namespace softvk::fuzz
