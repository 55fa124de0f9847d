#include "softvk/pipeline/vertex_fetch.hpp"

#include <algorithm>
#include <array>
#include <cstring>

#include "softvk/pipeline/format.hpp"

namespace softvk {

uint32_t vertexFormatSize(VkFormat format) {
  switch (format) {
    case VK_FORMAT_R32_SFLOAT:
    case VK_FORMAT_R32_UINT:
    case VK_FORMAT_R8G8B8A8_UNORM: return 4;
    case VK_FORMAT_R32G32_SFLOAT: return 8;
    case VK_FORMAT_R32G32B32_SFLOAT: return 12;
    case VK_FORMAT_R32G32B32A32_SFLOAT: return 16;
    default: return 0;
  }
}

namespace {
// The binding an attribute reads (the last description with its number), or
// null when there is none or the attribute's location or binding is out of
// range: such an attribute is skipped.
const VkVertexInputBindingDescription* bindingOf(const VertexInputState& state, const VkVertexInputAttributeDescription& attr) {
  if (attr.location >= kMaxAttributeLocations || attr.binding >= kMaxVertexBindings) return nullptr;
  const VkVertexInputBindingDescription* binding = nullptr;
  for (uint32_t b = 0; b < state.bindingCount; ++b) {
    if (state.bindings[b].binding == attr.binding) binding = &state.bindings[b];
  }
  return binding;
}
}  // namespace

void fetchVertex(const VertexInputState& state, const VertexBuffersView& buffers, uint32_t vertexIndex,
                 uint32_t instanceIndex, VertexInput<float>& out) {
  out.vertexIndex = vertexIndex;
  out.instanceIndex = instanceIndex;
  for (auto& a : out.attributes) a = {0.0f, 0.0f, 0.0f, 1.0f};
  for (uint32_t i = 0; i < state.attributeCount; ++i) {
    const VkVertexInputAttributeDescription& attr = state.attributes[i];
    const VkVertexInputBindingDescription* binding = bindingOf(state, attr);
    if (binding == nullptr) continue;
    const BufferView& buf = buffers.bindings[attr.binding];
    const uint64_t element = binding->inputRate == VK_VERTEX_INPUT_RATE_INSTANCE ? instanceIndex : vertexIndex;
    const uint64_t offset = element * binding->stride + attr.offset;
    const uint32_t size = vertexFormatSize(attr.format);
    std::array<std::byte, 16> texel{};
    if (buf.data != nullptr && offset + size <= buf.size) std::memcpy(texel.data(), buf.data + offset, size);
    out.attributes[attr.location] = loadAttribute(attr.format, texel.data());
  }
}

VertexFetchPlan planVertexFetch(const VertexInputState& state, const VertexBuffersView& buffers) {
  VertexFetchPlan plan;
  for (uint32_t i = 0; i < state.attributeCount; ++i) {
    const VkVertexInputAttributeDescription& attr = state.attributes[i];
    const VkVertexInputBindingDescription* binding = bindingOf(state, attr);
    if (binding == nullptr) continue;
    const BufferView& buf = buffers.bindings[attr.binding];
    VertexFetchPlan::Attribute& a = plan.attributes[plan.count++];
    a.data = buf.data;
    a.size = buf.data != nullptr ? buf.size : 0;
    a.stride = binding->stride;
    a.offset = attr.offset;
    a.location = attr.location;
    a.bytes = vertexFormatSize(attr.format);
    a.format = attr.format;
    a.perInstance = binding->inputRate == VK_VERTEX_INPUT_RATE_INSTANCE;
  }
  return plan;
}

void resetVertexInput(VertexInput<float>& out) {
  for (auto& a : out.attributes) a = {0.0f, 0.0f, 0.0f, 1.0f};
}

void fetchVertexPlanned(const VertexFetchPlan& plan, uint32_t vertexIndex, uint32_t instanceIndex, VertexInput<float>& out) {
  out.vertexIndex = vertexIndex;
  out.instanceIndex = instanceIndex;
  for (uint32_t i = 0; i < plan.count; ++i) {
    const VertexFetchPlan::Attribute& a = plan.attributes[i];
    const uint64_t offset = uint64_t{a.perInstance ? instanceIndex : vertexIndex} * a.stride + a.offset;
    Vec4<float>& dst = out.attributes[a.location];
    if (a.data == nullptr || offset + a.bytes > a.size) {  // zeros, then the missing components
      dst = loadAttribute(a.format, std::array<std::byte, 16>{}.data());
      continue;
    }
    const std::byte* src = a.data + offset;
    switch (a.format) {  // the float formats read directly; loadAttribute for the rest
      case VK_FORMAT_R32G32B32_SFLOAT: {
        float f[4] = {0.0f, 0.0f, 0.0f, 1.0f};
        std::memcpy(f, src, 12);
        dst = {f[0], f[1], f[2], f[3]};
        break;
      }
      case VK_FORMAT_R32G32B32A32_SFLOAT: std::memcpy(&dst, src, 16); break;
      case VK_FORMAT_R32G32_SFLOAT: {
        float f[4] = {0.0f, 0.0f, 0.0f, 1.0f};
        std::memcpy(f, src, 8);
        dst = {f[0], f[1], f[2], f[3]};
        break;
      }
      default: {
        std::array<std::byte, 16> texel{};
        std::memcpy(texel.data(), src, a.bytes);
        dst = loadAttribute(a.format, texel.data());
      }
    }
  }
}

uint32_t fetchIndex(const BufferView& ib, VkIndexType type, uint64_t element) {
  const uint64_t size = type == VK_INDEX_TYPE_UINT16 ? 2 : 4;
  const uint64_t offset = element * size;
  if (ib.data == nullptr || offset + size > ib.size) return 0;
  if (size == 2) {
    uint16_t v;
    std::memcpy(&v, ib.data + offset, 2);
    return v;
  }
  uint32_t v;
  std::memcpy(&v, ib.data + offset, 4);
  return v;
}

void fetchIndices(const BufferView& ib, VkIndexType type, uint64_t first, uint32_t count, uint32_t* out) {
  const uint64_t size = type == VK_INDEX_TYPE_UINT16 ? 2 : 4;
  // Elements wholly inside the buffer; the rest read as 0, as in fetchIndex.
  const uint64_t inside = ib.data == nullptr ? 0 : ib.size / size;
  const uint32_t valid = first >= inside ? 0 : static_cast<uint32_t>(std::min<uint64_t>(count, inside - first));
  if (valid > 0 && size == 2) {
    const std::byte* p = ib.data + first * 2;
    for (uint32_t i = 0; i < valid; ++i) {
      uint16_t v;
      std::memcpy(&v, p + 2 * size_t{i}, 2);
      out[i] = v;
    }
  } else if (valid > 0) {
    std::memcpy(out, ib.data + first * 4, size_t{valid} * 4);
  }
  std::fill(out + valid, out + count, 0u);
}

}  // namespace softvk
