// Create-info and parameter structs of the softvk API. They mirror Vulkan's
// (and embed Vulkan's own structs and enums where those fit), minus the
// sType/pNext chains. Zero-initialized fields are valid defaults wherever
// Vulkan's are.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <vector>

#include <vulkan/vulkan_core.h>

#include "softvk/handle.hpp"
#include "softvk/pipeline/state.hpp"

namespace softvk {

// ------------------------------------------------------------------ device --

struct DeviceLimits {
  uint32_t maxImageDimension2D = 16384;
  uint32_t maxImageArrayLayers = 2048;
  uint32_t maxFramebufferWidth = 16384;
  uint32_t maxFramebufferHeight = 16384;
  uint32_t maxColorAttachments = kMaxColorAttachments;
  uint32_t maxViewportDimensions[2] = {16384, 16384};
  float viewportBoundsRange[2] = {-32768.0f, 32768.0f};
  uint32_t subPixelPrecisionBits = 8;
  uint32_t subTexelPrecisionBits = 8;
  uint32_t mipmapPrecisionBits = 8;
  uint32_t viewportSubPixelBits = 0;
  uint32_t maxVertexInputBindings = kMaxVertexBindings;
  uint32_t maxVertexInputAttributes = kMaxVertexAttributes;
  uint32_t maxVertexInputBindingStride = 2048;
  uint32_t maxVertexOutputComponents = kMaxVaryingFloats;
  uint32_t maxBoundDescriptorSets = kMaxDescriptorSets;
  uint32_t maxDescriptorSetBindings = kMaxBindingsPerSet;  // bindings 0..N-1 per set
  uint32_t maxPushConstantsSize = kMaxPushConstantBytes;
  uint64_t minUniformBufferOffsetAlignment = 16;
  uint32_t maxUniformBufferRange = 65536;
  uint64_t maxBufferSize = uint64_t{1} << 32;
  uint32_t maxDrawIndexedIndexValue = 0xffffffffu;
  uint32_t maxDrawCount = 1u << 24;      // vertices or indices per draw (softvk's bound)
  uint32_t maxInstanceCount = 1u << 24;  // instances per draw (softvk's bound)
  uint32_t maxDrawInvocations = 1u << 26;  // vertex or index count × instance count per draw (softvk's bound)
  float maxSamplerLodBias = 16.0f;
  float lineWidthRange[2] = {1.0f, 255.0f};
  float lineWidthGranularity = 0.0078125f;
  float pointSizeRange[2] = {0.0f, 255.0f};
  float pointSizeGranularity = 0.125f;
  bool strictLines = true;
  bool standardSampleLocations = true;
};

struct DeviceProperties {
  uint32_t apiVersion = VK_MAKE_API_VERSION(0, 1, 3, 0);
  uint32_t driverVersion = VK_MAKE_API_VERSION(0, 0, 1, 0);
  uint32_t vendorID = 0;  // softvk is not a PCI device
  uint32_t deviceID = 0;
  VkPhysicalDeviceType deviceType = VK_PHYSICAL_DEVICE_TYPE_CPU;
  const char* deviceName = "softvk";
  const char* driverName = "softvk";
  DeviceLimits limits;
};

struct ValidationError;
using DebugCallback = std::function<void(const ValidationError&)>;

struct DeviceCreateInfo {
  uint32_t workerCount = 0;      // rendering threads: the queue thread and workerCount - 1 more; 0 or 1 = synchronous on the queue thread
  uint64_t memoryBudget = 0;     // bytes of buffer and image memory; 0 = no limit but maxBufferSize
  DebugCallback debugCallback;   // called with every validation error, if set
  // Fragment stages run code compiled for x86-64-v4 (AVX-512) on a CPU
  // that has it; false keeps the build's own target (x86-64-v3 by
  // default). The images are the same bit for bit.
  bool avx512 = true;
  // A submission that runs longer than this many milliseconds is abandoned
  // and the device is lost (as a GPU's watchdog does): waitForFences, submit
  // and waitIdle then return ErrorDeviceLost, and lastError() says why. 0:
  // no limit.
  uint64_t submitTimeoutMs = 0;
};

// What the last completed submission did, a softvk extension (as Vulkan's
// pipeline-statistics and timestamp queries, without the query pool):
// vertices shaded, primitives assembled and set up (after clipping and
// culling), 2x2 fragment quads shaded, and the milliseconds spent in the
// front end (vertex stage, clipping, set-up, binning), in the back end
// (rasterization, fragment stage, blending) and in all.
struct SubmissionStatistics {
  uint64_t verticesShaded = 0, primitivesAssembled = 0, primitivesSetUp = 0, quadsShaded = 0;
  double frontEndMs = 0, backEndMs = 0, totalMs = 0;
};

// ---------------------------------------------------------------- resources -

struct BufferCreateInfo {
  VkDeviceSize size = 0;
  VkBufferUsageFlags usage = 0;
};

struct ImageCreateInfo {
  VkFormat format = VK_FORMAT_UNDEFINED;
  VkExtent2D extent{};
  uint32_t mipLevels = 1;
  uint32_t arrayLayers = 1;
  VkImageUsageFlags usage = 0;
};

struct ImageViewCreateInfo {
  Image image;
  VkImageViewType viewType = VK_IMAGE_VIEW_TYPE_2D;
  VkFormat format = VK_FORMAT_UNDEFINED;  // UNDEFINED: the image's format
  VkImageSubresourceRange subresourceRange{0, 0, 1, 0, 1};  // aspect 0: deduced from the format
};

struct SamplerCreateInfo {
  VkFilter magFilter = VK_FILTER_NEAREST;
  VkFilter minFilter = VK_FILTER_NEAREST;
  VkSamplerMipmapMode mipmapMode = VK_SAMPLER_MIPMAP_MODE_NEAREST;
  VkSamplerAddressMode addressModeU = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  VkSamplerAddressMode addressModeV = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  VkSamplerAddressMode addressModeW = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  float mipLodBias = 0.0f;
  bool compareEnable = false;
  VkCompareOp compareOp = VK_COMPARE_OP_NEVER;
  float minLod = 0.0f;
  float maxLod = VK_LOD_CLAMP_NONE;
  VkBorderColor borderColor = VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK;
  LodPrecision lodPrecision = LodPrecision::Exact;  // softvk extension (pipeline/state.hpp)
};
// The pipeline's sampler state for `info` (every field the sampler reads;
// addressModeW has no effect on 2D images). Include
// softvk/pipeline/sampler.hpp to call it.
struct SamplerState;
SamplerState samplerState(const SamplerCreateInfo& info);

// ------------------------------------------------------------- descriptors --

struct DescriptorSetLayoutBinding {
  uint32_t binding = 0;
  VkDescriptorType descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;  // or COMBINED_IMAGE_SAMPLER
  VkShaderStageFlags stageFlags = VK_SHADER_STAGE_ALL_GRAPHICS;
};

struct DescriptorSetLayoutCreateInfo {
  std::vector<DescriptorSetLayoutBinding> bindings;
};

// vkAllocateDescriptorSets: one set per layout (softvk has no descriptor
// pools; sets come from the device).
struct DescriptorSetAllocateInfo {
  std::vector<DescriptorSetLayout> setLayouts;
};

struct PipelineLayoutCreateInfo {
  std::vector<DescriptorSetLayout> setLayouts;
  uint32_t pushConstantSize = 0;  // one range [0, size) visible to all stages
};

struct DescriptorBufferInfo {
  Buffer buffer;
  VkDeviceSize offset = 0;
  VkDeviceSize range = VK_WHOLE_SIZE;
};

struct DescriptorImageInfo {
  Sampler sampler;
  ImageView imageView;
  VkImageLayout imageLayout = VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL;
};

struct WriteDescriptorSet {
  DescriptorSet dstSet;
  uint32_t dstBinding = 0;
  VkDescriptorType descriptorType = VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER;
  DescriptorBufferInfo bufferInfo;  // for UNIFORM_BUFFER
  DescriptorImageInfo imageInfo;    // for COMBINED_IMAGE_SAMPLER
};

// ---------------------------------------------------------------- pipelines -

// VkPipelineRenderingCreateInfo: the attachment formats the pipeline renders to.
struct PipelineRenderingInfo {
  std::vector<VkFormat> colorAttachmentFormats;
  VkFormat depthAttachmentFormat = VK_FORMAT_UNDEFINED;
  VkFormat stencilAttachmentFormat = VK_FORMAT_UNDEFINED;
};

struct GraphicsPipelineCreateInfo {
  std::vector<VkVertexInputBindingDescription> vertexBindings;
  std::vector<VkVertexInputAttributeDescription> vertexAttributes;
  InputAssemblyState inputAssembly;
  RasterizationState rasterization;
  DepthStencilState depthStencil;
  // One per colour attachment; when empty, every attachment gets blending off
  // and the full write mask.
  std::vector<VkPipelineColorBlendAttachmentState> colorBlendAttachments;
  std::array<float, 4> blendConstants{};
  VkViewport viewport{};  // used when VIEWPORT is not dynamic
  VkRect2D scissor{};     // used when SCISSOR is not dynamic
  std::vector<VkDynamicState> dynamicStates = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR};
  PipelineRenderingInfo rendering;
  PipelineLayout layout;
};

