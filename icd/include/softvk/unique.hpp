// Optional owners of softvk handles, in the manner of Vulkan-Hpp's
// vk::UniqueHandle: a UniqueBuffer destroys its buffer when it goes out of
// scope, moves but does not copy, and gives the handle up with release().
// The device must outlive its owners.
//
//   Buffer buffer;
//   if (device.createBuffer(info, &buffer) != Result::Success) ...;
//   UniqueBuffer owned(device, buffer);   // destroyed at the end of the scope
#pragma once

#include <utility>

#include "softvk/device.hpp"

namespace softvk {

namespace detail {
inline Result destroyHandle(Device& d, Buffer h) { return d.destroyBuffer(h); }
inline Result destroyHandle(Device& d, Image h) { return d.destroyImage(h); }
inline Result destroyHandle(Device& d, ImageView h) { return d.destroyImageView(h); }
inline Result destroyHandle(Device& d, Sampler h) { return d.destroySampler(h); }
inline Result destroyHandle(Device& d, DescriptorSetLayout h) { return d.destroyDescriptorSetLayout(h); }
inline Result destroyHandle(Device& d, DescriptorSet h) { return d.freeDescriptorSets(h); }
inline Result destroyHandle(Device& d, PipelineLayout h) { return d.destroyPipelineLayout(h); }
inline Result destroyHandle(Device& d, Pipeline h) { return d.destroyPipeline(h); }
inline Result destroyHandle(Device& d, CommandPool h) { return d.destroyCommandPool(h); }
inline Result destroyHandle(Device& d, Fence h) { return d.destroyFence(h); }
}  // namespace detail

template <class H>
class UniqueHandle {
 public:
  UniqueHandle() = default;
  UniqueHandle(Device& device, H handle) : device_(&device), handle_(handle) {}
  ~UniqueHandle() { reset(); }
  UniqueHandle(const UniqueHandle&) = delete;
  UniqueHandle& operator=(const UniqueHandle&) = delete;
  UniqueHandle(UniqueHandle&& other) noexcept : device_(other.device_), handle_(other.release()) {}
  UniqueHandle& operator=(UniqueHandle&& other) noexcept {
    if (this != &other) {
      reset();
      device_ = other.device_;
      handle_ = other.release();
    }
    return *this;
  }

  H get() const { return handle_; }
  H operator*() const { return handle_; }
  explicit operator bool() const { return static_cast<bool>(handle_); }
  // Gives the handle up without destroying it.
  H release() { return std::exchange(handle_, H{}); }
  // Destroys the handle it owns (if any) and owns `handle` instead; returns
  // what the destroy call returned (ObjectInUse while a submission uses it,
  // in which case the object stays alive and is no longer owned).
  Result reset(H handle = {}) {
    const H old = std::exchange(handle_, handle);
    return old && device_ != nullptr ? detail::destroyHandle(*device_, old) : Result::Success;
  }

 private:
  Device* device_ = nullptr;
  H handle_{};
};

using UniqueBuffer = UniqueHandle<Buffer>;
using UniqueImage = UniqueHandle<Image>;
using UniqueImageView = UniqueHandle<ImageView>;
using UniqueSampler = UniqueHandle<Sampler>;
using UniqueDescriptorSetLayout = UniqueHandle<DescriptorSetLayout>;
using UniqueDescriptorSet = UniqueHandle<DescriptorSet>;
using UniquePipelineLayout = UniqueHandle<PipelineLayout>;
using UniquePipeline = UniqueHandle<Pipeline>;
using UniqueCommandPool = UniqueHandle<CommandPool>;
using UniqueFence = UniqueHandle<Fence>;

}  // namespace softvk
