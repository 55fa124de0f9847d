// Object handles: small values naming an object owned by its Device, like
// Vulkan's non-dispatchable handles. A handle carries a slot index, a
// generation and its device's identity, so a handle to a destroyed object,
// or one another device made, is recognised (Result::ErrorValidation,
// ValidationId::InvalidHandle) instead of reaching freed memory or another
// object. A default-constructed handle is null (VK_NULL_HANDLE).
#pragma once

#include <cstdint>
#include <functional>

namespace softvk {

template <class Tag>
struct Handle {
  uint32_t index = 0;
  uint32_t generation = 0;  // 0: null
  uint32_t device = 0;      // the identity of the device that made it

  constexpr explicit operator bool() const { return generation != 0; }
  friend constexpr bool operator==(Handle, Handle) = default;
};

struct BufferTag;
struct ImageTag;
struct ImageViewTag;
struct SamplerTag;
struct DescriptorSetLayoutTag;
struct DescriptorSetTag;
struct PipelineLayoutTag;
struct PipelineTag;
struct CommandPoolTag;
struct CommandBufferTag;
struct FenceTag;

using Buffer = Handle<BufferTag>;
using Image = Handle<ImageTag>;
using ImageView = Handle<ImageViewTag>;
using Sampler = Handle<SamplerTag>;
using DescriptorSetLayout = Handle<DescriptorSetLayoutTag>;
using DescriptorSet = Handle<DescriptorSetTag>;
using PipelineLayout = Handle<PipelineLayoutTag>;
using Pipeline = Handle<PipelineTag>;
using CommandPool = Handle<CommandPoolTag>;
using CommandBufferHandle = Handle<CommandBufferTag>;
using Fence = Handle<FenceTag>;

}  // namespace softvk

template <class Tag>
struct std::hash<softvk::Handle<Tag>> {
  size_t operator()(softvk::Handle<Tag> h) const noexcept {
    return std::hash<uint64_t>{}(((uint64_t{h.generation} << 32) | h.index) ^ (uint64_t{h.device} * 0x9e3779b97f4a7c15ull));
  }
};
