// The softvk device: creates and destroys every object, owns the queue.
//
// Threading follows Vulkan's rules: object creation and destruction may be
// called from any thread; a command buffer (and its pool) is recorded by one
// thread at a time, and separate command buffers are recorded in parallel
// (the debug callback may run on several threads at once); submissions execute in order on the device's queue thread
// while the application goes on. A Device must outlive the use of its
// handles; CommandBuffer and Queue objects that outlive it return
// ErrorDeviceLost. Destroying the Device while another thread submits is
// safe: the submission either runs to its end before anything is freed or
// returns ErrorDeviceLost.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>

#include "softvk/array_proxy.hpp"
#include "softvk/command_buffer.hpp"
#include "softvk/handle.hpp"
#include "softvk/pipeline/program.hpp"
#include "softvk/result.hpp"
#include "softvk/types.hpp"

namespace softvk {

namespace detail {
struct DeviceCore;
}

class Queue {
 public:
  Queue() = default;
  // Submits command buffers for execution in order; `fence` (optional) is
  // signaled when all of them have completed.
  [[nodiscard]] Result submit(std::span<const CommandBuffer> commandBuffers, Fence fence = {});
  [[nodiscard]] Result submit(const CommandBuffer& commandBuffer, Fence fence = {}) {
    return submit(std::span<const CommandBuffer>(&commandBuffer, 1), fence);
  }
  // Blocks until every submission so far has completed.
  [[nodiscard]] Result waitIdle();

 private:
  friend class Device;
  explicit Queue(std::shared_ptr<detail::DeviceCore> core) : core_(std::move(core)) {}
  std::shared_ptr<detail::DeviceCore> core_;
};

class Device {
 public:
  // Creates a device; returns null only when threads cannot be started.
  static std::unique_ptr<Device> create(const DeviceCreateInfo& info = {});
  ~Device();
  Device(const Device&) = delete;
  Device& operator=(const Device&) = delete;

  const DeviceProperties& properties() const;
  const DeviceLimits& limits() const { return properties().limits; }
  uint32_t workerCount() const;
  // Whether fragment stages run their AVX-512 (x86-64-v4) code (DeviceCreateInfo::avx512 and the CPU).
  bool usesAvx512() const;
  bool isFormatSupported(VkFormat format, VkFormatFeatureFlags features) const;
  Queue getQueue() const;

  // The most recent validation error of this device's calls on this thread
  // (ValidationId::None if none failed since the device was made or since
  // clearLastError). Like errno, a call that succeeds leaves it as it was:
  // check the Result first, and read lastError when it is not Success.
  ValidationError lastError() const;
  void clearLastError();

  // Device memory in use by buffers and images, in bytes.
  uint64_t memoryInUse() const;
  // The last completed submission's statistics (all zero before the first).
  SubmissionStatistics lastSubmissionStatistics() const;

  [[nodiscard]] Result createBuffer(const BufferCreateInfo& info, Buffer* buffer);
  Result destroyBuffer(Buffer buffer);
  // Buffers are host-visible and coherent; the pointer stays valid until unmapBuffer or destroy.
  [[nodiscard]] Result mapBuffer(Buffer buffer, void** data);
  Result unmapBuffer(Buffer buffer);

  [[nodiscard]] Result createImage(const ImageCreateInfo& info, Image* image);
  Result destroyImage(Image image);
  // The create-info `image` was made with (its format, extent, levels, layers and usage).
  [[nodiscard]] Result getImageCreateInfo(Image image, ImageCreateInfo* info) const;
  [[nodiscard]] Result createImageView(const ImageViewCreateInfo& info, ImageView* view);
  Result destroyImageView(ImageView view);
  [[nodiscard]] Result createSampler(const SamplerCreateInfo& info, Sampler* sampler);
  Result destroySampler(Sampler sampler);

  [[nodiscard]] Result createDescriptorSetLayout(const DescriptorSetLayoutCreateInfo& info, DescriptorSetLayout* layout);
  Result destroyDescriptorSetLayout(DescriptorSetLayout layout);
  // Writes info.setLayouts.size() sets to `sets`; on failure, none is allocated.
  [[nodiscard]] Result allocateDescriptorSets(const DescriptorSetAllocateInfo& info, DescriptorSet* sets);
  // Null handles are skipped; on failure, none is freed.
  Result freeDescriptorSets(ArrayProxy<const DescriptorSet> sets);
  [[nodiscard]] Result updateDescriptorSets(std::span<const WriteDescriptorSet> writes);
  [[nodiscard]] Result createPipelineLayout(const PipelineLayoutCreateInfo& info, PipelineLayout* layout);
  Result destroyPipelineLayout(PipelineLayout layout);

  // Creates a graphics pipeline whose stages are the functors `vs` and `fs`
  // (see softvk/pipeline/shader.hpp for what they must provide).
  template <VertexShader VS, FragmentShaderFor<VS> FS>
    requires VaryingsTemplate<VS::template Varyings>
  [[nodiscard]] Result createGraphicsPipeline(const GraphicsPipelineCreateInfo& info, VS vs, FS fs, Pipeline* pipeline) {
    return createGraphicsPipeline(info, makeShaderProgram(std::move(vs), std::move(fs)), pipeline);
  }
  [[nodiscard]] Result createGraphicsPipeline(const GraphicsPipelineCreateInfo& info, ShaderProgram program,
                                              Pipeline* pipeline);
  Result destroyPipeline(Pipeline pipeline);

  [[nodiscard]] Result createCommandPool(const CommandPoolCreateInfo& info, CommandPool* pool);
  // Destroys the pool and frees its command buffers (none may be pending).
  Result destroyCommandPool(CommandPool pool);
  // Writes info.commandBufferCount command buffers to `commandBuffers`; on
  // failure, none is allocated.
  [[nodiscard]] Result allocateCommandBuffers(const CommandBufferAllocateInfo& info, CommandBuffer* commandBuffers);
  // Frees command buffers allocated from `pool` (none may be pending; null
  // ones are skipped); on failure, none is freed. A freed CommandBuffer's
  // calls then fail with InvalidHandle.
  Result freeCommandBuffers(CommandPool pool, ArrayProxy<const CommandBuffer> commandBuffers);

  [[nodiscard]] Result createFence(const FenceCreateInfo& info, Fence* fence);
  Result destroyFence(Fence fence);
  // Unsignals the fences (none may be pending); on failure, none is reset.
  Result resetFences(ArrayProxy<const Fence> fences);
  // Success when signaled, NotReady when not yet.
  [[nodiscard]] Result getFenceStatus(Fence fence) const;
  // Waits until all the fences (waitAll) or one of them is signaled; Timeout
  // when `timeoutNs` passes first.
  [[nodiscard]] Result waitForFences(ArrayProxy<const Fence> fences, bool waitAll = true, uint64_t timeoutNs = UINT64_MAX);
  [[nodiscard]] Result waitIdle();

 private:
  explicit Device(std::shared_ptr<detail::DeviceCore> core);
  std::shared_ptr<detail::DeviceCore> core_;
};

}  // namespace softvk
