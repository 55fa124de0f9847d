// Vertex fetch: reads vertex attributes and indices from bound buffers.
//
// Implements "Vertex Input Description" and "Vertex Input Address
// Calculation": attribute address = binding offset + attribute offset +
// stride · (vertex index, or instance index for per-instance rates). Reads
// outside a buffer behave like robustBufferAccess: the attribute's data reads
// as zeros, then missing components are filled with (0,0,0,1); an index read
// outside the index buffer is 0.
#pragma once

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

void fetchVertex(const VertexInputState& state, const VertexBuffersView& buffers, uint32_t vertexIndex,
                 uint32_t instanceIndex, VertexInput<float>& out);

uint32_t fetchIndex(const BufferView& indexBuffer, VkIndexType type, uint64_t element);

}  // namespace softvk
