// Command buffer lifecycle, queue and fence semantics, and API misuse: each
// misuse returns the specific validation error with a message naming the
// rule, changes nothing, and the device renders correctly afterwards.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <thread>

#include "softvk/shaders/basic.hpp"
#include "support/harness.hpp"

namespace softvk::test {
namespace {

using shaders::ClipSpaceColorVS;
using shaders::ColorFS;

class Misuse : public ::testing::Test {
 protected:
  void SetUp() override {
    t_ = h_.target(16, 16);
    std::vector<ColorVertex> v;
    for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 0.0f}}) v.push_back(pixelVertex(x, y, 16, 16));
    vb_ = h_.buffer(v);
    pipeline_ = h_.pipeline<ClipSpaceColorVS<>, ColorFS>(withColorVertexInput(h_.pipelineInfo(t_)));
    h_.check(d().createCommandPool({}, &pool_), "pool");
    h_.check(d().allocateCommandBuffers({pool_, 1}, &cb_), "cb");
  }

  Device& d() { return h_.device(); }

  // The call failed with `id`, and the message names the entry point and rule.
  void expectError(Result r, ValidationId id, const std::string& entryPoint) {
    EXPECT_EQ(r, Result::ErrorValidation);
    const ValidationError e = d().lastError();
    EXPECT_EQ(e.id, id) << "got " << validationIdName(e.id) << ": " << e.message;
    EXPECT_NE(e.message.find(entryPoint), std::string::npos) << e.message;
    EXPECT_NE(e.message.find(std::string(validationIdRule(id)).substr(0, 20)), std::string::npos) << e.message;
  }

  // Recording that renders the triangle into t_ (the image transitioned from `from`).
  void recordTriangle(CommandBuffer& cb, VkImageLayout from) {
    ImageMemoryBarrier b{t_.color[0], from, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
    h_.check(cb.pipelineBarrier({&b, 1}), "barrier");
    h_.check(cb.beginRendering(renderingInfo()), "beginRendering");
    h_.check(cb.setViewport({0, 0, 16, 16, 0, 1}), "viewport");
    h_.check(cb.setScissor({{0, 0}, {16, 16}}), "scissor");
    h_.check(cb.bindPipeline(pipeline_), "bindPipeline");
    VkDeviceSize off = 0;
    h_.check(cb.bindVertexBuffers(0, {&vb_, 1}, {&off, 1}), "vb");
    h_.check(cb.draw(3), "draw");
    h_.check(cb.endRendering(), "endRendering");
  }

  RenderingInfo renderingInfo() {
    RenderingInfo ri;
    ri.renderArea = {{0, 0}, {16, 16}};
    RenderingAttachmentInfo a;
    a.imageView = t_.colorViews[0];
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    ri.colorAttachments = {a};
    return ri;
  }

  // After any misuse the device must still render the triangle correctly.
  void expectDeviceStillRenders() {
    auto t = h_.target(16, 16);
    std::vector<ColorVertex> v;
    for (auto [x, y] : {std::pair{0.0f, 0.0f}, {0.0f, 16.0f}, {16.0f, 0.0f}}) v.push_back(pixelVertex(x, y, 16, 16));
    Buffer vb = h_.buffer(v);
    Pipeline p = h_.pipeline<ClipSpaceColorVS<>, ColorFS>(withColorVertexInput(h_.pipelineInfo(t)));
    h_.render(t, [&](CommandBuffer& cb) {
      h_.check(cb.bindPipeline(p), "bind");
      VkDeviceSize off = 0;
      h_.check(cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1}), "vb");
      h_.check(cb.draw(3), "draw");
    });
    const auto px = h_.readRgba8(t);
    uint32_t covered = 0;
    for (size_t i = 3; i < px.size(); i += 4) covered += px[i] == 255 ? 1 : 0;
    EXPECT_EQ(covered, 120u) << "the device no longer renders correctly";  // centres with x + y < 15
  }

  void TearDown() override {
    if (!HasFailure()) expectDeviceStillRenders();
  }

  Harness h_;
  Harness::Target t_;
  Buffer vb_;
  Pipeline pipeline_;
  CommandPool pool_;
  CommandBuffer cb_;
};

