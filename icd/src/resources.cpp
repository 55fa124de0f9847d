// Buffers, images, image views and samplers.
#include <cmath>

#include "device_core.hpp"
#include "softvk/device.hpp"

namespace softvk {

using detail::DeviceCore;

namespace {

constexpr VkBufferUsageFlags kSupportedBufferUsage =
    VK_BUFFER_USAGE_TRANSFER_SRC_BIT | VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT |
    VK_BUFFER_USAGE_INDEX_BUFFER_BIT | VK_BUFFER_USAGE_VERTEX_BUFFER_BIT;
constexpr VkImageUsageFlags kSupportedImageUsage = VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT |
                                                   VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT |
                                                   VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT;

VkImageAspectFlags aspectsOf(const FormatInfo& f) {
  VkImageAspectFlags a = 0;
  if (f.hasDepth) a |= VK_IMAGE_ASPECT_DEPTH_BIT;
  if (f.hasStencil) a |= VK_IMAGE_ASPECT_STENCIL_BIT;
  return a == 0 ? VkImageAspectFlags{VK_IMAGE_ASPECT_COLOR_BIT} : a;
}

// Reserves `bytes` of the device budget and allocates zeroed storage for them.
Result allocateDeviceMemory(DeviceCore& core, uint64_t bytes, detail::AlignedStorage& storage, std::string_view fn) {
  {
    std::lock_guard lock(core.mutex);
    if (!core.reserveMemory(bytes)) {
      return core.fail(ValidationId::OutOfDeviceMemory, fn,
                       std::to_string(bytes) + " bytes requested, " + std::to_string(core.memoryInUse) + " of " +
                           std::to_string(core.createInfo.memoryBudget) + " in use",
                       Result::ErrorOutOfDeviceMemory);
    }
  }
  if (!storage.allocate(bytes)) {
    std::lock_guard lock(core.mutex);
    core.releaseMemory(bytes);
    return core.fail(ValidationId::OutOfDeviceMemory, fn, "host allocation failed", Result::ErrorOutOfHostMemory);
  }
  std::memset(storage.bytes.get(), 0, bytes);
  return Result::Success;
}

bool validFilter(VkFilter f) { return f == VK_FILTER_NEAREST || f == VK_FILTER_LINEAR; }
bool validAddress(VkSamplerAddressMode m) { return m >= VK_SAMPLER_ADDRESS_MODE_REPEAT && m <= VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER; }

}  // namespace

// ---------------------------------------------------------------- buffers --

Result Device::createBuffer(const BufferCreateInfo& info, Buffer* buffer) {
  constexpr std::string_view fn = "createBuffer";
  if (buffer == nullptr) return core_->fail(ValidationId::NullPointer, fn, "buffer");
  if (info.size == 0) return core_->fail(ValidationId::BufferSizeZero, fn, "size = 0");
  if (info.size > limits().maxBufferSize) {
    return core_->fail(ValidationId::DeviceLimitExceeded, fn,
                       "size = " + std::to_string(info.size) + " > maxBufferSize = " + std::to_string(limits().maxBufferSize));
  }
  if ((info.usage & ~kSupportedBufferUsage) != 0 || info.usage == 0) {
    return core_->fail(ValidationId::BufferUsageMissing, fn, "usage = " + detail::describeBufferUsage(info.usage) + " is empty or unsupported");
  }
  auto obj = std::make_unique<detail::BufferObject>();
  obj->info = info;
  if (Result r = allocateDeviceMemory(*core_, info.size, obj->storage, fn); r != Result::Success) return r;
  std::lock_guard lock(core_->mutex);
  *buffer = core_->buffers.add(std::move(obj));
  return Result::Success;
}

Result Device::destroyBuffer(Buffer buffer) {
  if (!buffer) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::unique_ptr<detail::BufferObject> dead;
  std::lock_guard lock(core_->mutex);
  detail::BufferObject* b = core_->buffers.get(buffer);
  if (b == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyBuffer", "buffer");
  if (b->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, "destroyBuffer", "buffer");
  core_->releaseMemory(b->info.size);
  dead = core_->buffers.remove(buffer);
  return Result::Success;
}

Result Device::mapBuffer(Buffer buffer, void** data) {
  if (data == nullptr) return core_->fail(ValidationId::NullPointer, "mapBuffer", "data");
  std::lock_guard lock(core_->mutex);
  detail::BufferObject* b = core_->buffers.get(buffer);
  if (b == nullptr) return core_->fail(ValidationId::InvalidHandle, "mapBuffer", "buffer");
  b->mapped = true;
  *data = b->storage.bytes.get();
  return Result::Success;
}

Result Device::unmapBuffer(Buffer buffer) {
  std::lock_guard lock(core_->mutex);
  detail::BufferObject* b = core_->buffers.get(buffer);
  if (b == nullptr) return core_->fail(ValidationId::InvalidHandle, "unmapBuffer", "buffer");
  if (!b->mapped) return core_->fail(ValidationId::BufferNotMapped, "unmapBuffer", "");
  b->mapped = false;
  return Result::Success;
}

// ----------------------------------------------------------------- images --

Result Device::createImage(const ImageCreateInfo& info, Image* image) {
  constexpr std::string_view fn = "createImage";
  if (image == nullptr) return core_->fail(ValidationId::NullPointer, fn, "image");
  const FormatInfo& f = formatInfo(info.format);
  if (f.klass != FormatClass::Color && f.klass != FormatClass::Depth && f.klass != FormatClass::DepthStencil) {
    return core_->fail(ValidationId::ImageFormatUnsupported, fn, "format " + detail::describeFormat(info.format));
  }
  const uint32_t maxDim = limits().maxImageDimension2D;
  if (info.extent.width == 0 || info.extent.height == 0 || info.extent.width > maxDim || info.extent.height > maxDim) {
    return core_->fail(ValidationId::ImageExtentInvalid, fn,
                       "extent " + std::to_string(info.extent.width) + "x" + std::to_string(info.extent.height) +
                           ", maxImageDimension2D = " + std::to_string(maxDim));
  }
  if (info.mipLevels == 0 || info.mipLevels > detail::mipLevelsFor(info.extent)) {
    return core_->fail(ValidationId::ImageMipLevelsInvalid, fn,
                       "mipLevels = " + std::to_string(info.mipLevels) + ", at most " +
                           std::to_string(detail::mipLevelsFor(info.extent)));
  }
  if (info.arrayLayers == 0 || info.arrayLayers > limits().maxImageArrayLayers) {
    return core_->fail(ValidationId::ImageArrayLayersInvalid, fn, "arrayLayers = " + std::to_string(info.arrayLayers));
  }
  const bool colorUse = (info.usage & VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT) != 0;
  const bool depthUse = (info.usage & VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT) != 0;
  if (info.usage == 0 || (info.usage & ~kSupportedImageUsage) != 0 || (colorUse && f.klass != FormatClass::Color) ||
      (depthUse && !f.hasDepth) || ((colorUse || depthUse) && !f.renderable)) {
    return core_->fail(ValidationId::ImageUsageInvalid, fn,
                       "usage = " + detail::describeImageUsage(info.usage) + " with format " + detail::describeFormat(info.format));
  }
  auto obj = std::make_unique<detail::ImageObject>();
  obj->info = info;
  obj->format = &f;
  size_t total = 0;
  for (uint32_t l = 0; l < info.mipLevels; ++l) {
    obj->levelOffset.push_back(total);
    const size_t layer = obj->rowPitch(l) * obj->height(l);
    obj->layerSize.push_back(layer);
    total += layer * info.arrayLayers;
  }
  obj->layouts.assign(size_t{info.mipLevels} * info.arrayLayers, VK_IMAGE_LAYOUT_UNDEFINED);
  if (Result r = allocateDeviceMemory(*core_, total, obj->storage, fn); r != Result::Success) return r;
  std::lock_guard lock(core_->mutex);
  *image = core_->images.add(std::move(obj));
  return Result::Success;
}

Result Device::getImageCreateInfo(Image image, ImageCreateInfo* info) const {
  if (info == nullptr) return core_->fail(ValidationId::NullPointer, "getImageCreateInfo", "info");
  std::lock_guard lock(core_->mutex);
  const detail::ImageObject* im = core_->images.get(image);
  if (im == nullptr) return core_->fail(ValidationId::InvalidHandle, "getImageCreateInfo", "image");
  *info = im->info;
  return Result::Success;
}

Result Device::destroyImage(Image image) {
  if (!image) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::unique_ptr<detail::ImageObject> dead;
  std::lock_guard lock(core_->mutex);
  detail::ImageObject* im = core_->images.get(image);
  if (im == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyImage", "image");
  if (im->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, "destroyImage", "image");
  bool viewed = false;
  core_->imageViews.forEach([&](ImageView, const detail::ImageViewObject& v) { viewed = viewed || v.info.image == image; });
  if (viewed) return core_->fail(ValidationId::ObjectInUse, "destroyImage", "image views of this image still exist");
  core_->releaseMemory(im->storage.size);
  dead = core_->images.remove(image);
  return Result::Success;
}

Result Device::createImageView(const ImageViewCreateInfo& info, ImageView* view) {
  constexpr std::string_view fn = "createImageView";
  if (view == nullptr) return core_->fail(ValidationId::NullPointer, fn, "view");
  std::lock_guard lock(core_->mutex);
  const detail::ImageObject* im = core_->images.get(info.image);
  if (im == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, "image");
  auto obj = std::make_unique<detail::ImageViewObject>();
  obj->info = info;
  ImageViewCreateInfo& n = obj->info;
  if (n.format == VK_FORMAT_UNDEFINED) n.format = im->info.format;
  if (n.format != im->info.format) {
    return core_->fail(ValidationId::ImageViewFormatMismatch, fn,
                       "view " + detail::describeFormat(n.format) + ", image " + detail::describeFormat(im->info.format));
  }
  if (n.viewType != VK_IMAGE_VIEW_TYPE_2D && n.viewType != VK_IMAGE_VIEW_TYPE_2D_ARRAY) {
    return core_->fail(ValidationId::SubresourceRangeInvalid, fn, "viewType must be 2D or 2D_ARRAY");
  }
  VkImageSubresourceRange& r = n.subresourceRange;
  const VkImageAspectFlags all = aspectsOf(*im->format);
  if (r.aspectMask == 0) r.aspectMask = all;
  if ((r.aspectMask & ~all) != 0) {
    return core_->fail(ValidationId::ImageViewAspectInvalid, fn, "aspectMask = " + detail::describeAspects(r.aspectMask));
  }
  if (r.levelCount == VK_REMAINING_MIP_LEVELS) r.levelCount = im->info.mipLevels - std::min(r.baseMipLevel, im->info.mipLevels);
  if (r.layerCount == VK_REMAINING_ARRAY_LAYERS) r.layerCount = im->info.arrayLayers - std::min(r.baseArrayLayer, im->info.arrayLayers);
  if (r.levelCount == 0 || r.layerCount == 0 || r.baseMipLevel >= im->info.mipLevels ||
      r.levelCount > im->info.mipLevels - r.baseMipLevel || r.baseArrayLayer >= im->info.arrayLayers ||
      r.layerCount > im->info.arrayLayers - r.baseArrayLayer ||
      (n.viewType == VK_IMAGE_VIEW_TYPE_2D && r.layerCount != 1)) {
    return core_->fail(ValidationId::SubresourceRangeInvalid, fn,
                       "levels " + std::to_string(r.baseMipLevel) + "+" + std::to_string(r.levelCount) + " of " +
                           std::to_string(im->info.mipLevels) + ", layers " + std::to_string(r.baseArrayLayer) + "+" +
                           std::to_string(r.layerCount) + " of " + std::to_string(im->info.arrayLayers));
  }
  TextureView& t = obj->texture;
  t.format = n.format;
  t.levelCount = r.levelCount;
  t.layerCount = r.layerCount;
  t.depth = (r.aspectMask & VK_IMAGE_ASPECT_DEPTH_BIT) != 0;
  for (uint32_t l = 0; l < r.levelCount; ++l) {
    const uint32_t level = r.baseMipLevel + l;
    t.levels[l] = {im->texels(level, r.baseArrayLayer), im->width(level), im->height(level), im->rowPitch(level),
                   im->layerSize[level]};
  }
  *view = core_->imageViews.add(std::move(obj));
  return Result::Success;
}

Result Device::destroyImageView(ImageView view) {
  if (!view) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  const detail::ImageViewObject* v = core_->imageViews.get(view);
  if (v == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyImageView", "view");
  if (v->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, "destroyImageView", "view");
  core_->imageViews.remove(view);
  return Result::Success;
}

// --------------------------------------------------------------- samplers --

Result Device::createSampler(const SamplerCreateInfo& info, Sampler* sampler) {
  constexpr std::string_view fn = "createSampler";
  if (sampler == nullptr) return core_->fail(ValidationId::NullPointer, fn, "sampler");
  const float maxBias = limits().maxSamplerLodBias;
  if (info.lodPrecision != LodPrecision::Exact && info.lodPrecision != LodPrecision::FastLog2) {
    return core_->fail(ValidationId::SamplerInvalid, fn, "lodPrecision = " + std::to_string(int(info.lodPrecision)) + " is not a LodPrecision");
  }
  if (!validFilter(info.magFilter) || !validFilter(info.minFilter) ||
      (info.mipmapMode != VK_SAMPLER_MIPMAP_MODE_NEAREST && info.mipmapMode != VK_SAMPLER_MIPMAP_MODE_LINEAR) ||
      !validAddress(info.addressModeU) || !validAddress(info.addressModeV) || !validAddress(info.addressModeW) ||
      !(std::fabs(info.mipLodBias) <= maxBias) || !(info.minLod >= 0.0f) || !(info.maxLod >= info.minLod) ||
      (info.compareEnable && (info.compareOp < VK_COMPARE_OP_NEVER || info.compareOp > VK_COMPARE_OP_ALWAYS)) ||
      info.borderColor < VK_BORDER_COLOR_FLOAT_TRANSPARENT_BLACK || info.borderColor > VK_BORDER_COLOR_INT_OPAQUE_WHITE) {
    return core_->fail(ValidationId::SamplerInvalid, fn,
                       "minLod = " + std::to_string(info.minLod) + ", maxLod = " + std::to_string(info.maxLod) +
                           ", mipLodBias = " + std::to_string(info.mipLodBias));
  }
  auto obj = std::make_unique<detail::SamplerObject>();
  obj->state = samplerState(info);
  std::lock_guard lock(core_->mutex);
  *sampler = core_->samplers.add(std::move(obj));
  return Result::Success;
}

SamplerState samplerState(const SamplerCreateInfo& info) {
  SamplerState s;
  s.magFilter = info.magFilter;
  s.minFilter = info.minFilter;
  s.mipmapMode = info.mipmapMode;
  s.addressModeU = info.addressModeU;
  s.addressModeV = info.addressModeV;
  s.mipLodBias = info.mipLodBias;
  s.minLod = info.minLod;
  s.maxLod = info.maxLod;
  s.compareEnable = info.compareEnable;
  s.compareOp = info.compareOp;
  s.borderColor = info.borderColor;
  s.lodPrecision = info.lodPrecision;
  return s;
}

Result Device::destroySampler(Sampler sampler) {
  if (!sampler) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  const detail::SamplerObject* s = core_->samplers.get(sampler);
  if (s == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroySampler", "sampler");
  if (s->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, "destroySampler", "sampler");
  core_->samplers.remove(sampler);
  return Result::Success;
}

}  // namespace softvk
