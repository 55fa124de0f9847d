// The per-draw vertex fetch plan against the reference fetch.
#include <gtest/gtest.h>

#include <bit>
#include <cstring>
#include <random>
#include <vector>

#include "softvk/pipeline/vertex_fetch.hpp"

namespace softvk {
namespace {

// Random vertex input states (every vertex format, strides and offsets that
// run past the buffers, missing buffers and bindings, repeated locations and
// binding numbers, both input rates) and random raw bytes: the planned fetch,
// reusing one VertexInput across vertices, gives the reference's every bit.
TEST(VertexFetch, PlannedFetchEqualsTheReference) {
  std::mt19937 rng(21);
  const VkFormat formats[] = {VK_FORMAT_R32_SFLOAT, VK_FORMAT_R32G32_SFLOAT, VK_FORMAT_R32G32B32_SFLOAT,
                              VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_R32_UINT,
                              VK_FORMAT_R16G16_SFLOAT};
  auto pick = [&](uint32_t n) { return std::uniform_int_distribution<uint32_t>(0, n - 1)(rng); };
  uint64_t compared = 0;
  for (int trial = 0; trial < 300; ++trial) {
    std::vector<std::vector<std::byte>> storage(4);
    VertexBuffersView buffers;
    for (uint32_t b = 0; b < 4; ++b) {
      storage[b].resize(pick(400));
      for (std::byte& x : storage[b]) x = std::byte(pick(256));
      if (pick(6) != 0) buffers.bindings[b] = {storage[b].data(), storage[b].size()};
    }
    VertexInputState state;
    state.bindingCount = 1 + pick(4);
    for (uint32_t b = 0; b < state.bindingCount; ++b) {
      state.bindings[b].binding = pick(5);  // repeats and a number without a buffer
      state.bindings[b].stride = pick(40);
      state.bindings[b].inputRate = pick(4) == 0 ? VK_VERTEX_INPUT_RATE_INSTANCE : VK_VERTEX_INPUT_RATE_VERTEX;
    }
    state.attributeCount = pick(kMaxVertexAttributes + 1);
    for (uint32_t a = 0; a < state.attributeCount; ++a) {
      state.attributes[a].location = pick(6) == 0 ? pick(kMaxAttributeLocations + 2) : pick(4);
      state.attributes[a].binding = pick(6);
      state.attributes[a].format = formats[pick(std::size(formats))];
      state.attributes[a].offset = pick(24);
    }
    const VertexFetchPlan plan = planVertexFetch(state, buffers);
    VertexInput<float> planned;
    resetVertexInput(planned);
    for (uint32_t vertex = 0; vertex < 20; ++vertex) {
      const uint32_t v = pick(3) == 0 ? pick(1u << 31) : pick(16), instance = pick(5);
      VertexInput<float> want;
      fetchVertex(state, buffers, v, instance, want);
      fetchVertexPlanned(plan, v, instance, planned);
      ASSERT_EQ(planned.vertexIndex, want.vertexIndex);
      ASSERT_EQ(planned.instanceIndex, want.instanceIndex);
      for (uint32_t l = 0; l < kMaxAttributeLocations; ++l) {
        for (int c = 0; c < 4; ++c) {
          ASSERT_EQ(std::bit_cast<uint32_t>(planned.attributes[l][c]), std::bit_cast<uint32_t>(want.attributes[l][c]))
              << "trial " << trial << " vertex " << v << " location " << l << " component " << c;
        }
      }
      ++compared;
    }
  }
  EXPECT_EQ(compared, 300u * 20u);
}

}  // namespace
}  // namespace softvk
