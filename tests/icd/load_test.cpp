// Load: a soak of thousands of frames that create and destroy every kind of
// object, with device memory and resident memory measured, and command
// buffers recorded from several threads at once. Run in every build: under
// ASan LeakSanitizer checks for leaks at exit, under TSan the threads are
// checked for races.
#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "softvk/readback.hpp"
#include "softvk/shaders/basic.hpp"
#include "softvk/softvk.hpp"
#include "support/harness.hpp"

namespace softvk {
namespace {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

// VmRSS or VmHWM of this process in KiB, from /proc/self/status.
uint64_t statusKiB(const std::string& field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stoull(line.substr(field.size() + 1));
  }
  return 0;
}

// One complete frame through the public API, every object created for it
// and destroyed after it: target image and view, vertex and uniform buffers,
// sampler, descriptor set layout and set, pipeline layout, pipeline, command
// buffer and fence. The triangle covers the centre of the target; returns
// an empty string when the centre has `color` and the corner the clear
// colour, else what went wrong. `queueMutex` (optional) is held around each
// use of the queue: Vulkan's queues are externally synchronized.
struct FrameSpec {
  uint32_t width = 32, height = 32;
  std::array<uint8_t, 4> color{255, 0, 0, 255};
};

// A frame's objects, and its command buffer recorded (and ended).
struct RecordedFrame {
  Image image;
  ImageView view;
  Buffer vb, ub;
  Sampler sampler;
  DescriptorSetLayout setLayout;
  DescriptorSet set;
  PipelineLayout layout;
  Pipeline pipeline;
  CommandBuffer cb;
};

std::string recordFrame(Device& d, CommandPool pool, const FrameSpec& f, bool oneTimeSubmit, RecordedFrame& r, uint32_t instances = 1) {
  auto failed = [&](const char* what) { return std::string(what) + ": " + d.lastError().message; };
  if (d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {f.width, f.height}, 1, 1,
                     VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT},
                    &r.image) != Result::Success) {
    return failed("createImage");
  }
  if (d.createImageView({r.image}, &r.view) != Result::Success) return failed("createImageView");
  const std::array<float, 4> c{f.color[0] / 255.0f, f.color[1] / 255.0f, f.color[2] / 255.0f, f.color[3] / 255.0f};
  const std::vector<test::ColorVertex> vertices = {{-0.8f, -0.8f, 0.5f, 1, c[0], c[1], c[2], c[3]},
                                                   {0.8f, -0.8f, 0.5f, 1, c[0], c[1], c[2], c[3]},
                                                   {0.0f, 0.9f, 0.5f, 1, c[0], c[1], c[2], c[3]}};
  if (createBufferWithData(d, std::as_bytes(std::span(vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &r.vb) != Result::Success) {
    return failed("createBufferWithData(vertices)");
  }
  const std::array<float, 16> uniforms{};
  if (createBufferWithData(d, std::as_bytes(std::span(uniforms)), VK_BUFFER_USAGE_UNIFORM_BUFFER_BIT, &r.ub) != Result::Success) {
    return failed("createBufferWithData(uniforms)");
  }
  if (d.createSampler({}, &r.sampler) != Result::Success) return failed("createSampler");
  if (d.createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER}}}, &r.setLayout) != Result::Success) {
    return failed("createDescriptorSetLayout");
  }
  if (d.allocateDescriptorSets({{r.setLayout}}, &r.set) != Result::Success) return failed("allocateDescriptorSets");
  WriteDescriptorSet write;
  write.dstSet = r.set;
  write.bufferInfo = {r.ub, 0, VK_WHOLE_SIZE};
  if (d.updateDescriptorSets({&write, 1}) != Result::Success) return failed("updateDescriptorSets");
  if (d.createPipelineLayout({{r.setLayout}, 16}, &r.layout) != Result::Success) return failed("createPipelineLayout");
  GraphicsPipelineCreateInfo pi;
  pi.vertexBindings = {{0, sizeof(test::ColorVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  pi.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
  pi.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  pi.layout = r.layout;
  if (d.createGraphicsPipeline(pi, shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, &r.pipeline) != Result::Success) {
    return failed("createGraphicsPipeline");
  }
  if (d.allocateCommandBuffers({pool, 1}, &r.cb) != Result::Success) return failed("allocateCommandBuffers");
  const VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  const ImageMemoryBarrier toAttachment{r.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, all};
  RenderingInfo ri;
  ri.renderArea = {{0, 0}, {f.width, f.height}};
  RenderingAttachmentInfo a;
  a.imageView = r.view;
  a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  a.clearValue.color = {{0.0f, 0.0f, 1.0f, 1.0f}};
  ri.colorAttachments = {a};
  const VkDeviceSize zero = 0;
  const std::array<std::byte, 16> push{};
  if (r.cb.begin(oneTimeSubmit) != Result::Success || r.cb.pipelineBarrier({&toAttachment, 1}) != Result::Success ||
      r.cb.beginRendering(ri) != Result::Success || r.cb.bindPipeline(r.pipeline) != Result::Success ||
      r.cb.bindVertexBuffers(0, {&r.vb, 1}, {&zero, 1}) != Result::Success ||
      r.cb.bindDescriptorSets(r.layout, 0, {&r.set, 1}) != Result::Success || r.cb.pushConstants(r.layout, 0, push) != Result::Success ||
      r.cb.setViewport({0, 0, static_cast<float>(f.width), static_cast<float>(f.height), 0, 1}) != Result::Success ||
      r.cb.setScissor({{0, 0}, {f.width, f.height}}) != Result::Success || r.cb.draw(3, instances) != Result::Success ||
      r.cb.endRendering() != Result::Success || r.cb.end() != Result::Success) {
    return failed("recording");
  }
  return {};
}

std::string renderFrame(Device& d, CommandPool pool, const FrameSpec& f, std::mutex* queueMutex = nullptr) {
  auto queueLock = [&] { return queueMutex ? std::unique_lock(*queueMutex) : std::unique_lock<std::mutex>(); };
  auto failed = [&](const char* what) { return std::string(what) + ": " + d.lastError().message; };
  RecordedFrame r;
  if (std::string e = recordFrame(d, pool, f, true, r); !e.empty()) return e;
  Fence fence;
  if (d.createFence({}, &fence) != Result::Success) return failed("createFence");
  Result submitted;
  {
    auto lock = queueLock();
    submitted = d.getQueue().submit(r.cb, fence);
  }
  if (submitted != Result::Success) return failed("submit");
  if (d.waitForFences(fence) != Result::Success) return failed("waitForFences");
  std::vector<std::byte> texels;
  if (auto lock = queueLock(); readImage(d, r.image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, texels) != Result::Success) {
    return failed("readImage");
  }
  const size_t centre = (size_t{f.height / 2} * f.width + f.width / 2) * 4;
  for (int k = 0; k < 4; ++k) {
    if (static_cast<uint8_t>(texels[centre + k]) != f.color[k]) return "the centre pixel has the wrong colour";
  }
  if (static_cast<uint8_t>(texels[2]) != 255 || static_cast<uint8_t>(texels[0]) != 0) return "the corner pixel is not the clear colour";
  if (d.freeCommandBuffers(pool, r.cb) != Result::Success || d.destroyFence(fence) != Result::Success ||
      d.destroyPipeline(r.pipeline) != Result::Success || d.destroyPipelineLayout(r.layout) != Result::Success ||
      d.freeDescriptorSets(r.set) != Result::Success || d.destroyDescriptorSetLayout(r.setLayout) != Result::Success ||
      d.destroySampler(r.sampler) != Result::Success || d.destroyBuffer(r.vb) != Result::Success ||
      d.destroyBuffer(r.ub) != Result::Success || d.destroyImageView(r.view) != Result::Success ||
      d.destroyImage(r.image) != Result::Success) {
    return failed("destroying");
  }
  return {};
}

std::unique_ptr<Device> deviceCountingLeftovers(uint32_t workers, std::atomic<int>& leftovers) {
  DeviceCreateInfo info;
  info.workerCount = workers;
  info.debugCallback = [&leftovers](const ValidationError& e) {
    if (e.id == ValidationId::DeviceHasLiveObjects) ++leftovers;
  };
  return Device::create(info);
}

TEST(Load, SoakOfFramesCreatingAndDestroyingEverythingStaysFlat) {
  const int frames = kSanitized ? 2000 : 10000;
  std::atomic<int> leftovers{0};
  {
    auto device = deviceCountingLeftovers(2, leftovers);
    ASSERT_TRUE(device);
    Device& d = *device;
    CommandPool pool;
    ASSERT_EQ(d.createCommandPool({}, &pool), Result::Success);
    uint64_t rssAfterWarmup = 0;
    for (int i = 0; i < frames; ++i) {
      FrameSpec f;
      f.width = 16 + 8 * static_cast<uint32_t>(i % 7);  // sizes vary, so freed blocks must be reused
      f.height = 16 + 8 * static_cast<uint32_t>(i % 5);
      f.color = {static_cast<uint8_t>(i % 256), static_cast<uint8_t>(255 - i % 256), 0, 255};
      const std::string error = renderFrame(d, pool, f);
      ASSERT_EQ(error, "") << "frame " << i;
      ASSERT_EQ(d.memoryInUse(), 0u) << "device memory left in use after frame " << i;
      if (i == frames / 10) rssAfterWarmup = statusKiB("VmRSS");
    }
    const uint64_t rssAtEnd = statusKiB("VmRSS");
    std::printf("soak: %d frames; VmRSS after %d frames %llu KiB, at the end %llu KiB (growth %lld KiB); VmHWM %llu KiB\n", frames,
                frames / 10, static_cast<unsigned long long>(rssAfterWarmup), static_cast<unsigned long long>(rssAtEnd),
                static_cast<long long>(rssAtEnd) - static_cast<long long>(rssAfterWarmup),
                static_cast<unsigned long long>(statusKiB("VmHWM")));
    // Sanitizers keep freed memory in quarantine; there LeakSanitizer checks instead.
    if (!kSanitized) {
      EXPECT_LT(rssAtEnd, rssAfterWarmup + 4096) << "resident memory grew by more than 4 MiB";
    }
    ASSERT_EQ(d.destroyCommandPool(pool), Result::Success);
  }
  EXPECT_EQ(leftovers.load(), 0) << "objects were alive when the device was destroyed";
}

TEST(Load, CommandBuffersRecordedFromSeveralThreadsAtOnce) {
  constexpr int kThreads = 4;
  const int framesPerThread = kSanitized ? 40 : 200;
  std::atomic<int> leftovers{0};
  {
    auto device = deviceCountingLeftovers(2, leftovers);
    ASSERT_TRUE(device);
    Device& d = *device;
    std::mutex queueMutex;  // Vulkan: a queue is externally synchronized
    std::vector<std::string> errors(kThreads);
    std::vector<std::thread> threads;
    for (int t = 0; t < kThreads; ++t) {
      threads.emplace_back([&, t] {
        CommandPool pool;  // one pool per thread: pools are externally synchronized too
        if (d.createCommandPool({}, &pool) != Result::Success) {
          errors[t] = "createCommandPool";
          return;
        }
        for (int i = 0; i < framesPerThread && errors[t].empty(); ++i) {
          FrameSpec f;
          f.width = 24 + 8 * static_cast<uint32_t>(t);
          f.color = {static_cast<uint8_t>(60 * t), static_cast<uint8_t>(i % 256), 128, 255};
          errors[t] = renderFrame(d, pool, f, &queueMutex);
          if (!errors[t].empty()) errors[t] = "frame " + std::to_string(i) + ": " + errors[t];
        }
        if (d.destroyCommandPool(pool) != Result::Success && errors[t].empty()) errors[t] = "destroyCommandPool";
      });
    }
    for (std::thread& th : threads) th.join();
    for (int t = 0; t < kThreads; ++t) EXPECT_EQ(errors[t], "") << "thread " << t;
    EXPECT_EQ(d.memoryInUse(), 0u);
  }
  EXPECT_EQ(leftovers.load(), 0);
}

// Recording calls on separate command buffers do not exclude each other:
// thread A's recording error reaches the debug callback, which runs inside
// A's recording call and waits there until thread B has recorded into its
// own command buffer. Under a device-wide lock B would wait for A, and A's
// wait would time out.
thread_local bool tlsIsThreadA = false;

TEST(Load, RecordingOnSeparateCommandBuffersRunsInParallel) {
  std::atomic<bool> aInCallback{false}, bRecorded{false}, bSeenFromCallback{false};
  DeviceCreateInfo info;
  info.debugCallback = [&](const ValidationError&) {
    if (!tlsIsThreadA) return;
    aInCallback = true;
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
    while (!bRecorded && std::chrono::steady_clock::now() < until) std::this_thread::yield();
    bSeenFromCallback = bRecorded.load();
  };
  auto device = Device::create(info);
  ASSERT_TRUE(device);
  CommandPool poolA, poolB;
  CommandBuffer a, b;
  ASSERT_EQ(device->createCommandPool({}, &poolA), Result::Success);
  ASSERT_EQ(device->createCommandPool({}, &poolB), Result::Success);
  ASSERT_EQ(device->allocateCommandBuffers({poolA, 1}, &a), Result::Success);
  ASSERT_EQ(device->allocateCommandBuffers({poolB, 1}, &b), Result::Success);
  ASSERT_EQ(a.begin(), Result::Success);
  ASSERT_EQ(b.begin(), Result::Success);
  Result aResult = Result::Success;
  std::thread ta([&] {
    tlsIsThreadA = true;
    aResult = a.bindPipeline(Pipeline{});  // a null pipeline: a validation error
  });
  while (!aInCallback) std::this_thread::yield();
  EXPECT_EQ(b.setViewport(VkViewport{0, 0, 16, 16, 0, 1}), Result::Success);
  bRecorded = true;
  ta.join();
  EXPECT_EQ(aResult, Result::ErrorValidation);
  EXPECT_TRUE(bSeenFromCallback) << "thread B's recording call waited for thread A's";
  EXPECT_EQ(b.end(), Result::Success);
}

// Destroying the device while another thread submits: the submit gets
// ErrorDeviceLost, or runs to its end before anything is freed (ASan and
// TSan watch the frames' buffers).
TEST(Load, DestroyingTheDeviceWhileAnotherThreadSubmits) {
  const int rounds = kSanitized ? 10 : 40;
  for (int round = 0; round < rounds; ++round) {
    DeviceCreateInfo info;
    info.workerCount = 2;
    auto device = Device::create(info);
    ASSERT_TRUE(device);
    CommandPool pool;
    ASSERT_EQ(device->createCommandPool({}, &pool), Result::Success);
    std::array<RecordedFrame, 4> frames;  // one is always free to submit
    FrameSpec spec;
    spec.width = spec.height = 512;  // 1 MiB images: mapped pages, unmapped when freed
    for (RecordedFrame& f : frames) ASSERT_EQ(recordFrame(*device, pool, spec, false, f), "");
    Queue queue = device->getQueue();
    std::atomic<int> submitted{0};
    std::atomic<bool> lost{false};
    std::thread submitter([&] {
      for (size_t i = 0;; ++i) {
        const Result r = queue.submit(frames[i % frames.size()].cb);  // ErrorValidation while it is pending
        if (r == Result::Success) ++submitted;
        if (r == Result::ErrorDeviceLost) break;
      }
      lost = true;
    });
    while (submitted.load() < 1 + round % 7) std::this_thread::yield();
    device.reset();
    submitter.join();
    EXPECT_TRUE(lost.load());
    for (RecordedFrame& f : frames) EXPECT_EQ(f.cb.state(), CommandBufferState::Invalid);
  }
}

// A runaway submission (2^24 instances of a triangle over the target:
// minutes of work) is abandoned at the device's submit timeout, and the
// device is lost, saying why.
TEST(Load, ASubmissionOverTheTimeoutLosesTheDevice) {
  DeviceCreateInfo info;
  info.workerCount = 2;
  info.submitTimeoutMs = 100;
  auto device = Device::create(info);
  ASSERT_TRUE(device);
  CommandPool pool;
  ASSERT_EQ(device->createCommandPool({}, &pool), Result::Success);
  RecordedFrame frame;
  FrameSpec spec;
  spec.width = spec.height = 64;
  ASSERT_EQ(recordFrame(*device, pool, spec, false, frame, 1u << 24), "");
  Fence fence;
  ASSERT_EQ(device->createFence({}, &fence), Result::Success);
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(device->getQueue().submit(frame.cb, fence), Result::Success);
  EXPECT_EQ(device->waitForFences(fence), Result::ErrorDeviceLost);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_LT(seconds, 30.0);  // not a timing assertion: without the timeout this runs for minutes
  EXPECT_EQ(device->lastError().message,
            "waitForFences: the device is lost: a submission ran over DeviceCreateInfo::submitTimeoutMs (100 ms)");
  EXPECT_EQ(device->getQueue().submit(frame.cb), Result::ErrorDeviceLost);
  EXPECT_EQ(device->waitIdle(), Result::ErrorDeviceLost);
}

}  // namespace
}  // namespace softvk
