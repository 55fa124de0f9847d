// No allocation per frame in steady state: every benchmark scene (and the
// demo) is built and recorded once, submitted a few times to warm up, and
// then every heap allocation made during the timed frames, by any thread
// (the application's, the queue thread, the workers), is counted. The count
// must be zero. This executable replaces the global operator new to count
// (release builds only: the sanitizers replace it themselves).
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cstdlib>
#include <filesystem>
#include <new>
#include <string>
#include <vector>

#include "softvk/scene/plan.hpp"
#include "softvk/scene/scene_file.hpp"

namespace {
std::atomic<uint64_t> gAllocations{0};
}

// The replacements pair malloc with free, which GCC cannot see through the
// replaced operators, hence its mismatched-new-delete warning is off here.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t size) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, std::align_val_t align) {
  gAllocations.fetch_add(1, std::memory_order_relaxed);
  const std::size_t a = static_cast<std::size_t>(align);
  if (void* p = std::aligned_alloc(a, (size + a - 1) / a * a)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size, std::align_val_t align) { return operator new(size, align); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;

class SteadyState : public ::testing::TestWithParam<std::string> {};

TEST_P(SteadyState, FramesAllocateNothing) {
  const std::string arg = GetParam() == "demo" ? "demo" : (fs::path(SOFTVK_BENCH_SCENES) / (GetParam() + ".json")).string();
  const SceneFileResult s = loadSceneArgument(arg);
  ASSERT_TRUE(s.ok) << s.error;
  PlanResult p = buildPlan(s.scene);
  ASSERT_TRUE(p.ok) << p.error;
  ExecuteOptions o;
  o.workers = 2;
  o.warmupFrames = 2;
  o.frames = 3;
  o.timedFramesStoreDepth = false;  // as the benchmark runs them (the depth kept in the tiles)
  uint64_t before = 0, after = 0;
  o.timedFramesBegin = [&] { before = gAllocations.load(); };
  o.timedFramesEnd = [&] { after = gAllocations.load(); };
  const RenderOutput out = executePlan(p.plan, o);
  ASSERT_TRUE(out.ok) << out.error;
  std::printf("%s: %llu allocations in %u timed frames\n", GetParam().c_str(), static_cast<unsigned long long>(after - before),
              o.frames);
  EXPECT_GT(before, 0u) << "the counting operator new is not in use";  // building the plan allocates
  EXPECT_EQ(after - before, 0u) << "allocations in steady state";
}

std::vector<std::string> scenes() {
  std::vector<std::string> out = {"demo"};
  for (const auto& e : fs::directory_iterator(SOFTVK_BENCH_SCENES)) {
    if (e.path().extension() == ".json") out.push_back(e.path().stem().string());
  }
  std::sort(out.begin(), out.end());
  return out;
}

INSTANTIATE_TEST_SUITE_P(BenchScenes, SteadyState, ::testing::ValuesIn(scenes()), [](const auto& param) {
  std::string n = param.param;
  for (char& c : n) c = std::isalnum(static_cast<unsigned char>(c)) ? c : '_';
  return n;
});

}  // namespace
}  // namespace softvk::scene
