// The device's shared state: object tables, memory accounting, validation
// reporting and the queue. Device, Queue and CommandBuffer all point at one
// DeviceCore; when the Device goes, the core is marked lost and every later
// call through a surviving Queue or CommandBuffer returns ErrorDeviceLost.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <list>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <vector>

#include "commands.hpp"
#include "object_table.hpp"
#include "softvk/command_buffer.hpp"
#include "softvk/pipeline/draw.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/sampler.hpp"
#include "softvk/result.hpp"
#include "softvk/types.hpp"

namespace softvk::detail {

// Storage aligned for any texel or uniform block.
struct AlignedStorage {
  struct Free { void operator()(std::byte* p) const { ::operator delete[](p, std::align_val_t{64}); } };
  std::unique_ptr<std::byte[], Free> bytes;
  size_t size = 0;
  bool allocate(size_t n);
};

struct BufferObject {
  BufferCreateInfo info;
  AlignedStorage storage;
  uint32_t pendingUses = 0;
  bool mapped = false;
};

struct ImageObject {
  ImageCreateInfo info;
  const FormatInfo* format = nullptr;
  AlignedStorage storage;
  std::vector<size_t> levelOffset;  // per mip level: offset of layer 0
  std::vector<size_t> layerSize;    // per mip level: bytes per layer
  std::vector<VkImageLayout> layouts;  // per (level, layer), as the submitted work leaves it
  uint32_t pendingUses = 0;
  uint64_t contentVersion = 0;  // advanced by every command that may write the texels (queue thread)

  uint32_t width(uint32_t level) const { return std::max(1u, info.extent.width >> level); }
  uint32_t height(uint32_t level) const { return std::max(1u, info.extent.height >> level); }
  size_t rowPitch(uint32_t level) const { return size_t{width(level)} * format->texelBytes; }
  std::byte* texels(uint32_t level, uint32_t layer) const {
    return storage.bytes.get() + levelOffset[level] + layer * layerSize[level];
  }
  VkImageLayout& layout(uint32_t level, uint32_t layer) { return layouts[size_t{level} * info.arrayLayers + layer]; }
};

struct ImageViewObject {
  ImageViewCreateInfo info;  // normalized: format and aspect filled in, counts resolved
  TextureView texture;       // what a sampler reads
  uint32_t pendingUses = 0;
  // The float copy the vectorized sampler reads (DecodedTexels), made on
  // the queue thread when a draw samples the view with a filter that uses
  // it, and made again once the image's contentVersion has moved on.
  DecodedTexels decoded;
  uint64_t decodedVersion = UINT64_MAX;
};

struct SamplerObject {
  SamplerState state;
  uint32_t pendingUses = 0;
};

struct DescriptorSetLayoutObject {
  std::array<bool, kMaxBindingsPerSet> present{};
  std::array<VkDescriptorType, kMaxBindingsPerSet> type{};
};

struct DescriptorSlot {
  VkDescriptorType type = VK_DESCRIPTOR_TYPE_MAX_ENUM;  // MAX_ENUM: never written
  DescriptorBufferInfo buffer;
  DescriptorImageInfo image;
};

struct DescriptorSetObject {
  DescriptorSetLayout layout;
  std::shared_ptr<const DescriptorSetLayoutObject> layoutInfo;  // kept alive with the set
  std::array<DescriptorSlot, kMaxBindingsPerSet> slots{};
  uint32_t pendingUses = 0;
};

struct PipelineLayoutObject {
  std::vector<DescriptorSetLayout> setLayouts;
  std::vector<std::shared_ptr<const DescriptorSetLayoutObject>> setInfo;
  uint32_t pushConstantSize = 0;
  uint32_t pendingUses = 0;
};

struct PipelineObject {
  GraphicsState state;
  ShaderProgram program;
  PipelineRenderingInfo rendering;
  PipelineLayout layout;
  std::shared_ptr<const PipelineLayoutObject> layoutInfo;
  uint32_t pendingUses = 0;
};

// What recording has established so far, for record-time validation.
struct RecordState {
  bool rendering = false;
  uint32_t colorCount = 0;
  std::array<VkFormat, kMaxColorAttachments> colorFormats{};
  VkFormat depthFormat = VK_FORMAT_UNDEFINED;
  VkFormat stencilFormat = VK_FORMAT_UNDEFINED;
  Pipeline pipeline;
  uint32_t dynamicSet = 0;  // DynamicStateBit mask
  uint32_t vertexBuffersBound = 0;
  bool indexBufferBound = false;
  std::array<DescriptorSet, kMaxDescriptorSets> sets{};
  std::array<DescriptorSetLayout, kMaxDescriptorSets> setLayouts{};
};

struct CommandPoolObject {
  std::vector<CommandBufferHandle> buffers;
};

struct CommandBufferObject {
  CommandPool pool;
  CommandBufferState state = CommandBufferState::Initial;
  bool oneTimeSubmit = false;
  std::vector<Command> commands;
  ValidationError firstError;
  RecordState record;
};

struct FenceObject {
  bool signaled = false;
  uint32_t pendingSubmissions = 0;
};

// Everything one submission keeps alive while it is pending.
struct References {
  std::vector<Buffer> buffers;
  std::vector<Image> images;
  std::vector<ImageView> views;
  std::vector<Sampler> samplers;
  std::vector<DescriptorSet> sets;
  std::vector<Pipeline> pipelines;
};

struct Submission {
  std::vector<CommandBufferHandle> commandBuffers;
  Fence fence;
  References refs;