// ------------------------------------------------ commands and fences --

struct CommandPoolCreateInfo {
  VkCommandPoolCreateFlags flags = 0;  // accepted; softvk's pools behave the same with any
};

struct CommandBufferAllocateInfo {
  CommandPool commandPool;
  uint32_t commandBufferCount = 1;
};

struct FenceCreateInfo {
  VkFenceCreateFlags flags = 0;  // VK_FENCE_CREATE_SIGNALED_BIT: created signaled
};

// ---------------------------------------------------------------- rendering -

struct RenderingAttachmentInfo {
  ImageView imageView;  // null: unused
  // The layout the image is in while rendering. UNDEFINED (the default,
  // where Vulkan requires a layout): COLOR_ATTACHMENT_OPTIMAL for a colour
  // attachment, DEPTH_STENCIL_ATTACHMENT_OPTIMAL for depth and stencil.
  VkImageLayout imageLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkAttachmentLoadOp loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  VkAttachmentStoreOp storeOp = VK_ATTACHMENT_STORE_OP_STORE;
  VkClearValue clearValue{};
};

struct RenderingInfo {
  VkRect2D renderArea{};
  std::vector<RenderingAttachmentInfo> colorAttachments;
  RenderingAttachmentInfo depthAttachment;    // imageLayout: DEPTH_STENCIL_ATTACHMENT_OPTIMAL etc.
  RenderingAttachmentInfo stencilAttachment;  // must name the depth view when both are used
};

struct ImageMemoryBarrier {
  Image image;
  VkImageLayout oldLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  VkImageLayout newLayout = VK_IMAGE_LAYOUT_GENERAL;
  VkImageSubresourceRange subresourceRange{0, 0, VK_REMAINING_MIP_LEVELS, 0, VK_REMAINING_ARRAY_LAYERS};
};

}  // namespace softvk