TEST_F(Misuse, LifecycleStates) {
  EXPECT_EQ(cb_.state(), CommandBufferState::Initial);
  ASSERT_EQ(cb_.begin(), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Recording);
  recordTriangle(cb_, VK_IMAGE_LAYOUT_UNDEFINED);
  ASSERT_EQ(cb_.end(), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Executable);
  Fence f;
  ASSERT_EQ(d().createFence({}, &f), Result::Success);
  ASSERT_EQ(d().getQueue().submit(cb_, f), Result::Success);
  ASSERT_EQ(d().waitForFences(f), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Executable);  // reusable
  EXPECT_EQ(d().getFenceStatus(f), Result::Success);
  ASSERT_EQ(cb_.reset(), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Initial);
  // One-time submit: invalid after completion.
  ASSERT_EQ(cb_.begin(true), Result::Success);
  ASSERT_EQ(cb_.end(), Result::Success);
  ASSERT_EQ(d().getQueue().submit(cb_), Result::Success);
  ASSERT_EQ(d().waitIdle(), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Invalid);
  expectError(d().getQueue().submit(cb_), ValidationId::SubmitNotExecutable, "submit");
}

TEST_F(Misuse, RecordingOutsideTheRecordingState) {
  expectError(cb_.draw(3), ValidationId::CommandBufferNotRecording, "draw");
  expectError(cb_.bindPipeline(pipeline_), ValidationId::CommandBufferNotRecording, "bindPipeline");
  expectError(cb_.end(), ValidationId::CommandBufferNotRecording, "end");
  ASSERT_EQ(cb_.begin(), Result::Success);
  expectError(cb_.begin(), ValidationId::CommandBufferNotInitial, "begin");
}

TEST_F(Misuse, DrawWithoutPipelineOrOutsideRendering) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  expectError(cb_.draw(3), ValidationId::RenderingNotActive, "draw");
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  expectError(cb_.draw(3), ValidationId::NoPipelineBound, "draw");
  expectError(cb_.beginRendering(renderingInfo()), ValidationId::RenderingActive, "beginRendering");
  ASSERT_EQ(cb_.endRendering(), Result::Success);
  expectError(cb_.endRendering(), ValidationId::RenderingNotActive, "endRendering");
  // Earlier errors make end() fail and the buffer invalid.
  expectError(cb_.end(), ValidationId::CommandBufferRecordingFailed, "end");
  EXPECT_NE(d().lastError().message.find("first error: draw"), std::string::npos) << d().lastError().message;
  EXPECT_EQ(cb_.state(), CommandBufferState::Invalid);
  expectError(d().getQueue().submit(cb_), ValidationId::SubmitNotExecutable, "submit");
}

TEST_F(Misuse, EndInsideRendering) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  expectError(cb_.end(), ValidationId::RenderingActive, "end");
}

TEST_F(Misuse, MismatchedAttachmentFormats) {
  auto other = h_.target(16, 16, {VK_FORMAT_R32G32B32A32_SFLOAT});
  ASSERT_EQ(cb_.begin(), Result::Success);
  RenderingInfo ri = renderingInfo();
  ri.colorAttachments[0].imageView = other.colorViews[0];
  ASSERT_EQ(cb_.beginRendering(ri), Result::Success);
  ASSERT_EQ(cb_.setViewport({0, 0, 16, 16, 0, 1}), Result::Success);
  ASSERT_EQ(cb_.setScissor({{0, 0}, {16, 16}}), Result::Success);
  ASSERT_EQ(cb_.bindPipeline(pipeline_), Result::Success);
  VkDeviceSize off = 0;
  ASSERT_EQ(cb_.bindVertexBuffers(0, {&vb_, 1}, {&off, 1}), Result::Success);
  expectError(cb_.draw(3), ValidationId::PipelineFormatMismatch, "draw");
  EXPECT_NE(d().lastError().message.find("R32G32B32A32_SFLOAT"), std::string::npos);
}