  // Empties the vectors and keeps their capacity, for reuse.
  void clear() {
    commandBuffers.clear();
    fence = {};
    refs.buffers.clear();
    refs.images.clear();
    refs.views.clear();
    refs.samplers.clear();
    refs.sets.clear();
    refs.pipelines.clear();
  }
};

// A process-wide counter of devices (DeviceCore::deviceId).
inline uint32_t nextDeviceId() {
  static std::atomic<uint32_t> next{1};
  return next.fetch_add(1, std::memory_order_relaxed);
}

struct DeviceCore {
  explicit DeviceCore(const DeviceCreateInfo& info);
  ~DeviceCore();

  // Records a validation error for this thread and the debug callback.
  Result fail(ValidationId id, std::string_view entryPoint, const std::string& details,
              Result result = Result::ErrorValidation);
  Result lost(std::string_view entryPoint);

  bool reserveMemory(uint64_t bytes);  // under mutex
  void releaseMemory(uint64_t bytes);  // under mutex

  // Validates and queues a submission (called by Queue::submit).
  Result submit(std::span<const CommandBuffer> cbs, Fence fence);
  Result waitIdle();
  void queueLoop();
  void execute(const Submission& s);
  void retire(Submission& s);

  DeviceCreateInfo createInfo;
  DeviceProperties properties;
  bool deviceLost = false;
  std::string lostReason;  // what lost() reports: destroyed, out of memory, over the submit timeout

  // Guards everything below except the renderer. Recording calls hold it
  // shared (they read the object tables and write only their own command
  // buffer, which the application synchronizes, as Vulkan's external
  // synchronization rules say); everything else holds it exclusively.
  mutable std::shared_mutex mutex;
  std::condition_variable_any queueWake;
  std::condition_variable_any queueDone;  // a submission retired
  uint64_t memoryInUse = 0;
  SubmissionStatistics lastStatistics;  // the last retired submission's

  // Every device's own identity, carried by its handles (from 1; never reused in a process).
  const uint32_t deviceId = nextDeviceId();
  ObjectTable<BufferTag, BufferObject> buffers{deviceId};
  ObjectTable<ImageTag, ImageObject> images{deviceId};
  ObjectTable<ImageViewTag, ImageViewObject> imageViews{deviceId};
  ObjectTable<SamplerTag, SamplerObject> samplers{deviceId};
  ObjectTable<DescriptorSetLayoutTag, std::shared_ptr<const DescriptorSetLayoutObject>> setLayouts{deviceId};
  ObjectTable<DescriptorSetTag, DescriptorSetObject> descriptorSets{deviceId};
  ObjectTable<PipelineLayoutTag, std::shared_ptr<const PipelineLayoutObject>> pipelineLayouts{deviceId};
  ObjectTable<PipelineTag, PipelineObject> pipelines{deviceId};
  ObjectTable<CommandPoolTag, CommandPoolObject> commandPools{deviceId};
  ObjectTable<CommandBufferTag, CommandBufferObject> commandBuffers{deviceId};
  ObjectTable<FenceTag, FenceObject> fences{deviceId};

  // Waiting or executing (front). A list, so the queue thread's reference to
  // the front survives submits, and so nodes move between `queue` and
  // `spareSubmissions` without allocating: in steady state a submit
  // allocates nothing (the nodes and their vectors are reused).
  std::list<Submission> queue;
  std::list<Submission> spareSubmissions;
  // Submit-time layout simulation, reused across submits: the images a
  // submission touches and their simulated layouts (SubmitCheck uses the
  // first entries and keeps the rest for their capacity).
  std::vector<std::pair<Image, std::vector<VkImageLayout>>> layoutScratch;
  bool stopping = false;
  uint64_t submitted = 0, retired = 0;

  Renderer renderer;  // used by the queue thread only
  std::thread queueThread;
};

// Helpers shared by the object files.
std::string describeFormat(VkFormat f);
// Enum and flag names for messages (names.cpp): "ColorAttachmentOptimal (2)".
std::string describe(VkImageLayout v);
std::string describe(VkPrimitiveTopology v);
std::string describe(VkPolygonMode v);
std::string describe(VkDynamicState v);
std::string describe(VkDescriptorType v);
std::string describe(VkIndexType v);
std::string describe(CommandBufferState s);
std::string describeCullMode(VkCullModeFlags v);
std::string describeAspects(VkImageAspectFlags v);
std::string describeBufferUsage(VkBufferUsageFlags v);
std::string describeImageUsage(VkImageUsageFlags v);
uint32_t mipLevelsFor(VkExtent2D e);

}  // namespace softvk::detail
