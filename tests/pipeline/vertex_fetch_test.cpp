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

// A block of indices equals fetchIndex element by element: both index
// types, blocks inside, straddling and past the end of the buffer (an odd
// byte size too, whose last partial element reads as 0), and no buffer.
TEST(VertexFetch, BlockOfIndicesEqualsOneAtATime) {
  std::mt19937 rng(11);
  std::vector<std::byte> bytes(1001);
  for (std::byte& b : bytes) b = std::byte(rng() & 0xff);
  uint64_t compared = 0;
  for (VkIndexType type : {VK_INDEX_TYPE_UINT16, VK_INDEX_TYPE_UINT32}) {
    for (const BufferView ib : {BufferView{bytes.data(), bytes.size()}, BufferView{bytes.data(), 0}, BufferView{nullptr, 64}}) {
      for (uint64_t first : {uint64_t{0}, uint64_t{7}, uint64_t{240}, uint64_t{499}, uint64_t{500}, uint64_t{1} << 33}) {
        for (uint32_t count : {0u, 1u, 13u, 300u}) {
          std::vector<uint32_t> block(count + 1, 0xdeadbeef);
          fetchIndices(ib, type, first, count, block.data());
          for (uint32_t i = 0; i < count; ++i) {
            ASSERT_EQ(block[i], fetchIndex(ib, type, first + i)) << "type " << type << " first " << first << " i " << i;
            ++compared;
          }
          ASSERT_EQ(block[count], 0xdeadbeefu);  // nothing written past the block
        }
      }
    }
  }
  EXPECT_EQ(compared, 2u * 3u * 6u * (1u + 13u + 300u));
}

}  // namespace
}  // namespace softvk
