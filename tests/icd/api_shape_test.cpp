// The API's Vulkan-Hpp shape: plural allocate/free/wait/reset calls over
// arrays (all or nothing), create-infos for pools and fences, destroy and
// reset calls used without casts, the validation result's Vulkan value,
// readback that takes the extent from the image, and the Unique owners.
#include <gtest/gtest.h>

#include <array>
#include <string>
#include <vector>

#include "softvk/readback.hpp"
#include "softvk/softvk.hpp"

namespace softvk {
namespace {

static_assert(static_cast<int32_t>(Result::ErrorValidation) == VK_ERROR_VALIDATION_FAILED_EXT);

TEST(ApiShape, CommandBuffersAreAllocatedAndFreedAsArrays) {
  auto d = Device::create({});
  CommandPool pool, other;
  ASSERT_EQ(d->createCommandPool({}, &pool), Result::Success);
  ASSERT_EQ(d->createCommandPool({}, &other), Result::Success);
  std::array<CommandBuffer, 3> cbs;
  ASSERT_EQ(d->allocateCommandBuffers({pool, 3}, cbs.data()), Result::Success);
  EXPECT_NE(cbs[0].handle(), cbs[1].handle());
  EXPECT_NE(cbs[1].handle(), cbs[2].handle());
  for (const CommandBuffer& cb : cbs) EXPECT_EQ(cb.state(), CommandBufferState::Initial);

  // From another pool: refused, and none is freed.
  EXPECT_EQ(d->freeCommandBuffers(other, cbs), Result::ErrorValidation);
  EXPECT_EQ(d->lastError().id, ValidationId::InvalidHandle);
  EXPECT_NE(d->lastError().message.find("commandBuffers[0]: allocated from another pool"), std::string::npos)
      << d->lastError().message;
  for (const CommandBuffer& cb : cbs) EXPECT_EQ(cb.state(), CommandBufferState::Initial);

  // Two of them, with a null entry skipped; the third stays usable.
  EXPECT_EQ(d->freeCommandBuffers(pool, {cbs[0], CommandBuffer{}, cbs[1]}), Result::Success);
  EXPECT_EQ(cbs[0].state(), CommandBufferState::Invalid);
  EXPECT_EQ(cbs[0].begin(), Result::ErrorValidation);
  EXPECT_EQ(cbs[2].begin(), Result::Success);
  EXPECT_EQ(d->allocateCommandBuffers({CommandPool{}, 1}, cbs.data()), Result::ErrorValidation);
  d->destroyCommandPool(pool);  // frees cbs[2] with it
  d->destroyCommandPool(other);
}

TEST(ApiShape, DescriptorSetsAreAllocatedAllOrNothing) {
  auto d = Device::create({});
  DescriptorSetLayout layout;
  ASSERT_EQ(d->createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &layout), Result::Success);
  std::array<DescriptorSet, 3> sets{};
  EXPECT_EQ(d->allocateDescriptorSets({{layout, DescriptorSetLayout{}, layout}}, sets.data()), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("setLayouts[1]"), std::string::npos) << d->lastError().message;
  for (DescriptorSet s : sets) EXPECT_FALSE(s);
  ASSERT_EQ(d->allocateDescriptorSets({{layout, layout, layout}}, sets.data()), Result::Success);
  for (DescriptorSet s : sets) EXPECT_TRUE(s);
  EXPECT_EQ(d->freeDescriptorSets(sets), Result::Success);
  EXPECT_EQ(d->freeDescriptorSets(sets[0]), Result::ErrorValidation);  // already freed
  d->destroyDescriptorSetLayout(layout);
}

TEST(ApiShape, FencesTakeCreateInfosAndAreWaitedForTogether) {
  auto d = Device::create({});
  Fence signaled, unsignaled;
  ASSERT_EQ(d->createFence({VK_FENCE_CREATE_SIGNALED_BIT}, &signaled), Result::Success);
  ASSERT_EQ(d->createFence({}, &unsignaled), Result::Success);
  EXPECT_EQ(d->getFenceStatus(signaled), Result::Success);
  EXPECT_EQ(d->getFenceStatus(unsignaled), Result::NotReady);
  // Any of them: one is signaled.
  EXPECT_EQ(d->waitForFences({signaled, unsignaled}, false), Result::Success);
  // All of them: nothing will ever signal the second, so the wait does not hang.
  EXPECT_EQ(d->waitForFences({signaled, unsignaled}, true, 0), Result::Timeout);
  EXPECT_EQ(d->waitForFences({signaled, unsignaled}), Result::Timeout);
  EXPECT_EQ(d->lastError().id, ValidationId::FenceNeverSignaled);
  EXPECT_EQ(d->resetFences({signaled, unsignaled}), Result::Success);
  EXPECT_EQ(d->getFenceStatus(signaled), Result::NotReady);
  EXPECT_EQ(d->resetFences({signaled, Fence{}}), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("fences[1]"), std::string::npos) << d->lastError().message;
  d->destroyFence(signaled);
  d->destroyFence(unsignaled);
  d->destroyFence(Fence{});  // a null handle: nothing
}

TEST(ApiShape, ReadbackTakesTheLevelsExtentFromTheImage) {
  auto d = Device::create({});
  Image im;
  ASSERT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {8, 4}, 2, 1, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &im),
            Result::Success);
  ImageCreateInfo info;
  ASSERT_EQ(d->getImageCreateInfo(im, &info), Result::Success);
  EXPECT_EQ(info.extent.width, 8u);
  EXPECT_EQ(info.mipLevels, 2u);
  std::vector<std::byte> level1(4 * 2 * 4);
  for (size_t i = 0; i < level1.size(); ++i) level1[i] = static_cast<std::byte>(i);
  EXPECT_EQ(writeImage(*d, im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 1, 0},
                       std::span(level1).first(level1.size() - 4)),
            Result::ErrorValidation);  // one texel short of the level
  ASSERT_EQ(writeImage(*d, im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 1, 0}, level1),
            Result::Success);
  std::vector<std::byte> back;
  ASSERT_EQ(readImage(*d, im, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 1, 0}, back), Result::Success);
  EXPECT_EQ(back, level1);
  EXPECT_EQ(readImage(*d, Image{}, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, back),
            Result::ErrorValidation);
  d->destroyImage(im);
}

