// Device properties, resource creation limits, memory budget, copies.
#include <gtest/gtest.h>

#include <cstring>

#include "support/harness.hpp"

namespace softvk::test {
namespace {

TEST(Device, PropertiesAndLimits) {
  auto d = Device::create({});
  const DeviceProperties& p = d->properties();
  EXPECT_EQ(p.deviceType, VK_PHYSICAL_DEVICE_TYPE_CPU);
  EXPECT_EQ(p.limits.subPixelPrecisionBits, 8u);
  EXPECT_EQ(p.limits.maxImageDimension2D, 16384u);
  EXPECT_EQ(p.limits.maxColorAttachments, 8u);
  EXPECT_EQ(p.limits.viewportBoundsRange[0], -32768.0f);
  EXPECT_TRUE(d->isFormatSupported(VK_FORMAT_R8G8B8A8_SRGB, VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT));
  EXPECT_TRUE(d->isFormatSupported(VK_FORMAT_D24_UNORM_S8_UINT, VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT));
  EXPECT_TRUE(d->isFormatSupported(VK_FORMAT_R32_UINT, VK_FORMAT_FEATURE_VERTEX_BUFFER_BIT));
  EXPECT_FALSE(d->isFormatSupported(VK_FORMAT_D32_SFLOAT, VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT));
  EXPECT_FALSE(d->isFormatSupported(VK_FORMAT_BC1_RGB_UNORM_BLOCK, VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT));
}

// Handles carry their device's identity: device A's handle in device B is
// invalid, whatever B's own handles look like, and touches nothing of B.
TEST(Device, AnotherDevicesHandleIsInvalid) {
  auto a = Device::create({});
  auto b = Device::create({});
  Buffer inA, inB;
  ASSERT_EQ(a->createBuffer({64, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &inA), Result::Success);
  ASSERT_EQ(b->createBuffer({64, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &inB), Result::Success);
  ASSERT_EQ(inA.index, inB.index);  // the same slot and generation in each table
  ASSERT_EQ(inA.generation, inB.generation);
  EXPECT_EQ(b->destroyBuffer(inA), Result::ErrorValidation);
  EXPECT_EQ(b->lastError().id, ValidationId::InvalidHandle);
  void* p = nullptr;
  EXPECT_EQ(b->mapBuffer(inB, &p), Result::Success);  // B's own buffer is still there
  EXPECT_NE(p, nullptr);
  EXPECT_EQ(b->mapBuffer(inA, &p), Result::ErrorValidation);
  CommandPool pool;
  CommandBuffer cb;
  ASSERT_EQ(b->createCommandPool({}, &pool), Result::Success);
  ASSERT_EQ(b->allocateCommandBuffers({pool, 1}, &cb), Result::Success);
  ASSERT_EQ(cb.begin(), Result::Success);
  const VkDeviceSize offset = 0;
  EXPECT_EQ(cb.bindVertexBuffers(0, {&inA, 1}, {&offset, 1}), Result::ErrorValidation);
  EXPECT_EQ(b->lastError().id, ValidationId::InvalidHandle);
  EXPECT_EQ(a->destroyBuffer(inA), Result::Success);
  EXPECT_EQ(b->destroyBuffer(inB), Result::Success);
}

TEST(Device, ImageLimitsAreEnforced) {
  auto d = Device::create({});
  Image im;
  const VkImageUsageFlags use = VK_IMAGE_USAGE_SAMPLED_BIT;
  EXPECT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {16385, 4}, 1, 1, use}, &im), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageExtentInvalid);
  EXPECT_NE(d->lastError().message.find("16385x4"), std::string::npos);
  EXPECT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {0, 4}, 1, 1, use}, &im), Result::ErrorValidation);
  EXPECT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {16, 16}, 6, 1, use}, &im), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageMipLevelsInvalid);
  EXPECT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {16, 16}, 5, 0, use}, &im), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageArrayLayersInvalid);
  EXPECT_EQ(d->createImage({VK_FORMAT_R64_SFLOAT, {16, 16}, 1, 1, use}, &im), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageFormatUnsupported);
  EXPECT_EQ(d->createImage({VK_FORMAT_D32_SFLOAT, {16, 16}, 1, 1, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT}, &im), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageUsageInvalid);
  ASSERT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {16, 16}, 5, 3, use}, &im), Result::Success);
  ImageView v;
  EXPECT_EQ(d->createImageView({im, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_UNDEFINED, {VK_IMAGE_ASPECT_COLOR_BIT, 4, 2, 0, 1}}, &v),
            Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::SubresourceRangeInvalid);
  EXPECT_EQ(d->createImageView({im, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_R8G8B8A8_SRGB}, &v), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageViewFormatMismatch);
  EXPECT_EQ(d->createImageView({im, VK_IMAGE_VIEW_TYPE_2D, VK_FORMAT_UNDEFINED, {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1}}, &v),
            Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::ImageViewAspectInvalid);
  ASSERT_EQ(d->createImageView({im, VK_IMAGE_VIEW_TYPE_2D_ARRAY, VK_FORMAT_UNDEFINED, {VK_IMAGE_ASPECT_COLOR_BIT, 1, VK_REMAINING_MIP_LEVELS, 1, VK_REMAINING_ARRAY_LAYERS}}, &v),
            Result::Success);
  EXPECT_EQ(d->destroyImage(im), Result::ErrorValidation);  // a view still refers to it
  EXPECT_EQ(d->lastError().id, ValidationId::ObjectInUse);
  EXPECT_EQ(d->destroyImageView(v), Result::Success);
  EXPECT_EQ(d->destroyImage(im), Result::Success);
}

