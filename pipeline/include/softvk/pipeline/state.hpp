// Fixed-function state of a graphics pipeline, as the stages consume it.
//
// It is built from Vulkan's own structs (VkPipelineColorBlendAttachmentState,
// VkStencilOpState, VkVertexInputAttributeDescription, ...) so that a
// pipeline's create-info maps one to one onto Vulkan's. icd/ validates the
// create-info and normalizes it into this form: fields that the active state
// never reads are zeroed, so equal behaviour gives equal state.
#pragma once

#include <array>
#include <cstdint>

#include <vulkan/vulkan_core.h>

namespace softvk {

inline constexpr uint32_t kMaxColorAttachments = 8;
inline constexpr uint32_t kMaxVertexBindings = 16;
inline constexpr uint32_t kMaxVertexAttributes = 16;
inline constexpr uint32_t kMaxDescriptorSets = 4;
inline constexpr uint32_t kMaxBindingsPerSet = 16;
inline constexpr uint32_t kMaxPushConstantBytes = 256;
inline constexpr uint32_t kMaxVaryingFloats = 64;
inline constexpr uint32_t kMaxMipLevels = 15;  // log2(16384) + 1

// How a line is rasterized (VkLineRasterizationModeEXT's useful subset).
enum class LineMode : uint8_t { Rectangular, Bresenham };

// How a sampler computes the level of detail from ρ² (a softvk extension of
// the sampler create-info; Vulkan allows either, mipmapPrecisionBits aside).
// Exact: λ = ½·log2(ρ²) by the C library. FastLog2: λ = ½·(e + m − 1) for
// ρ² = m·2^e with m in [1,2), a piecewise-linear log2 exact at powers of two
// and at most 0.043 off in λ; lavapipe's LOD, and cheaper.
enum class LodPrecision : uint8_t { Exact, FastLog2 };

struct VertexInputState {
  uint32_t bindingCount = 0;
  std::array<VkVertexInputBindingDescription, kMaxVertexBindings> bindings{};
  uint32_t attributeCount = 0;
  std::array<VkVertexInputAttributeDescription, kMaxVertexAttributes> attributes{};
};

struct InputAssemblyState {
  VkPrimitiveTopology topology = VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  bool primitiveRestartEnable = false;
};

struct RasterizationState {
  bool depthClampEnable = false;
  bool rasterizerDiscardEnable = false;
  VkPolygonMode polygonMode = VK_POLYGON_MODE_FILL;
  VkCullModeFlags cullMode = VK_CULL_MODE_NONE;
  VkFrontFace frontFace = VK_FRONT_FACE_COUNTER_CLOCKWISE;
  bool depthBiasEnable = false;
  float depthBiasConstantFactor = 0.0f;
  float depthBiasClamp = 0.0f;
  float depthBiasSlopeFactor = 0.0f;
  float lineWidth = 1.0f;
  LineMode lineMode = LineMode::Rectangular;
};

struct DepthStencilState {
  bool depthTestEnable = false;
  bool depthWriteEnable = false;
  VkCompareOp depthCompareOp = VK_COMPARE_OP_LESS;
  bool stencilTestEnable = false;
  VkStencilOpState front{};
  VkStencilOpState back{};
};

struct ColorBlendState {
  uint32_t attachmentCount = 0;
  std::array<VkPipelineColorBlendAttachmentState, kMaxColorAttachments> attachments{};
  std::array<float, 4> blendConstants{};
};

// Values that a pipeline may declare dynamic; the command buffer supplies them.
struct DynamicValues {
  VkViewport viewport{};
  VkRect2D scissor{};
  float depthBiasConstantFactor = 0.0f;
  float depthBiasClamp = 0.0f;
  float depthBiasSlopeFactor = 0.0f;
  float lineWidth = 1.0f;
  std::array<float, 4> blendConstants{};
  uint32_t stencilReference[2] = {0, 0};  // front, back
  uint32_t stencilCompareMask[2] = {0xff, 0xff};
  uint32_t stencilWriteMask[2] = {0xff, 0xff};
};

}  // namespace softvk