TEST_F(Misuse, DynamicStateAndBindingsMustBeSet) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  ASSERT_EQ(cb_.bindPipeline(pipeline_), Result::Success);
  expectError(cb_.draw(3), ValidationId::DynamicStateNotSet, "draw");
  ASSERT_EQ(cb_.setViewport({0, 0, 16, 16, 0, 1}), Result::Success);
  ASSERT_EQ(cb_.setScissor({{0, 0}, {16, 16}}), Result::Success);
  expectError(cb_.draw(3), ValidationId::VertexBufferNotBound, "draw");
  VkDeviceSize off = 0;
  ASSERT_EQ(cb_.bindVertexBuffers(0, {&vb_, 1}, {&off, 1}), Result::Success);
  expectError(cb_.drawIndexed(3), ValidationId::IndexBufferNotBound, "drawIndexed");
  expectError(cb_.draw(d().limits().maxDrawCount + 1), ValidationId::DrawCountTooLarge, "draw");
  expectError(cb_.draw(3, d().limits().maxInstanceCount + 1), ValidationId::DrawCountTooLarge, "draw");
  // Each count within its limit, the product over maxDrawInvocations: an absurd draw, rejected up front.
  expectError(cb_.drawIndexed(1u << 16, d().limits().maxDrawInvocations / (1u << 16) + 1), ValidationId::DrawCountTooLarge,
              "maxDrawInvocations");
  expectError(cb_.draw(UINT32_MAX, UINT32_MAX), ValidationId::DrawCountTooLarge, "draw");
}

TEST_F(Misuse, InvalidViewportScissorAndLineWidth) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  expectError(cb_.setViewport({0, 0, 0, 16, 0, 1}), ValidationId::ViewportInvalid, "setViewport");
  expectError(cb_.setViewport({0, 0, 16, 16, 0, 2}), ValidationId::ViewportInvalid, "setViewport");
  expectError(cb_.setViewport({0, 0, 20000, 16, 0, 1}), ValidationId::ViewportInvalid, "setViewport");
  expectError(cb_.setViewport({0, 0, std::nanf(""), 16, 0, 1}), ValidationId::ViewportInvalid, "setViewport");
  expectError(cb_.setScissor({{-1, 0}, {4, 4}}), ValidationId::ScissorInvalid, "setScissor");
  expectError(cb_.setScissor({{INT32_MAX, 0}, {4, 4}}), ValidationId::ScissorInvalid, "setScissor");
  expectError(cb_.setLineWidth(0.5f), ValidationId::DeviceLimitExceeded, "setLineWidth");
  expectError(cb_.setDepthBias(INFINITY, 0, 0), ValidationId::PipelineRasterizationInvalid, "setDepthBias");
}

TEST_F(Misuse, UseAfterDestroyAndDoubleDestroy) {
  Buffer b = h_.buffer(std::vector<float>{1, 2, 3, 4});
  ASSERT_EQ(d().destroyBuffer(b), Result::Success);
  expectError(d().destroyBuffer(b), ValidationId::InvalidHandle, "destroyBuffer");
  ASSERT_EQ(cb_.begin(), Result::Success);
  VkDeviceSize off = 0;
  expectError(cb_.bindVertexBuffers(0, {&b, 1}, {&off, 1}), ValidationId::InvalidHandle, "bindVertexBuffers");
  // A new buffer reusing the slot is not reachable through the stale handle.
  Buffer c = h_.buffer(std::vector<float>{1, 2, 3, 4});
  EXPECT_EQ(c.index, b.index);
  EXPECT_FALSE(c == b);
  expectError(d().mapBuffer(b, nullptr), ValidationId::NullPointer, "mapBuffer");
  void* p = nullptr;
  expectError(d().mapBuffer(b, &p), ValidationId::InvalidHandle, "mapBuffer");
  // Destroying a null handle does nothing and succeeds, as in Vulkan; a stale one is an error.
  EXPECT_EQ(d().destroyPipeline({}), Result::Success);
  EXPECT_EQ(d().destroyImage({}), Result::Success);
  EXPECT_EQ(d().destroyBuffer({}), Result::Success);
  EXPECT_EQ(d().destroyImageView({}), Result::Success);
  EXPECT_EQ(d().destroySampler({}), Result::Success);
  EXPECT_EQ(d().destroyDescriptorSetLayout({}), Result::Success);
  EXPECT_EQ(d().destroyPipelineLayout({}), Result::Success);
  EXPECT_EQ(d().destroyCommandPool({}), Result::Success);
  EXPECT_EQ(d().destroyFence({}), Result::Success);
  expectError(d().destroyBuffer(b), ValidationId::InvalidHandle, "destroyBuffer");
  Fence f;
  ASSERT_EQ(d().createFence({}, &f), Result::Success);
  ASSERT_EQ(d().destroyFence(f), Result::Success);
  expectError(d().destroyFence(f), ValidationId::InvalidHandle, "destroyFence");
}

