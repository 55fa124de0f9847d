// Names of the enums and flags the validation messages print, from
// Vulkan-Hpp's vulkan_to_string.hpp (names without the VK_ prefix, e.g.
// "ColorAttachmentOptimal"), and the value in brackets.
#include <string>

#include <vulkan/vulkan.hpp>
#include <vulkan/vulkan_to_string.hpp>

#include "device_core.hpp"

namespace softvk::detail {
namespace {

template <class T> std::string withValue(const std::string& name, T value) {
  return name + " (" + std::to_string(static_cast<int64_t>(value)) + ")";
}

}  // namespace

// softvk's name for a format it supports, else Vulkan's, saying so.
std::string describeFormat(VkFormat f) {
  if (formatInfo(f).klass != FormatClass::Unsupported) return withValue(std::string(formatName(f)), f);
  return withValue(vk::to_string(static_cast<vk::Format>(f)), f) + (f == VK_FORMAT_UNDEFINED ? "" : ", not supported");
}

std::string describe(VkImageLayout v) { return withValue(vk::to_string(static_cast<vk::ImageLayout>(v)), v); }
std::string describe(VkPrimitiveTopology v) { return withValue(vk::to_string(static_cast<vk::PrimitiveTopology>(v)), v); }
std::string describe(VkPolygonMode v) { return withValue(vk::to_string(static_cast<vk::PolygonMode>(v)), v); }
std::string describe(VkDynamicState v) { return withValue(vk::to_string(static_cast<vk::DynamicState>(v)), v); }
std::string describe(VkIndexType v) { return withValue(vk::to_string(static_cast<vk::IndexType>(v)), v); }
std::string describe(VkDescriptorType v) { return withValue(vk::to_string(static_cast<vk::DescriptorType>(v)), v); }
std::string describeCullMode(VkCullModeFlags v) { return withValue(vk::to_string(vk::CullModeFlags(v)), v); }
std::string describeAspects(VkImageAspectFlags v) { return withValue(vk::to_string(vk::ImageAspectFlags(v)), v); }
std::string describeBufferUsage(VkBufferUsageFlags v) { return withValue(vk::to_string(vk::BufferUsageFlags(v)), v); }
std::string describeImageUsage(VkImageUsageFlags v) { return withValue(vk::to_string(vk::ImageUsageFlags(v)), v); }

std::string describe(CommandBufferState s) {
  switch (s) {
    case CommandBufferState::Initial: return "initial";
    case CommandBufferState::Recording: return "recording";
    case CommandBufferState::Executable: return "executable";
    case CommandBufferState::Pending: return "pending";
    case CommandBufferState::Invalid: return "invalid";
  }
  return withValue("unknown state", static_cast<int>(s));
}

}  // namespace softvk::detail