TEST(Device, SamplerParametersAreValidated) {
  auto d = Device::create({});
  Sampler s;
  SamplerCreateInfo si;
  si.minLod = 2.0f;
  si.maxLod = 1.0f;
  EXPECT_EQ(d->createSampler(si, &s), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::SamplerInvalid);
  si = {};
  si.mipLodBias = 100.0f;
  EXPECT_EQ(d->createSampler(si, &s), Result::ErrorValidation);
  si = {};
  si.lodPrecision = static_cast<LodPrecision>(7);
  EXPECT_EQ(d->createSampler(si, &s), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("lodPrecision = 7"), std::string::npos) << d->lastError().message;
  si.lodPrecision = LodPrecision::FastLog2;
  EXPECT_EQ(d->createSampler(si, &s), Result::Success);
  EXPECT_EQ(d->destroySampler(s), Result::Success);
  si = {};
  si.addressModeU = VK_SAMPLER_ADDRESS_MODE_MIRROR_CLAMP_TO_EDGE;
  EXPECT_EQ(d->createSampler(si, &s), Result::ErrorValidation);
  si = {};
  si.minLod = std::nanf("");
  EXPECT_EQ(d->createSampler(si, &s), Result::ErrorValidation);
  EXPECT_EQ(d->createSampler({}, &s), Result::Success);
  EXPECT_EQ(d->destroySampler(s), Result::Success);
}

