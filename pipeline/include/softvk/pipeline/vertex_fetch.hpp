// Vertex fetch: reads vertex attributes and indices from bound buffers.
//
// Implements "Vertex Input Description" and "Vertex Input Address
// Calculation": attribute address = binding offset + attribute offset +
// stride · (vertex index, or instance index for per-instance rates). Reads
// outside a buffer behave like robustBufferAccess: the attribute's data reads
// as zeros, then missing components are filled with (0,0,0,1); an index read
// outside the index buffer is 0.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include <vulkan/vulkan_core.h>

#include "softvk/pipeline/shader.hpp"
#include "softvk/pipeline/state.hpp"

namespace softvk {

struct BufferView {
  const std::byte* data = nullptr;
  size_t size = 0;  // bytes readable from data
};

struct VertexBuffersView {
  std::array<BufferView, kMaxVertexBindings> bindings{};
};

// Bytes one attribute of `format` occupies, or 0 if it is not a vertex format.
uint32_t vertexFormatSize(VkFormat format);

// The reference fetch: resolves bindings per attribute per vertex.
void fetchVertex(const VertexInputState& state, const VertexBuffersView& buffers, uint32_t vertexIndex,
                 uint32_t instanceIndex, VertexInput<float>& out);

// The same fetch resolved once per draw: each attribute's buffer, stride,
// offset and format, in the state's order (a later attribute at the same
// location wins, as above). fetchVertexPlanned writes only the planned
// locations; the others keep what `out` had, so `out` starts from
// resetVertexInput (all (0,0,0,1)) and is then reused from vertex to vertex.
// The result equals fetchVertex's (tests/pipeline/vertex_fetch_test.cpp).
struct VertexFetchPlan {
  struct Attribute {
    const std::byte* data = nullptr;
    uint64_t size = 0, stride = 0, offset = 0;
    uint32_t location = 0, bytes = 0;
    VkFormat format = VK_FORMAT_UNDEFINED;
    bool perInstance = false;
  };
  std::array<Attribute, kMaxVertexAttributes> attributes{};
  uint32_t count = 0;
};
VertexFetchPlan planVertexFetch(const VertexInputState& state, const VertexBuffersView& buffers);
void resetVertexInput(VertexInput<float>& out);
void fetchVertexPlanned(const VertexFetchPlan& plan, uint32_t vertexIndex, uint32_t instanceIndex, VertexInput<float>& out);

uint32_t fetchIndex(const BufferView& indexBuffer, VkIndexType type, uint64_t element);
// fetchIndex for elements [first, first + count) into out[0, count): one
// bounds check for the block, then a plain (vectorizable) copy.
void fetchIndices(const BufferView& indexBuffer, VkIndexType type, uint64_t first, uint32_t count, uint32_t* out);

}  // namespace softvk
