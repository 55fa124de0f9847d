// Descriptor set layouts, descriptor sets and pipeline layouts.
#include "device_core.hpp"
#include "softvk/device.hpp"

namespace softvk {

using detail::DeviceCore;

Result Device::createDescriptorSetLayout(const DescriptorSetLayoutCreateInfo& info, DescriptorSetLayout* layout) {
  constexpr std::string_view fn = "createDescriptorSetLayout";
  if (layout == nullptr) return core_->fail(ValidationId::NullPointer, fn, "layout");
  auto obj = std::make_shared<detail::DescriptorSetLayoutObject>();
  for (const DescriptorSetLayoutBinding& b : info.bindings) {
    if (b.binding >= kMaxBindingsPerSet || obj->present[b.binding] ||
        (b.descriptorType != VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER &&
         b.descriptorType != VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER)) {
      return core_->fail(ValidationId::DescriptorLayoutInvalid, fn,
                         "binding " + std::to_string(b.binding) + " of type " + detail::describe(b.descriptorType));
    }
    obj->present[b.binding] = true;
    obj->type[b.binding] = b.descriptorType;
  }
  std::lock_guard lock(core_->mutex);
  *layout = core_->setLayouts.add(std::make_unique<std::shared_ptr<const detail::DescriptorSetLayoutObject>>(obj));
  return Result::Success;
}

Result Device::destroyDescriptorSetLayout(DescriptorSetLayout layout) {
  if (!layout) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  if (core_->setLayouts.get(layout) == nullptr) {
    return core_->fail(ValidationId::InvalidHandle, "destroyDescriptorSetLayout", "layout");
  }
  core_->setLayouts.remove(layout);  // sets and pipeline layouts keep their own reference
  return Result::Success;
}

Result Device::allocateDescriptorSets(const DescriptorSetAllocateInfo& info, DescriptorSet* sets) {
  constexpr std::string_view fn = "allocateDescriptorSets";
  if (sets == nullptr && !info.setLayouts.empty()) return core_->fail(ValidationId::NullPointer, fn, "sets");
  std::lock_guard lock(core_->mutex);
  for (size_t i = 0; i < info.setLayouts.size(); ++i) {
    if (core_->setLayouts.get(info.setLayouts[i]) == nullptr) {
      return core_->fail(ValidationId::InvalidHandle, fn, "setLayouts[" + std::to_string(i) + "]");
    }
  }
  for (size_t i = 0; i < info.setLayouts.size(); ++i) {
    auto obj = std::make_unique<detail::DescriptorSetObject>();
    obj->layout = info.setLayouts[i];
    obj->layoutInfo = *core_->setLayouts.get(info.setLayouts[i]);
    sets[i] = core_->descriptorSets.add(std::move(obj));
  }
  return Result::Success;
}

Result Device::freeDescriptorSets(ArrayProxy<const DescriptorSet> sets) {
  constexpr std::string_view fn = "freeDescriptorSets";
  std::lock_guard lock(core_->mutex);
  for (size_t i = 0; i < sets.size(); ++i) {
    if (!sets[i]) continue;
    const detail::DescriptorSetObject* s = core_->descriptorSets.get(sets[i]);
    const std::string which = "sets[" + std::to_string(i) + "]";
    if (s == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, which);
    if (s->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, fn, which);
  }
  for (DescriptorSet set : sets) {
    if (set) core_->descriptorSets.remove(set);
  }
  return Result::Success;
}

Result Device::updateDescriptorSets(std::span<const WriteDescriptorSet> writes) {
  constexpr std::string_view fn = "updateDescriptorSets";
  std::lock_guard lock(core_->mutex);
  // Validate every write first, so a failing call changes nothing.
  for (size_t i = 0; i < writes.size(); ++i) {
    const WriteDescriptorSet& w = writes[i];
    const std::string where = "write " + std::to_string(i) + ", binding " + std::to_string(w.dstBinding);
    detail::DescriptorSetObject* s = core_->descriptorSets.get(w.dstSet);
    if (s == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, where + ": dstSet");
    if (s->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, fn, where + ": the set is pending");
    if (w.dstBinding >= kMaxBindingsPerSet || !s->layoutInfo->present[w.dstBinding]) {
      return core_->fail(ValidationId::DescriptorBindingOutOfRange, fn, where);
    }
    if (s->layoutInfo->type[w.dstBinding] != w.descriptorType) {
      return core_->fail(ValidationId::DescriptorTypeMismatch, fn,
                         where + ": layout type " + detail::describe(s->layoutInfo->type[w.dstBinding]) + ", write type " +
                             detail::describe(w.descriptorType));
    }
    if (w.descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER) {
      const detail::BufferObject* b = core_->buffers.get(w.bufferInfo.buffer);
      if (b == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, where + ": buffer");
      if (!(b->info.usage & VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT)) {
        return core_->fail(ValidationId::BufferUsageMissing, fn, where + ": needs UNIFORM_BUFFER usage");
      }
      const VkDeviceSize off = w.bufferInfo.offset;
      if (off % limits().minUniformBufferOffsetAlignment != 0) {
        return core_->fail(ValidationId::DescriptorOffsetAlignment, fn, where + ": offset " + std::to_string(off));
      }
      const VkDeviceSize range = w.bufferInfo.range == VK_WHOLE_SIZE ? (off < b->info.size ? b->info.size - off : 0)
                                                                      : w.bufferInfo.range;
      if (off >= b->info.size || range == 0 || range > b->info.size - off || range > limits().maxUniformBufferRange) {
        return core_->fail(ValidationId::BufferRangeOutOfBounds, fn,
                           where + ": offset " + std::to_string(off) + " range " + std::to_string(range) +
                               " in a buffer of " + std::to_string(b->info.size));
      }
    } else {
      const detail::ImageViewObject* v = core_->imageViews.get(w.imageInfo.imageView);
      if (v == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, where + ": imageView");
      if (core_->samplers.get(w.imageInfo.sampler) == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, where + ": sampler");
      const detail::ImageObject* im = core_->images.get(v->info.image);
      if (im == nullptr || !(im->info.usage & VK_IMAGE_USAGE_SAMPLED_BIT)) {
        return core_->fail(ValidationId::ImageUsageMissing, fn, where + ": the view's image needs SAMPLED usage");
      }
      const VkImageLayout l = w.imageInfo.imageLayout;
      if (l != VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL && l != VK_IMAGE_LAYOUT_GENERAL &&
          l != VK_IMAGE_LAYOUT_DEPTH_STENCIL_READ_ONLY_OPTIMAL && l != VK_IMAGE_LAYOUT_READ_ONLY_OPTIMAL &&
          l != VK_IMAGE_LAYOUT_DEPTH_READ_ONLY_OPTIMAL) {
        return core_->fail(ValidationId::ImageLayoutInvalid, fn, where + ": imageLayout " + detail::describe(l));
      }
    }
  }
  for (const WriteDescriptorSet& w : writes) {
    detail::DescriptorSlot& slot = core_->descriptorSets.get(w.dstSet)->slots[w.dstBinding];
    slot.type = w.descriptorType;
    slot.buffer = w.bufferInfo;
    slot.image = w.imageInfo;
    if (w.descriptorType == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER && slot.buffer.range == VK_WHOLE_SIZE) {
      slot.buffer.range = core_->buffers.get(w.bufferInfo.buffer)->info.size - w.bufferInfo.offset;
    }
  }
  return Result::Success;
}

Result Device::createPipelineLayout(const PipelineLayoutCreateInfo& info, PipelineLayout* layout) {
  constexpr std::string_view fn = "createPipelineLayout";
  if (layout == nullptr) return core_->fail(ValidationId::NullPointer, fn, "layout");
  if (info.setLayouts.size() > kMaxDescriptorSets || info.pushConstantSize > kMaxPushConstantBytes ||
      info.pushConstantSize % 4 != 0) {
    return core_->fail(ValidationId::PipelineLayoutInvalid, fn,
                       std::to_string(info.setLayouts.size()) + " sets, push constant size " +
                           std::to_string(info.pushConstantSize));
  }
  auto obj = std::make_shared<detail::PipelineLayoutObject>();
  std::lock_guard lock(core_->mutex);
  for (size_t i = 0; i < info.setLayouts.size(); ++i) {
    const auto* l = core_->setLayouts.get(info.setLayouts[i]);
    if (l == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, "setLayouts[" + std::to_string(i) + "]");
    obj->setLayouts.push_back(info.setLayouts[i]);
    obj->setInfo.push_back(*l);
  }
  obj->pushConstantSize = info.pushConstantSize;
  *layout = core_->pipelineLayouts.add(std::make_unique<std::shared_ptr<const detail::PipelineLayoutObject>>(obj));
  return Result::Success;
}

Result Device::destroyPipelineLayout(PipelineLayout layout) {
  if (!layout) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  if (core_->pipelineLayouts.get(layout) == nullptr) {
    return core_->fail(ValidationId::InvalidHandle, "destroyPipelineLayout", "layout");
  }
  core_->pipelineLayouts.remove(layout);  // pipelines keep their own reference
  return Result::Success;
}

}  // namespace softvk