TEST(Device, MemoryBudgetGivesOutOfMemoryWithoutLeaking) {
  DeviceCreateInfo info;
  info.memoryBudget = 1 << 20;
  auto d = Device::create(info);
  Buffer a, b;
  ASSERT_EQ(d->createBuffer({700 * 1024, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &a), Result::Success);
  EXPECT_EQ(d->memoryInUse(), 700u * 1024u);
  EXPECT_EQ(d->createBuffer({700 * 1024, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &b), Result::ErrorOutOfDeviceMemory);
  EXPECT_EQ(d->lastError().id, ValidationId::OutOfDeviceMemory);
  EXPECT_NE(d->lastError().message.find("of 1048576 in use"), std::string::npos) << d->lastError().message;
  Image im;
  EXPECT_EQ(d->createImage({VK_FORMAT_R32G32B32A32_SFLOAT, {256, 256}, 1, 1, VK_IMAGE_USAGE_SAMPLED_BIT}, &im),
            Result::ErrorOutOfDeviceMemory);
  EXPECT_EQ(d->memoryInUse(), 700u * 1024u);  // failed creations hold nothing
  ASSERT_EQ(d->destroyBuffer(a), Result::Success);
  EXPECT_EQ(d->memoryInUse(), 0u);
  ASSERT_EQ(d->createBuffer({1 << 20, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &b), Result::Success);
  EXPECT_EQ(d->createBuffer({uint64_t{1} << 40, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &a), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::DeviceLimitExceeded);
}

TEST(Device, CopiesBetweenBuffersAndImagesRoundTrip) {
  Harness h;
  Device& d = h.device();
  Image im;
  ASSERT_EQ(d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {8, 4}, 2, 2,
                           VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &im),
            Result::Success);
  std::vector<std::byte> level1(4 * 2 * 4);
  for (size_t i = 0; i < level1.size(); ++i) level1[i] = std::byte(i * 7 + 3);
  ASSERT_EQ(writeImage(d, im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 1, 1}, level1), Result::Success)
      << d.lastError().message;
  std::vector<std::byte> back;
  ASSERT_EQ(readImage(d, im, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 1, 1}, back), Result::Success)
      << d.lastError().message;
  EXPECT_EQ(back, level1);
  // Depth and stencil aspects of D24S8 copy separately.
  Image ds;
  ASSERT_EQ(d.createImage({VK_FORMAT_D24_UNORM_S8_UINT, {2, 2}, 1, 1,
                           VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &ds),
            Result::Success);
  CommandPool pool;
  CommandBuffer cb;
  ASSERT_EQ(d.createCommandPool({}, &pool), Result::Success);
  ASSERT_EQ(d.allocateCommandBuffers({pool, 1}, &cb), Result::Success);
  ASSERT_EQ(cb.begin(), Result::Success);
  ImageMemoryBarrier b{ds, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL,
                       {VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT, 0, 1, 0, 1}};
  ASSERT_EQ(cb.pipelineBarrier({&b, 1}), Result::Success);
  ASSERT_EQ(cb.clearDepthStencilImage(ds, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {0.5f, 42},
                                      {VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT, 0, 1, 0, 1}),
            Result::Success);
  ASSERT_EQ(cb.end(), Result::Success);
  ASSERT_EQ(d.getQueue().submit(cb), Result::Success);
  ASSERT_EQ(d.waitIdle(), Result::Success);
  ASSERT_EQ(readImage(d, ds, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {VK_IMAGE_ASPECT_STENCIL_BIT, 0, 0}, back), Result::Success);
  EXPECT_EQ(back, std::vector<std::byte>(4, std::byte{42}));
  ASSERT_EQ(readImage(d, ds, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 0}, back), Result::Success);
  uint32_t depthBits;
  std::memcpy(&depthBits, back.data(), 4);
  EXPECT_EQ(depthBits, floatToUnorm(0.5f, 24));
}

TEST(Device, ClearColorImageAndFillBuffer) {
  Harness h;
  Device& d = h.device();
  Image im;
  ASSERT_EQ(d.createImage({VK_FORMAT_R16G16B16A16_SFLOAT, {4, 4}, 1, 1,
                           VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &im),
            Result::Success);
  Buffer buf;
  ASSERT_EQ(d.createBuffer({64, VK_BUFFER_USAGE_TRANSFER_DST_BIT}, &buf), Result::Success);
  CommandPool pool;
  CommandBuffer cb;
  ASSERT_EQ(d.createCommandPool({}, &pool), Result::Success);
  ASSERT_EQ(d.allocateCommandBuffers({pool, 1}, &cb), Result::Success);
  ASSERT_EQ(cb.begin(), Result::Success);
  ImageMemoryBarrier b{im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  ASSERT_EQ(cb.pipelineBarrier({&b, 1}), Result::Success);
  ASSERT_EQ(cb.clearColorImage(im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {{0.5f, -2.0f, 1024.0f, 1.0f}},
                               {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}),
            Result::Success);
  ASSERT_EQ(cb.fillBuffer(buf, 8, 16, 0xdeadbeef), Result::Success);
  ASSERT_EQ(cb.end(), Result::Success);
  ASSERT_EQ(d.getQueue().submit(cb), Result::Success);
  ASSERT_EQ(d.waitIdle(), Result::Success);
  std::vector<std::byte> back;
  ASSERT_EQ(readImage(d, im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, back), Result::Success);
  const Vec4<float> c = loadColor(VK_FORMAT_R16G16B16A16_SFLOAT, back.data() + 5 * 8);
  EXPECT_EQ(c.x, 0.5f);
  EXPECT_EQ(c.y, -2.0f);
  EXPECT_EQ(c.z, 1024.0f);
  void* p;
  ASSERT_EQ(d.mapBuffer(buf, &p), Result::Success);
  uint32_t words[16];
  std::memcpy(words, p, 64);
  EXPECT_EQ(words[1], 0u);
  EXPECT_EQ(words[2], 0xdeadbeefu);
  EXPECT_EQ(words[5], 0xdeadbeefu);
  EXPECT_EQ(words[6], 0u);
}

}  // namespace
}  // namespace softvk::test