TEST(ApiShape, UniqueHandlesDestroyWhatTheyOwn) {
  auto d = Device::create({});
  Buffer raw;
  ASSERT_EQ(d->createBuffer({256, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &raw), Result::Success);
  {
    UniqueBuffer owned(*d, raw);
    EXPECT_EQ(owned.get(), raw);
    EXPECT_EQ(d->memoryInUse(), 256u);
    UniqueBuffer moved = std::move(owned);
    EXPECT_FALSE(owned);
    EXPECT_TRUE(moved);
  }
  EXPECT_EQ(d->memoryInUse(), 0u);
  void* p = nullptr;
  EXPECT_EQ(d->mapBuffer(raw, &p), Result::ErrorValidation);  // destroyed once, by the owner moved to

  Fence f;
  ASSERT_EQ(d->createFence({}, &f), Result::Success);
  Fence kept;
  {
    UniqueFence owned(*d, f);
    kept = owned.release();
  }
  EXPECT_EQ(d->getFenceStatus(kept), Result::NotReady);  // released: still alive
  UniqueFence again(*d, kept);
  EXPECT_EQ(again.reset(), Result::Success);
  EXPECT_EQ(d->getFenceStatus(kept), Result::ErrorValidation);
}

// Messages name enums by name (with the value) and carry the rule's VUID
// where Vulkan has one.
TEST(ApiShape, MessagesNameEnumsAndVuids) {
  std::vector<std::string> seen;
  DeviceCreateInfo info;
  info.debugCallback = [&](const ValidationError& e) { seen.push_back(e.message); };
  auto d = Device::create(info);
  Buffer b;
  ASSERT_EQ(d->createBuffer({64, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &b), Result::Success);
  EXPECT_EQ(d->unmapBuffer(b), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("VUID-vkUnmapMemory-memory-00689"), std::string::npos) << d->lastError().message;
  DescriptorSetLayout layout;
  EXPECT_EQ(d->createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}, {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &layout),
            Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("VUID-VkDescriptorSetLayoutCreateInfo-binding-00279"), std::string::npos) << d->lastError().message;
  EXPECT_NE(d->lastError().message.find("of type UniformBuffer (6)"), std::string::npos) << d->lastError().message;
  ASSERT_EQ(d->createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &layout), Result::Success);
  DescriptorSet set;
  ASSERT_EQ(d->allocateDescriptorSets({{layout}}, &set), Result::Success);
  WriteDescriptorSet w;
  w.dstSet = set;
  w.dstBinding = 3;
  EXPECT_EQ(d->updateDescriptorSets({&w, 1}), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("VUID-VkWriteDescriptorSet-dstBinding-00315"), std::string::npos) << d->lastError().message;

  CommandPool pool;
  CommandBuffer cb;
  ASSERT_EQ(d->createCommandPool({}, &pool), Result::Success);
  ASSERT_EQ(d->allocateCommandBuffers({pool, 1}, &cb), Result::Success);
  ASSERT_EQ(cb.begin(), Result::Success);
  Buffer ib;
  ASSERT_EQ(d->createBuffer({64, VK_BUFFER_USAGE_INDEX_BUFFER_BIT}, &ib), Result::Success);
  EXPECT_EQ(cb.bindIndexBuffer(ib, 0, VK_INDEX_TYPE_UINT8_EXT), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("Uint8EXT (1000265000)"), std::string::npos) << d->lastError().message;
  Image im;
  ASSERT_EQ(d->createImage({VK_FORMAT_R8G8B8A8_UNORM, {4, 4}, 1, 1, VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &im), Result::Success);
  const ImageMemoryBarrier toUndefined{im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_UNDEFINED, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  EXPECT_EQ(cb.pipelineBarrier({&toUndefined, 1}), Result::ErrorValidation);
  EXPECT_NE(d->lastError().message.find("layouts TransferDstOptimal (7) -> Undefined (0)"), std::string::npos) << d->lastError().message;
  // Left alive on purpose: the device reports them when destroyed.
  d.reset();
  ASSERT_FALSE(seen.empty());
  EXPECT_NE(seen.back().find("VUID-vkDestroyDevice-device-05137"), std::string::npos) << seen.back();
}

}  // namespace
}  // namespace softvk