// A fragment stage that waits until the test releases it, so a submission
// stays pending for as long as the test needs (bounded: 20 s at most).
struct BlockingFS {
  std::atomic<bool>* release = nullptr;
  template <class T>
  Vec4<T> operator()(const shaders::ColorVaryings<T>& v, FragmentContext<T>&) const {
    for (int i = 0; i < 20000 && !release->load(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    return v.color;
  }
};

TEST_F(Misuse, PendingWorkIsProtected) {
  std::atomic<bool> release{false};
  Pipeline blocking;
  ASSERT_EQ(d().createGraphicsPipeline(withColorVertexInput(h_.pipelineInfo(t_)), ClipSpaceColorVS<>{}, BlockingFS{&release},
                                       &blocking),
            Result::Success);
  ASSERT_EQ(cb_.begin(), Result::Success);
  ImageMemoryBarrier b{t_.color[0], VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  ASSERT_EQ(cb_.pipelineBarrier({&b, 1}), Result::Success);
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  ASSERT_EQ(cb_.setViewport({0, 0, 16, 16, 0, 1}), Result::Success);
  ASSERT_EQ(cb_.setScissor({{0, 0}, {16, 16}}), Result::Success);
  ASSERT_EQ(cb_.bindPipeline(blocking), Result::Success);
  VkDeviceSize off = 0;
  ASSERT_EQ(cb_.bindVertexBuffers(0, {&vb_, 1}, {&off, 1}), Result::Success);
  ASSERT_EQ(cb_.draw(3), Result::Success);
  ASSERT_EQ(cb_.endRendering(), Result::Success);
  ASSERT_EQ(cb_.end(), Result::Success);
  Fence f;
  ASSERT_EQ(d().createFence({}, &f), Result::Success);
  ASSERT_EQ(d().getQueue().submit(cb_, f), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Pending);
  EXPECT_EQ(d().waitForFences(f, true, 0), Result::Timeout);
  EXPECT_EQ(d().getFenceStatus(f), Result::NotReady);
  expectError(d().destroyBuffer(vb_), ValidationId::ObjectInUse, "destroyBuffer");
  expectError(d().destroyPipeline(blocking), ValidationId::ObjectInUse, "destroyPipeline");
  expectError(d().destroyImage(t_.color[0]), ValidationId::ObjectInUse, "destroyImage");
  expectError(d().destroyImageView(t_.colorViews[0]), ValidationId::ObjectInUse, "destroyImageView");
  expectError(d().destroyCommandPool(pool_), ValidationId::ObjectInUse, "destroyCommandPool");
  expectError(d().freeCommandBuffers(pool_, cb_), ValidationId::ObjectInUse, "freeCommandBuffers");
  expectError(d().destroyFence(f), ValidationId::ObjectInUse, "destroyFence");
  expectError(d().resetFences(f), ValidationId::FenceResetPending, "resetFences");
  expectError(cb_.reset(), ValidationId::CommandBufferPending, "reset");
  expectError(cb_.begin(), ValidationId::CommandBufferNotInitial, "begin");
  expectError(d().getQueue().submit(cb_), ValidationId::SubmitAlreadyPending, "submit");
  release = true;
  ASSERT_EQ(d().waitForFences(f), Result::Success);
  EXPECT_EQ(cb_.state(), CommandBufferState::Executable);
  EXPECT_EQ(d().destroyPipeline(blocking), Result::Success);
  // The recorded buffer now refers to a destroyed pipeline.
  ASSERT_EQ(d().resetFences(f), Result::Success);
  expectError(d().getQueue().submit(cb_, f), ValidationId::SubmitStaleReference, "submit");
  EXPECT_NE(d().lastError().message.find("pipeline"), std::string::npos);
  EXPECT_EQ(d().destroyFence(f), Result::Success);
}

TEST_F(Misuse, SubmittingAPendingBufferTwiceAndFenceRules) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  recordTriangle(cb_, VK_IMAGE_LAYOUT_UNDEFINED);
  ASSERT_EQ(cb_.end(), Result::Success);
  const CommandBuffer twice[2] = {cb_, cb_};
  expectError(d().getQueue().submit(twice), ValidationId::SubmitAlreadyPending, "submit");
  Fence f;
  ASSERT_EQ(d().createFence({VK_FENCE_CREATE_SIGNALED_BIT}, &f), Result::Success);
  expectError(d().getQueue().submit(cb_, f), ValidationId::FenceNotUnsignaled, "submit");
  ASSERT_EQ(d().resetFences(f), Result::Success);
  // Waiting on a fence nothing will signal returns at once instead of hanging.
  EXPECT_EQ(d().waitForFences(f, true, 1000000000ull), Result::Timeout);
  EXPECT_EQ(d().lastError().id, ValidationId::FenceNeverSignaled);
  EXPECT_EQ(d().getFenceStatus(f), Result::NotReady);
  ASSERT_EQ(d().getQueue().submit(cb_, f), Result::Success);
  ASSERT_EQ(d().waitForFences(f), Result::Success);
}

TEST_F(Misuse, WrongImageLayoutIsCaughtAtSubmit) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  // The image is UNDEFINED, but the barrier claims TRANSFER_SRC.
  ImageMemoryBarrier b{t_.color[0], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
                       {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  ASSERT_EQ(cb_.pipelineBarrier({&b, 1}), Result::Success);
  ASSERT_EQ(cb_.end(), Result::Success);
  expectError(d().getQueue().submit(cb_), ValidationId::ImageLayoutMismatch, "submit");
  // Rendering to an image that was never transitioned.
  ASSERT_EQ(cb_.begin(), Result::Success);
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  ASSERT_EQ(cb_.endRendering(), Result::Success);
  ASSERT_EQ(cb_.end(), Result::Success);
  expectError(d().getQueue().submit(cb_), ValidationId::ImageLayoutMismatch, "submit");
  EXPECT_NE(d().lastError().message.find("colour attachment"), std::string::npos);
}

TEST_F(Misuse, CopiesOutOfBounds) {
  Buffer small;
  ASSERT_EQ(d().createBuffer({64, VK_BUFFER_USAGE_TRANSFER_DST_BIT | VK_BUFFER_USAGE_TRANSFER_SRC_BIT}, &small), Result::Success);
  Buffer big;
  ASSERT_EQ(d().createBuffer({4096, VK_BUFFER_USAGE_TRANSFER_SRC_BIT}, &big), Result::Success);
  ASSERT_EQ(cb_.begin(), Result::Success);
  VkBufferImageCopy c{};
  c.imageSubresource = {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0, 1};
  c.imageExtent = {16, 16, 1};
  expectError(cb_.copyImageToBuffer(t_.color[0], VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, small, {&c, 1}),
              ValidationId::CopyRegionInvalid, "copyImageToBuffer");
  c.imageOffset = {8, 8, 0};
  expectError(cb_.copyBufferToImage(big, t_.color[0], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {&c, 1}),
              ValidationId::CopyRegionInvalid, "copyBufferToImage");
  c.imageOffset = {0, 0, 0};
  c.imageSubresource.aspectMask = VK_IMAGE_ASPECT_DEPTH_BIT;
  expectError(cb_.copyBufferToImage(big, t_.color[0], VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {&c, 1}),
              ValidationId::CopyAspectInvalid, "copyBufferToImage");
  c.imageSubresource.aspectMask = VK_IMAGE_ASPECT_COLOR_BIT;
  expectError(cb_.copyBufferToImage(big, t_.color[0], VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {&c, 1}),
              ValidationId::ImageLayoutInvalid, "copyBufferToImage");
  const VkBufferCopy bc{0, 32, 64};
  expectError(cb_.copyBuffer(big, small, {&bc, 1}), ValidationId::CopyRegionInvalid, "copyBuffer");
  expectError(cb_.copyBuffer(small, big, {&bc, 1}), ValidationId::BufferUsageMissing, "copyBuffer");
  expectError(cb_.fillBuffer(small, 2, 8, 0), ValidationId::BufferRangeOutOfBounds, "fillBuffer");
  ImageMemoryBarrier bad{t_.color[0], VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, {VK_IMAGE_ASPECT_COLOR_BIT, 1, 1, 0, 1}};
  expectError(cb_.pipelineBarrier({&bad, 1}), ValidationId::SubresourceRangeInvalid, "pipelineBarrier");
  bad.subresourceRange.baseMipLevel = 0;
  bad.newLayout = VK_IMAGE_LAYOUT_UNDEFINED;
  expectError(cb_.pipelineBarrier({&bad, 1}), ValidationId::BarrierInvalid, "pipelineBarrier");
  ASSERT_EQ(d().destroyBuffer(small), Result::Success);
  ASSERT_EQ(d().destroyBuffer(big), Result::Success);
}

TEST_F(Misuse, TransferCommandsInsideRendering) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  ImageMemoryBarrier b{t_.color[0], VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  expectError(cb_.pipelineBarrier({&b, 1}), ValidationId::RenderingCommandInside, "pipelineBarrier");
}

TEST_F(Misuse, DescriptorsAndPushConstants) {
  DescriptorSetLayout sl;
  ASSERT_EQ(d().createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}, {1, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER}}}, &sl),
            Result::Success);
  DescriptorSetLayout dup;
  expectError(d().createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}, {0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &dup),
              ValidationId::DescriptorLayoutInvalid, "createDescriptorSetLayout");
  expectError(d().createDescriptorSetLayout({{{99, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &dup),
              ValidationId::DescriptorLayoutInvalid, "createDescriptorSetLayout");
  DescriptorSet set;
  ASSERT_EQ(d().allocateDescriptorSets({{sl}}, &set), Result::Success);
  Buffer ub = h_.buffer(std::vector<float>(64, 0.0f), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT);
  WriteDescriptorSet w;
  w.dstSet = set;
  w.dstBinding = 5;
  w.bufferInfo = {ub, 0, VK_WHOLE_SIZE};
  expectError(d().updateDescriptorSets({&w, 1}), ValidationId::DescriptorBindingOutOfRange, "updateDescriptorSets");
  w.dstBinding = 1;
  expectError(d().updateDescriptorSets({&w, 1}), ValidationId::DescriptorTypeMismatch, "updateDescriptorSets");
  w.dstBinding = 0;
  w.bufferInfo.offset = 4;
  expectError(d().updateDescriptorSets({&w, 1}), ValidationId::DescriptorOffsetAlignment, "updateDescriptorSets");
  w.bufferInfo = {ub, 0, 100000};
  expectError(d().updateDescriptorSets({&w, 1}), ValidationId::BufferRangeOutOfBounds, "updateDescriptorSets");
  w.bufferInfo = {vb_, 0, VK_WHOLE_SIZE};
  expectError(d().updateDescriptorSets({&w, 1}), ValidationId::BufferUsageMissing, "updateDescriptorSets");
  PipelineLayout pl;
  ASSERT_EQ(d().createPipelineLayout({{sl}, 16}, &pl), Result::Success);
  ASSERT_EQ(cb_.begin(), Result::Success);
  expectError(cb_.bindDescriptorSets(pl, 0, {&set, 1}), ValidationId::DescriptorNotWritten, "bindDescriptorSets");
  expectError(cb_.bindDescriptorSets(pl, 1, {&set, 1}), ValidationId::DescriptorSetIndexOutOfRange, "bindDescriptorSets");
  const std::array<std::byte, 8> data{};
  expectError(cb_.pushConstants(pl, 12, data), ValidationId::PushConstantRangeInvalid, "pushConstants");
  expectError(cb_.pushConstants(pl, 2, std::span(data).first(4)), ValidationId::PushConstantRangeInvalid, "pushConstants");
  PipelineLayout tooBig;
  expectError(d().createPipelineLayout({{}, 512}, &tooBig), ValidationId::PipelineLayoutInvalid, "createPipelineLayout");
  // A draw whose pipeline layout has a set that was never bound.
  GraphicsPipelineCreateInfo info = withColorVertexInput(h_.pipelineInfo(t_));
  info.layout = pl;
  Pipeline p = h_.pipeline<ClipSpaceColorVS<>, ColorFS>(info);
  ASSERT_EQ(cb_.reset(), Result::Success);
  ASSERT_EQ(cb_.begin(), Result::Success);
  ASSERT_EQ(cb_.beginRendering(renderingInfo()), Result::Success);
  ASSERT_EQ(cb_.setViewport({0, 0, 16, 16, 0, 1}), Result::Success);
  ASSERT_EQ(cb_.setScissor({{0, 0}, {16, 16}}), Result::Success);
  ASSERT_EQ(cb_.bindPipeline(p), Result::Success);
  VkDeviceSize off = 0;
  ASSERT_EQ(cb_.bindVertexBuffers(0, {&vb_, 1}, {&off, 1}), Result::Success);
  expectError(cb_.draw(3), ValidationId::DescriptorSetNotBound, "draw");
}

TEST_F(Misuse, PipelineCreateInfoErrors) {
  GraphicsPipelineCreateInfo info = withColorVertexInput(h_.pipelineInfo(t_));
  Pipeline p;
  auto create = [&](const GraphicsPipelineCreateInfo& i) {
    return d().createGraphicsPipeline(i, ClipSpaceColorVS<>{}, ColorFS{}, &p);
  };
  GraphicsPipelineCreateInfo bad = info;
  bad.inputAssembly.primitiveRestartEnable = true;
  expectError(create(bad), ValidationId::PipelinePrimitiveRestartList, "createGraphicsPipeline");
  bad = info;
  bad.inputAssembly.topology = VK_PRIMITIVE_TOPOLOGY_PATCH_LIST;
  expectError(create(bad), ValidationId::PipelineTopologyUnsupported, "createGraphicsPipeline");
  bad = info;
  bad.vertexAttributes[1].binding = 3;
  expectError(create(bad), ValidationId::PipelineVertexInputInvalid, "createGraphicsPipeline");
  bad = info;
  bad.vertexAttributes[1].format = VK_FORMAT_R64_SFLOAT;
  expectError(create(bad), ValidationId::PipelineVertexInputInvalid, "createGraphicsPipeline");
  bad = info;
  bad.rasterization.lineWidth = 0.0f;
  expectError(create(bad), ValidationId::PipelineRasterizationInvalid, "createGraphicsPipeline");
  bad = info;
  VkPipelineColorBlendAttachmentState dual{};
  dual.blendEnable = VK_TRUE;
  dual.srcColorBlendFactor = VK_BLEND_FACTOR_SRC1_COLOR;
  bad.colorBlendAttachments = {dual};
  expectError(create(bad), ValidationId::PipelineBlendInvalid, "createGraphicsPipeline");
  bad = info;
  bad.colorBlendAttachments = {{}, {}};
  expectError(create(bad), ValidationId::PipelineBlendInvalid, "createGraphicsPipeline");
  bad = info;
  bad.rendering.colorAttachmentFormats = {VK_FORMAT_D32_SFLOAT};
  expectError(create(bad), ValidationId::PipelineRenderingFormatInvalid, "createGraphicsPipeline");
  bad = info;
  bad.dynamicStates.push_back(VK_DYNAMIC_STATE_CULL_MODE);
  expectError(create(bad), ValidationId::PipelineDynamicStateInvalid, "createGraphicsPipeline");
  bad = info;
  bad.layout = {};
  expectError(create(bad), ValidationId::InvalidHandle, "createGraphicsPipeline");
  bad = info;
  bad.depthStencil.depthTestEnable = true;
  bad.depthStencil.depthCompareOp = VkCompareOp(42);
  expectError(create(bad), ValidationId::PipelineDepthStencilInvalid, "createGraphicsPipeline");
}

TEST_F(Misuse, RenderingAttachmentErrors) {
  ASSERT_EQ(cb_.begin(), Result::Success);
  RenderingInfo ri = renderingInfo();
  ri.renderArea.extent = {32, 16};  // larger than the 16x16 attachment
  expectError(cb_.beginRendering(ri), ValidationId::RenderingAttachmentInvalid, "beginRendering");
  ri = renderingInfo();
  ri.colorAttachments[0].imageLayout = VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL;
  expectError(cb_.beginRendering(ri), ValidationId::ImageLayoutInvalid, "beginRendering");
  // Enums by name, with their value.
  EXPECT_NE(d().lastError().message.find("imageLayout TransferSrcOptimal (6)"), std::string::npos) << d().lastError().message;
  ri = renderingInfo();
  ri.depthAttachment.imageView = t_.colorViews[0];  // a colour image as depth
  ri.depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  expectError(cb_.beginRendering(ri), ValidationId::ImageUsageMissing, "beginRendering");
  ri = renderingInfo();
  ri.renderArea.extent = {0, 0};
  expectError(cb_.beginRendering(ri), ValidationId::RenderingAttachmentInvalid, "beginRendering");
}

TEST_F(Misuse, DebugCallbackSeesEveryError) {
  std::vector<ValidationId> seen;
  DeviceCreateInfo info;
  info.debugCallback = [&](const ValidationError& e) { seen.push_back(e.id); };
  auto dev = Device::create(info);
  Buffer b;
  EXPECT_EQ(dev->createBuffer({0, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &b), Result::ErrorValidation);
  void* mapped = nullptr;
  EXPECT_EQ(dev->mapBuffer(b, &mapped), Result::ErrorValidation);  // b stayed null
  ASSERT_EQ(seen.size(), 2u);
  EXPECT_EQ(seen[0], ValidationId::BufferSizeZero);
  EXPECT_EQ(seen[1], ValidationId::InvalidHandle);
  // Errors are per device: this device's error is not the other's.
  EXPECT_EQ(d().lastError().id, ValidationId::None);
  // A later success leaves it (as errno); clearLastError resets it.
  Buffer ok;
  ASSERT_EQ(dev->createBuffer({16, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &ok), Result::Success);
  EXPECT_EQ(dev->lastError().id, ValidationId::InvalidHandle);
  dev->clearLastError();
  EXPECT_EQ(dev->lastError().id, ValidationId::None);
  EXPECT_EQ(dev->destroyBuffer(ok), Result::Success);
}

TEST_F(Misuse, HandlesOutliveTheDevice) {
  CommandBuffer orphan;
  Queue queue;
  {
    auto dev = Device::create({});
    CommandPool pool;
    ASSERT_EQ(dev->createCommandPool({}, &pool), Result::Success);
    ASSERT_EQ(dev->allocateCommandBuffers({pool, 1}, &orphan), Result::Success);
    queue = dev->getQueue();
  }
  EXPECT_EQ(orphan.begin(), Result::ErrorDeviceLost);
  EXPECT_EQ(orphan.state(), CommandBufferState::Invalid);
  EXPECT_EQ(queue.submit(orphan), Result::ErrorDeviceLost);
  CommandBuffer null;
  EXPECT_EQ(null.begin(), Result::ErrorValidation);
  EXPECT_EQ(d().getQueue().submit(null), Result::ErrorValidation);
}

}  // namespace
}  // namespace softvk::test
