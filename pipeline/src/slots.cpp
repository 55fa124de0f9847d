// Vertex slots (slots.hpp).
#include "slots.hpp"

#include <algorithm>
#include <utility>

#include "softvk/pipeline/primitive_assembly.hpp"

namespace softvk {
namespace {

uint32_t restartValue(VkIndexType type) { return type == VK_INDEX_TYPE_UINT16 ? 0xffffu : 0xffffffffu; }

std::pair<uint32_t, uint32_t> blockRange(uint32_t count, uint32_t b) { return {b * kElementBlock, std::min(count, (b + 1) * kElementBlock)}; }

// Turns fetched indices [begin, end) into vertex indices (kRestart for a
// restart index when kRestartOn); their range (lo > hi: no vertex).
template <bool kRestartOn>
std::pair<uint32_t, uint32_t> toVertices(uint32_t* stream, uint32_t begin, uint32_t end, uint32_t restartIndex, uint32_t offset) {
  uint32_t lo = UINT32_MAX, hi = 0;
  for (uint32_t i = begin; i < end; ++i) {
    if (kRestartOn && stream[i] == restartIndex) {
      stream[i] = kRestart;
      continue;
    }
    const uint32_t vertex = stream[i] + offset;  // wraps like Vulkan's uint32
    stream[i] = vertex;
    lo = std::min(lo, vertex);
    hi = std::max(hi, vertex);
  }
  return {lo, hi};
}

// Fetches the indices into map.stream as vertex indices (or kRestart), and
// each block's range into blockLo/blockHi.
void fetchVertices(WorkerPool& pool, const DrawCall& call, bool restart, SlotMap& map, uint32_t blocks) {
  const uint32_t restartIndex = restartValue(call.indexType);
  map.blockLo.assign(blocks, UINT32_MAX);
  map.blockHi.assign(blocks, 0);
  uint32_t* stream = map.stream.data();
  pool.parallelFor(blocks, [&](uint32_t b) {
    const auto [begin, end] = blockRange(call.count, b);
    fetchIndices(call.indexBuffer, call.indexType, uint64_t{call.first} + begin, end - begin, stream + begin);
    const auto offset = static_cast<uint32_t>(call.vertexOffset);
    const auto [lo, hi] = restart ? toVertices<true>(stream, begin, end, restartIndex, offset)
                                  : toVertices<false>(stream, begin, end, restartIndex, offset);
    map.blockLo[b] = lo;
    map.blockHi[b] = hi;
  });
}

// Slots [0, hi - lo]: the vertices lo..hi, each element's slot its vertex
// less lo.
void rangeSlots(WorkerPool& pool, const DrawCall& call, bool restart, SlotMap& map, uint32_t blocks, uint32_t lo, uint64_t range) {
  map.vertex.resize(range);
  for (uint64_t v = 0; v < range; ++v) map.vertex[v] = static_cast<uint32_t>(lo + v);
  uint32_t* stream = map.stream.data();
  pool.parallelFor(blocks, [&](uint32_t b) {
    const auto [begin, end] = blockRange(call.count, b);
    if (restart) {
      for (uint32_t i = begin; i < end; ++i) stream[i] = stream[i] == kRestart ? kRestart : stream[i] - lo;
    } else {
      for (uint32_t i = begin; i < end; ++i) stream[i] -= lo;
    }
  });
  for (uint32_t b = 0; b < blocks; ++b) {
    if (map.blockLo[b] <= map.blockHi[b]) map.blockHi[b] -= lo;
  }
  map.rangeSlots = true;
}

}  // namespace

bool assignSlots(WorkerPool& pool, const DrawCall& call, bool restart, uint32_t slotsPerBatch, SlotMap& map) {
  const uint32_t blocks = (call.count + kElementBlock - 1) / kElementBlock;
  map.stream.resize(call.count);
  map.vertex.clear();
  map.rangeSlots = false;
  if (!call.indexed) {
    map.vertex.resize(call.count);
    pool.parallelFor(blocks, [&](uint32_t b) {
      const auto [begin, end] = blockRange(call.count, b);
      for (uint32_t i = begin; i < end; ++i) {
        map.stream[i] = slotsPerBatch != 0 ? i % slotsPerBatch : i;
        map.vertex[i] = call.first + i;
      }
    });
    return call.count > 0;
  }
  fetchVertices(pool, call, restart, map, blocks);
  const uint32_t lo = *std::min_element(map.blockLo.begin(), map.blockLo.end());
  const uint32_t hi = *std::max_element(map.blockHi.begin(), map.blockHi.end());
  if (lo > hi) return false;  // only restarts
  const uint64_t range = uint64_t{hi} - lo + 1;
  if (range <= uint64_t{call.count} * 2 + 1024) {
    rangeSlots(pool, call, restart, map, blocks, lo, range);
    return true;
  }
  for (uint32_t& s : map.stream) {  // one slot per element
    if (restart && s == kRestart) continue;
    map.vertex.push_back(s);
    s = static_cast<uint32_t>(map.vertex.size() - 1);
  }
  return true;
}

}  // namespace softvk
