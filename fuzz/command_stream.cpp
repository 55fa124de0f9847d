// The command-stream interpreter (see command_stream.hpp).
//
// Sizes are kept small so an input runs in milliseconds: images up to 69×69,
// buffers up to 64 KiB, draws up to 255 vertices and 4 instances, a device
// memory budget of 8 MiB. The only large counts are the ones the device must
// reject (over maxDrawCount, maxInstanceCount or maxDrawInvocations).
#include "command_stream.hpp"

#include <algorithm>
#include <array>
#include <functional>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <unordered_map>
#include <vector>
#include <atomic>

#include "softvk/readback.hpp"
#include "softvk/shaders/basic.hpp"
#include "softvk/softvk.hpp"

namespace softvk::fuzz {
namespace {

// Reads the input front to back; past the end every read is zero.
class Bytes {
 public:
  explicit Bytes(std::span<const uint8_t> b) : b_(b) {}
  bool empty() const { return pos_ >= b_.size(); }
  uint8_t u8() { return pos_ < b_.size() ? b_[pos_++] : uint8_t{0}; }
  uint16_t u16() {
    const uint32_t lo = u8();
    return static_cast<uint16_t>(lo | (uint32_t{u8()} << 8));
  }
  uint32_t u32() {
    const uint32_t lo = u16();
    return lo | (uint32_t{u16()} << 16);
  }
  bool flag() { return (u8() & 1) != 0; }
  template <class T, size_t N>
  T pick(const std::array<T, N>& values) { return values[u8() % N]; }
  // A float that is usually ordinary and sometimes special.
  float f32() {
    switch (u8() % 16) {
      case 0: return std::numeric_limits<float>::quiet_NaN();
      case 1: return std::numeric_limits<float>::infinity();
      case 2: return -std::numeric_limits<float>::infinity();
      case 3: return 1e30f;
      case 4: { const uint32_t v = u32(); float f; std::memcpy(&f, &v, 4); return f; }
      default: return static_cast<float>(static_cast<int8_t>(u8())) / 32.0f;
    }
  }

 private:
  std::span<const uint8_t> b_;
  size_t pos_ = 0;
};

constexpr std::array<VkFormat, 12> kFormats = {
    VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_UNORM,       VK_FORMAT_R8G8B8A8_SRGB,  VK_FORMAT_R16G16B16A16_SFLOAT,
    VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R8_UNORM,        VK_FORMAT_D32_SFLOAT,     VK_FORMAT_D24_UNORM_S8_UINT,
    VK_FORMAT_D16_UNORM,     VK_FORMAT_S8_UINT,              VK_FORMAT_UNDEFINED,      VK_FORMAT_R32G32B32_SFLOAT};
constexpr std::array<VkFormat, 6> kAttributeFormats = {VK_FORMAT_R32G32B32A32_SFLOAT, VK_FORMAT_R32G32_SFLOAT,
                                                       VK_FORMAT_R32G32B32_SFLOAT,    VK_FORMAT_R8G8B8A8_UNORM,
                                                       VK_FORMAT_R16G16_SFLOAT,       VK_FORMAT_D32_SFLOAT};
constexpr std::array<VkImageLayout, 8> kLayouts = {
    VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_GENERAL, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL,
    VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL,
    VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, VK_IMAGE_LAYOUT_PREINITIALIZED};
constexpr std::array<VkImageAspectFlags, 5> kAspects = {
    0, VK_IMAGE_ASPECT_COLOR_BIT, VK_IMAGE_ASPECT_DEPTH_BIT, VK_IMAGE_ASPECT_STENCIL_BIT,
    VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT};
constexpr std::array<VkDynamicState, 9> kDynamicStates = {
    VK_DYNAMIC_STATE_VIEWPORT,           VK_DYNAMIC_STATE_SCISSOR,           VK_DYNAMIC_STATE_LINE_WIDTH,
    VK_DYNAMIC_STATE_DEPTH_BIAS,         VK_DYNAMIC_STATE_BLEND_CONSTANTS,   VK_DYNAMIC_STATE_STENCIL_COMPARE_MASK,
    VK_DYNAMIC_STATE_STENCIL_WRITE_MASK, VK_DYNAMIC_STATE_STENCIL_REFERENCE, VK_DYNAMIC_STATE_DEPTH_BOUNDS};

// Live objects of one kind, and the handles of destroyed ones (kept to be
// used again: stale handles must be recognised).
template <class H>
struct Pool {
  std::vector<H> live;
  std::vector<H> dead;

  H pick(Bytes& in) {
    const uint8_t b = in.u8();
    if (!live.empty() && b < 200) return live[b % live.size()];
    if (!dead.empty() && b < 230) return dead[b % dead.size()];
    if (b < 245) return H{};
    return H{in.u8() % 8u, in.u8() % 4u + 1u};  // made up
  }
  void add(H h) { live.push_back(h); }
  void destroyed(H h) {
    if (auto it = std::find(live.begin(), live.end(), h); it != live.end()) live.erase(it);
    if (dead.size() < 16) dead.push_back(h);
  }
};

class Interpreter {
 public:
  explicit Interpreter(std::span<const uint8_t> bytes) : in_(bytes) {}

  CommandStreamResult run() {
    DeviceCreateInfo info;
    info.workerCount = in_.u8() % 3u;
    info.memoryBudget = 8u << 20;
    info.debugCallback = [this](const ValidationError& e) {
      if (e.id == ValidationId::None || e.message.empty()) emptyCallbackError_ = true;
    };
    device_ = Device::create(info);
    if (!device_) return fail("Device::create failed"), result_;
    queue_ = device_->getQueue();
    for (int step = 0; step < 4096 && !in_.empty() && result_.ok; ++step) one();
    if (result_.ok) finish();
    device_.reset();
    if (emptyCallbackError_) fail("the debug callback received an error without a ValidationId or message");
    return result_;
  }

 private:
  void fail(const std::string& what) {
    if (result_.ok) {
      result_.ok = false;
      result_.failure = what;
    }
  }

  // Every result is checked against the API's contract.
  Result check(Result r, const char* call, bool nullCommandBuffer = false) {
    ++result_.calls;
    if (r == Result::Success || r == Result::NotReady || r == Result::Timeout) return r;
    ++result_.failedCalls;
    switch (r) {
      case Result::ErrorValidation: {
        if (nullCommandBuffer) return r;  // no device to record the error on
        const ValidationError e = device_->lastError();
        if (e.id == ValidationId::None || e.message.empty()) {
          fail(std::string(call) + " returned ErrorValidation without a ValidationId and message");
        }
        return r;
      }
      case Result::ErrorOutOfDeviceMemory:
      case Result::ErrorOutOfHostMemory:
      case Result::ErrorFormatNotSupported: return r;
      default: fail(std::string(call) + " returned " + std::string(resultName(r))); return r;
    }
  }

  VkDeviceSize smallSize() {
    switch (in_.u8() % 8) {
      case 0: return 0;
      case 1: return VkDeviceSize{1} << 40;
      case 2: return in_.u32();
      default: return VkDeviceSize{in_.u16()} + 1;
    }
  }
  VkDeviceSize offset() {
    switch (in_.u8() % 8) {
      case 0: return VK_WHOLE_SIZE;
      case 1: return in_.u32();
      default: return VkDeviceSize{in_.u8()} * 4;
    }
  }
  uint32_t count(uint32_t small) {
    const DeviceLimits& l = device_->limits();
    switch (in_.u8() % 16) {
      case 0: return l.maxDrawCount + 1;
      case 1: return std::numeric_limits<uint32_t>::max();
      case 2: return l.maxDrawInvocations / 256 + 1;  // × the instance count below: over maxDrawInvocations
      default: return in_.u8() % (small + 1);
    }
  }
  VkRect2D rect() {
    VkRect2D r{};
    const bool wild = in_.u8() % 8 == 0;
    r.offset.x = wild ? static_cast<int32_t>(in_.u32()) : in_.u8() % 16;
    r.offset.y = wild ? -1 : in_.u8() % 16;
    r.extent = {wild ? in_.u32() : in_.u8() % 80u, in_.u8() % 80u};
    return r;
  }
  VkImageSubresourceRange range() {
    VkImageSubresourceRange r{};
    r.aspectMask = in_.pick(kAspects);
    r.baseMipLevel = in_.u8() % 3u;
    r.levelCount = in_.flag() ? VK_REMAINING_MIP_LEVELS : in_.u8() % 4u;
    r.baseArrayLayer = in_.u8() % 3u;
    r.layerCount = in_.flag() ? VK_REMAINING_ARRAY_LAYERS : in_.u8() % 3u;
    return r;
  }
  CommandBuffer& commandBuffer() {
    const uint8_t b = in_.u8();
    if (!cbs_.empty() && b < 220) return cbs_[b % cbs_.size()];
    if (!deadCbs_.empty() && b < 245) return deadCbs_[b % deadCbs_.size()];
    nullCb_ = CommandBuffer();
    return nullCb_;
  }

  void one() {
    Device& d = *device_;
    switch (in_.u8() % 52) {
      case 48: case 49: case 50: case 51: validFrame(); break;
      case 0: {
        BufferCreateInfo ci{smallSize(), in_.u8() % 2 ? in_.u32() : VkBufferUsageFlags{in_.u8()} & 0xe3u};
        Buffer b;
        if (check(d.createBuffer(ci, &b), "createBuffer") == Result::Success) {
          buffers_.add(b);
          bufferSizes_[b] = ci.size;
        }
        break;
      }
      case 1: destroyFrom(buffers_, &Device::destroyBuffer, "destroyBuffer"); break;
      case 2: writeBuffer(); break;
      case 3: {
        ImageCreateInfo ci;
        // Random enum values stay in 0..2^31-1, the range of a Vulkan enum (all a C caller can pass).
        ci.format = in_.u8() % 16 == 0 ? static_cast<VkFormat>(in_.u32() & 0x7fffffffu) : in_.pick(kFormats);
        ci.extent = {in_.u8() % 16 == 0 ? 20000u : in_.u8() % 70u, in_.u8() % 70u};
        ci.mipLevels = in_.u8() % 8u;
        ci.arrayLayers = in_.u8() % 3u;
        ci.usage = in_.u8() % 16 == 0 ? in_.u32() : VkImageUsageFlags{in_.u8()} & 0x37u;
        Image im;
        if (check(d.createImage(ci, &im), "createImage") == Result::Success) images_.add(im);
        break;
      }
      case 4: destroyFrom(images_, &Device::destroyImage, "destroyImage"); break;
      case 5: {
        ImageViewCreateInfo ci;
        ci.image = images_.pick(in_);
        ci.viewType = in_.u8() % 4 == 0 ? static_cast<VkImageViewType>(in_.u8() % 8) : VK_IMAGE_VIEW_TYPE_2D;
        ci.format = in_.u8() % 4 == 0 ? in_.pick(kFormats) : VK_FORMAT_UNDEFINED;
        ci.subresourceRange = in_.u8() % 2 ? range() : VkImageSubresourceRange{0, 0, 1, 0, 1};
        ImageView v;
        if (check(d.createImageView(ci, &v), "createImageView") == Result::Success) views_.add(v);
        break;
      }
      case 6: destroyFrom(views_, &Device::destroyImageView, "destroyImageView"); break;
      case 7: {
        SamplerCreateInfo ci;
        ci.magFilter = static_cast<VkFilter>(in_.u8() % 3);
        ci.minFilter = static_cast<VkFilter>(in_.u8() % 3);
        ci.mipmapMode = static_cast<VkSamplerMipmapMode>(in_.u8() % 3);
        ci.addressModeU = static_cast<VkSamplerAddressMode>(in_.u8() % 6);
        ci.addressModeV = static_cast<VkSamplerAddressMode>(in_.u8() % 6);
        ci.mipLodBias = in_.f32();
        ci.compareEnable = in_.flag();
        ci.compareOp = static_cast<VkCompareOp>(in_.u8() % 9);
        ci.minLod = in_.f32();
        ci.maxLod = in_.flag() ? VK_LOD_CLAMP_NONE : in_.f32();
        ci.borderColor = static_cast<VkBorderColor>(in_.u8() % 7);
        ci.lodPrecision = static_cast<LodPrecision>(in_.u8() % 3);
        Sampler s;
        if (check(d.createSampler(ci, &s), "createSampler") == Result::Success) samplers_.add(s);
        break;
      }
      case 8: destroyFrom(samplers_, &Device::destroySampler, "destroySampler"); break;
      case 9: {
        DescriptorSetLayoutCreateInfo ci;
        for (uint32_t i = 0, n = in_.u8() % 4u; i < n; ++i) {
          DescriptorSetLayoutBinding b;
          b.binding = in_.u8() % 20u;
          b.descriptorType = in_.u8() % 8 == 0 ? static_cast<VkDescriptorType>(in_.u8() % 12)
                             : in_.flag()      ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER
                                               : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
          ci.bindings.push_back(b);
        }
        DescriptorSetLayout l;
        if (check(d.createDescriptorSetLayout(ci, &l), "createDescriptorSetLayout") == Result::Success) setLayouts_.add(l);
        break;
      }
      case 10: destroyFrom(setLayouts_, &Device::destroyDescriptorSetLayout, "destroyDescriptorSetLayout"); break;
      case 11: {
        DescriptorSet s;
        if (check(d.allocateDescriptorSets({{setLayouts_.pick(in_)}}, &s), "allocateDescriptorSets") == Result::Success) sets_.add(s);
        break;
      }
      case 12: destroyFrom(sets_, &Device::freeDescriptorSets, "freeDescriptorSets"); break;
      case 13: {
        std::vector<WriteDescriptorSet> writes(in_.u8() % 3u);
        for (WriteDescriptorSet& w : writes) {
          w.dstSet = sets_.pick(in_);
          w.dstBinding = in_.u8() % 5u;
          w.descriptorType = in_.flag() ? VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER : VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
          w.bufferInfo = {buffers_.pick(in_), in_.flag() ? 0 : offset(), in_.flag() ? VK_WHOLE_SIZE : offset()};
          w.imageInfo = {samplers_.pick(in_), views_.pick(in_), in_.pick(kLayouts)};
        }
        check(d.updateDescriptorSets(writes), "updateDescriptorSets");
        break;
      }
      case 14: {
        PipelineLayoutCreateInfo ci;
        for (uint32_t i = 0, n = in_.u8() % 3u; i < n; ++i) ci.setLayouts.push_back(setLayouts_.pick(in_));
        ci.pushConstantSize = in_.flag() ? 0u : in_.u8() % 2 ? 64u : uint32_t{in_.u16()};
        PipelineLayout l;
        if (check(d.createPipelineLayout(ci, &l), "createPipelineLayout") == Result::Success) pipelineLayouts_.add(l);
        break;
      }
      case 15: destroyFrom(pipelineLayouts_, &Device::destroyPipelineLayout, "destroyPipelineLayout"); break;
      case 16: createPipeline(); break;
      case 17: destroyFrom(pipelines_, &Device::destroyPipeline, "destroyPipeline"); break;
      case 18: {
        CommandPool p;
        if (check(d.createCommandPool({}, &p), "createCommandPool") == Result::Success) pools_.add(p);
        break;
      }
      case 19: destroyFrom(pools_, &Device::destroyCommandPool, "destroyCommandPool"); break;
      case 20: {
        CommandBuffer cb;
        const CommandPool pool = pools_.pick(in_);
        if (check(d.allocateCommandBuffers({pool, 1}, &cb), "allocateCommandBuffers") == Result::Success && cbs_.size() < 8) {
          cbs_.push_back(cb);
          cbPools_.push_back(pool);
        }
        break;
      }
      case 21: {
        if (cbs_.empty()) break;
        const size_t i = in_.u8() % cbs_.size();
        const CommandBuffer copy = cbs_[i];
        // Now and then from another pool than its own: refused, and nothing freed.
        const CommandPool pool = in_.u8() < 32 ? pools_.pick(in_) : cbPools_[i];
        if (check(d.freeCommandBuffers(pool, cbs_[i]), "freeCommandBuffers") == Result::Success) {
          cbs_.erase(cbs_.begin() + static_cast<std::ptrdiff_t>(i));
          cbPools_.erase(cbPools_.begin() + static_cast<std::ptrdiff_t>(i));
          if (deadCbs_.size() < 8) deadCbs_.push_back(copy);
        }
        break;
      }
      case 22: {
        CommandBuffer& cb = commandBuffer();
        check(cb.begin(in_.flag()), "begin", !cb);
        break;
      }
      case 23: { CommandBuffer& cb = commandBuffer(); check(cb.end(), "end", !cb); break; }
      case 24: { CommandBuffer& cb = commandBuffer(); check(cb.reset(), "reset", !cb); break; }
      case 25: beginRendering(); break;
      case 26: { CommandBuffer& cb = commandBuffer(); check(cb.endRendering(), "endRendering", !cb); break; }
      case 27: { CommandBuffer& cb = commandBuffer(); check(cb.bindPipeline(pipelines_.pick(in_)), "bindPipeline", !cb); break; }
      case 28: {
        CommandBuffer& cb = commandBuffer();
        const uint32_t first = in_.u8() % 18u;
        std::vector<Buffer> bufs(in_.u8() % 3u);
        std::vector<VkDeviceSize> offsets(bufs.size());
        for (size_t i = 0; i < bufs.size(); ++i) {
          bufs[i] = buffers_.pick(in_);
          offsets[i] = in_.flag() ? 0 : offset();
        }
        if (in_.u8() % 16 == 0 && !offsets.empty()) offsets.pop_back();  // counts that disagree
        check(cb.bindVertexBuffers(first, bufs, offsets), "bindVertexBuffers", !cb);
        break;
      }
      case 29: {
        CommandBuffer& cb = commandBuffer();
        const Buffer b = buffers_.pick(in_);
        const VkDeviceSize off = in_.flag() ? 0 : offset();
        const VkIndexType type = in_.u8() % 8 == 0 ? static_cast<VkIndexType>(in_.u32() & 0x7fffffffu)
                                 : in_.flag()     ? VK_INDEX_TYPE_UINT16
                                                  : VK_INDEX_TYPE_UINT32;
        check(cb.bindIndexBuffer(b, off, type), "bindIndexBuffer", !cb);
        break;
      }
      case 30: {
        CommandBuffer& cb = commandBuffer();
        const PipelineLayout l = pipelineLayouts_.pick(in_);
        const uint32_t first = in_.u8() % 3u;
        std::vector<DescriptorSet> s(in_.u8() % 3u);
        for (DescriptorSet& x : s) x = sets_.pick(in_);
        check(cb.bindDescriptorSets(l, first, s), "bindDescriptorSets", !cb);
        break;
      }
      case 31: {
        CommandBuffer& cb = commandBuffer();
        const PipelineLayout l = pipelineLayouts_.pick(in_);
        const uint32_t off = in_.u8() % 4 == 0 ? in_.u8() : (in_.u8() % 8u) * 4u;
        std::vector<std::byte> data(in_.u8() % 4 == 0 ? in_.u16() % 300u : (in_.u8() % 17u) * 4u);
        for (std::byte& x : data) x = static_cast<std::byte>(in_.u8());
        check(cb.pushConstants(l, off, data), "pushConstants", !cb);
        break;
      }
      case 32: {
        CommandBuffer& cb = commandBuffer();
        const VkViewport v{in_.f32(), in_.f32(), in_.flag() ? 64.0f : in_.f32(), in_.flag() ? 64.0f : in_.f32(),
                           in_.flag() ? 0.0f : in_.f32(), in_.flag() ? 1.0f : in_.f32()};
        check(cb.setViewport(v), "setViewport", !cb);
        break;
      }
      case 33: { CommandBuffer& cb = commandBuffer(); check(cb.setScissor(rect()), "setScissor", !cb); break; }
      case 34: {
        CommandBuffer& cb = commandBuffer();
        switch (in_.u8() % 6) {
          case 0: {
            const float constant = in_.f32(), clamp = in_.f32(), slope = in_.f32();
            check(cb.setDepthBias(constant, clamp, slope), "setDepthBias", !cb);
            break;
          }
          case 1: check(cb.setBlendConstants({in_.f32(), in_.f32(), in_.f32(), in_.f32()}), "setBlendConstants", !cb); break;
          case 2: check(cb.setLineWidth(in_.flag() ? 1.0f : in_.f32()), "setLineWidth", !cb); break;
          case 3: { const uint32_t faces = in_.u8() % 5u; check(cb.setStencilReference(faces, in_.u8()), "setStencilReference", !cb); break; }
          case 4: { const uint32_t faces = in_.u8() % 5u; check(cb.setStencilCompareMask(faces, in_.u8()), "setStencilCompareMask", !cb); break; }
          default: { const uint32_t faces = in_.u8() % 5u; check(cb.setStencilWriteMask(faces, in_.u8()), "setStencilWriteMask", !cb); break; }
        }
        break;
      }
      case 35: case 36: {
        CommandBuffer& cb = commandBuffer();
        const uint32_t n = count(255);
        const uint32_t instances = in_.u8() % 16 == 0 ? device_->limits().maxInstanceCount + 1 : n > 255 ? 256u : in_.u8() % 5u;
        const uint32_t first = in_.u8() % 4 == 0 ? in_.u32() : in_.u8();
        if (in_.flag()) {
          check(cb.draw(n, instances, first, in_.u8()), "draw", !cb);
        } else {
          const int32_t vertexOffset = in_.u8() % 4 == 0 ? static_cast<int32_t>(in_.u32()) : static_cast<int8_t>(in_.u8());
          check(cb.drawIndexed(n, instances, first, vertexOffset, in_.u8()), "drawIndexed", !cb);
        }
        break;
      }
      case 37: {
        CommandBuffer& cb = commandBuffer();
        std::vector<ImageMemoryBarrier> barriers(in_.u8() % 3u);
        for (ImageMemoryBarrier& b : barriers) {
          b.image = images_.pick(in_);
          b.oldLayout = in_.pick(kLayouts);
          b.newLayout = in_.pick(kLayouts);
          if (in_.flag()) b.subresourceRange = range();
          else b.subresourceRange.aspectMask = in_.pick(kAspects);
        }
        check(cb.pipelineBarrier(barriers), "pipelineBarrier", !cb);
        break;
      }
      case 38: {
        CommandBuffer& cb = commandBuffer();
        const Buffer src = buffers_.pick(in_), dst = buffers_.pick(in_);
        std::vector<VkBufferCopy> regions(in_.u8() % 3u);
        for (VkBufferCopy& r : regions) r = {offset(), offset(), in_.flag() ? VkDeviceSize{in_.u8()} : offset()};
        check(cb.copyBuffer(src, dst, regions), "copyBuffer", !cb);
        break;
      }
      case 39: case 40: {
        CommandBuffer& cb = commandBuffer();
        const Buffer b = buffers_.pick(in_);
        const Image im = images_.pick(in_);
        const VkImageLayout layout = in_.pick(kLayouts);
        std::vector<VkBufferImageCopy> regions(in_.u8() % 3u);
        for (VkBufferImageCopy& r : regions) {
          r.bufferOffset = in_.flag() ? 0 : offset();
          r.bufferRowLength = in_.flag() ? 0u : in_.u8();
          r.bufferImageHeight = in_.flag() ? 0u : in_.u8();
          r.imageSubresource = {in_.pick(kAspects), in_.u8() % 3u, in_.u8() % 3u, in_.u8() % 3u};
          r.imageOffset = {in_.u8() % 70, in_.u8() % 70, in_.u8() % 8 == 0 ? 1 : 0};
          r.imageExtent = {in_.u8() % 70u, in_.u8() % 70u, in_.u8() % 8 == 0 ? 0u : 1u};
        }
        if (in_.flag()) check(cb.copyBufferToImage(b, im, layout, regions), "copyBufferToImage", !cb);
        else check(cb.copyImageToBuffer(im, layout, b, regions), "copyImageToBuffer", !cb);
        break;
      }
      case 41: {
        CommandBuffer& cb = commandBuffer();
        const Buffer b = buffers_.pick(in_);
        const VkDeviceSize off = in_.flag() ? 0 : offset(), size = in_.flag() ? VK_WHOLE_SIZE : offset();
        check(cb.fillBuffer(b, off, size, in_.u32()), "fillBuffer", !cb);
        break;
      }
      case 42: {
        CommandBuffer& cb = commandBuffer();
        const Image im = images_.pick(in_);
        const VkImageLayout layout = in_.pick(kLayouts);
        VkImageSubresourceRange r = range();
        if (in_.flag()) {
          VkClearColorValue c{};
          for (float& x : c.float32) x = in_.f32();
          check(cb.clearColorImage(im, layout, c, r), "clearColorImage", !cb);
        } else {
          check(cb.clearDepthStencilImage(im, layout, {in_.f32(), in_.u32()}, r), "clearDepthStencilImage", !cb);
        }
        break;
      }
      case 43: {
        std::vector<CommandBuffer> submit;
        for (uint32_t i = 0, n = in_.u8() % 3u + 1u; i < n; ++i) submit.push_back(commandBuffer());
        const Fence f = in_.flag() ? fences_.pick(in_) : Fence{};
        bool anyNull = false;
        for (const CommandBuffer& cb : submit) anyNull |= !cb;
        if (check(queue_.submit(submit, f), "submit", anyNull) == Result::Success) ++result_.submissions;
        break;
      }
      case 44: {
        Fence f;
        if (check(d.createFence({in_.flag() ? VkFenceCreateFlags{VK_FENCE_CREATE_SIGNALED_BIT} : VkFenceCreateFlags{0}}, &f), "createFence") == Result::Success) fences_.add(f);
        break;
      }
      case 45: {
        const Fence f = fences_.pick(in_);
        switch (in_.u8() % 5) {
          case 0: if (check(d.destroyFence(f), "destroyFence") == Result::Success) fences_.destroyed(f); break;
          case 1: check(d.resetFences(f), "resetFences"); break;
          case 2: check(d.getFenceStatus(f), "getFenceStatus"); break;
          case 3: check(d.waitForFences(f, true, 0), "waitForFences(0)"); break;
          default: check(d.waitForFences(f), "waitForFences"); break;
        }
        break;
      }
      case 46: check(queue_.waitIdle(), "Queue::waitIdle"); break;
      default: check(d.waitIdle(), "Device::waitIdle"); break;
    }
  }

  // Destroys a handle picked from `pool` (live, destroyed, null or made up).
  template <class H, class Destroy>
  void destroyFrom(Pool<H>& pool, Destroy destroy, const char* name) {
    const H h = pool.pick(in_);
    if (check(std::invoke(destroy, *device_, h), name) == Result::Success) pool.destroyed(h);
  }

  void writeBuffer() {
    const Buffer b = buffers_.pick(in_);
    void* p = nullptr;
    if (check(device_->mapBuffer(b, &p), "mapBuffer") != Result::Success) return;
    const auto known = bufferSizes_.find(b);
    if (p == nullptr || known == bufferSizes_.end()) return fail("mapBuffer succeeded on a buffer never created, or with a null pointer");
    const VkDeviceSize size = known->second;
    // Host writes to memory a pending submission reads are the application's
    // data race, in Vulkan as here (the memory is host-coherent and mapped
    // persistently, so the driver cannot see them); like a correct
    // application, wait for the queue first. (TSan found the interpreter
    // doing this.)
    if (check(queue_.waitIdle(), "Queue::waitIdle") != Result::Success) return;
    auto* bytes = static_cast<uint8_t*>(p);
    const VkDeviceSize at = in_.u16() % size;
    const uint32_t mode = in_.u8() % 3u;
    const uint32_t n = in_.u8();
    for (uint32_t i = 0; i < n; ++i) {
      const VkDeviceSize pos = at + VkDeviceSize{i} * 4;
      if (pos + 4 > size) break;
      uint32_t v;
      if (mode == 0) {  // floats: mostly clip-space coordinates and colours
        const float f = in_.f32();
        std::memcpy(&v, &f, 4);
      } else if (mode == 1) {  // small indices, 16 or 32 bits
        const uint32_t lo = in_.u8() % 64u;
        v = lo | (uint32_t{in_.u8() % 64u} << 16);
      } else {
        v = in_.u32();
      }
      std::memcpy(bytes + pos, &v, 4);
    }
    check(device_->unmapBuffer(b), "unmapBuffer");
  }

  void createPipeline() {
    GraphicsPipelineCreateInfo ci;
    for (uint32_t i = 0, n = in_.u8() % 3u; i < n; ++i) {
      VkVertexInputBindingDescription b{};
      b.binding = in_.u8() % 3u;
      b.stride = in_.u8() % 8 == 0 ? 4096u : in_.u8() % 40u;
      b.inputRate = in_.u8() % 8 == 0 ? static_cast<VkVertexInputRate>(in_.u8()) : static_cast<VkVertexInputRate>(in_.u8() % 2);
      ci.vertexBindings.push_back(b);
    }
    for (uint32_t i = 0, n = in_.u8() % 4u; i < n; ++i) {
      VkVertexInputAttributeDescription a{};
      a.location = in_.u8() % 4u;
      a.binding = in_.u8() % 3u;
      a.format = in_.pick(kAttributeFormats);
      a.offset = in_.u8() % 40u;
      ci.vertexAttributes.push_back(a);
    }
    ci.inputAssembly.topology = static_cast<VkPrimitiveTopology>(in_.u8() % 12);
    ci.inputAssembly.primitiveRestartEnable = in_.u8() % 4 == 0;
    RasterizationState& r = ci.rasterization;
    r.depthClampEnable = in_.flag();
    r.rasterizerDiscardEnable = in_.u8() % 8 == 0;
    r.polygonMode = static_cast<VkPolygonMode>(in_.u8() % 4);
    r.cullMode = in_.u8() % 5u;
    r.frontFace = static_cast<VkFrontFace>(in_.u8() % 3);
    r.depthBiasEnable = in_.flag();
    r.depthBiasConstantFactor = in_.f32();
    r.depthBiasSlopeFactor = in_.f32();
    r.lineWidth = in_.flag() ? 1.0f : in_.f32();
    r.lineMode = static_cast<LineMode>(in_.u8() % 3);
    DepthStencilState& ds = ci.depthStencil;
    ds.depthTestEnable = in_.flag();
    ds.depthWriteEnable = in_.flag();
    ds.depthCompareOp = static_cast<VkCompareOp>(in_.u8() % 9);
    ds.stencilTestEnable = in_.flag();
    for (VkStencilOpState* s : {&ds.front, &ds.back}) {
      s->failOp = static_cast<VkStencilOp>(in_.u8() % 9);
      s->passOp = static_cast<VkStencilOp>(in_.u8() % 9);
      s->depthFailOp = static_cast<VkStencilOp>(in_.u8() % 9);
      s->compareOp = static_cast<VkCompareOp>(in_.u8() % 9);
      s->compareMask = in_.u8();
      s->writeMask = in_.u8();
      s->reference = in_.u8();
    }
    for (uint32_t i = 0, n = in_.u8() % 3u; i < n; ++i) {
      VkPipelineColorBlendAttachmentState a{};
      a.blendEnable = in_.flag();
      a.srcColorBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 21);
      a.dstColorBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 21);
      a.colorBlendOp = static_cast<VkBlendOp>(in_.u8() % 6);
      a.srcAlphaBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 21);
      a.dstAlphaBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 21);
      a.alphaBlendOp = static_cast<VkBlendOp>(in_.u8() % 6);
      a.colorWriteMask = in_.u8() % 16u;
      ci.colorBlendAttachments.push_back(a);
    }
    ci.blendConstants = {in_.f32(), in_.f32(), in_.f32(), in_.f32()};
    ci.viewport = {0, 0, 64, 64, 0, 1};
    ci.scissor = rect();
    if (in_.flag()) {
      ci.dynamicStates.clear();
      for (uint32_t i = 0, n = in_.u8() % 5u; i < n; ++i) ci.dynamicStates.push_back(in_.pick(kDynamicStates));
    }
    for (uint32_t i = 0, n = in_.u8() % 3u; i < n; ++i) ci.rendering.colorAttachmentFormats.push_back(in_.pick(kFormats));
    ci.rendering.depthAttachmentFormat = in_.flag() ? VK_FORMAT_UNDEFINED : in_.pick(kFormats);
    ci.rendering.stencilAttachmentFormat = in_.u8() % 4 == 0 ? in_.pick(kFormats) : VK_FORMAT_UNDEFINED;
    ci.layout = pipelineLayouts_.pick(in_);
    Pipeline p;
    Result res;
    switch (in_.u8() % 3) {
      case 0: res = device_->createGraphicsPipeline(ci, shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, &p); break;
      case 1:
        res = device_->createGraphicsPipeline(ci, shaders::ClipSpaceColorVS<shaders::FlatColorVaryings>{}, shaders::ColorFS{}, &p);
        break;
      default: res = device_->createGraphicsPipeline(ci, shaders::ClipSpaceUvVS{}, shaders::TextureFS{}, &p); break;
    }
    if (check(res, "createGraphicsPipeline") == Result::Success) pipelines_.add(p);
  }

  void beginRendering() {
    CommandBuffer& cb = commandBuffer();
    RenderingInfo ri;
    ri.renderArea = rect();
    auto attachment = [&](VkImageLayout usual) {
      RenderingAttachmentInfo a;
      a.imageView = views_.pick(in_);
      a.imageLayout = in_.u8() % 4 == 0 ? in_.pick(kLayouts) : usual;
      a.loadOp = static_cast<VkAttachmentLoadOp>(in_.u8() % 4);
      a.storeOp = static_cast<VkAttachmentStoreOp>(in_.u8() % 3);
      for (float& x : a.clearValue.color.float32) x = in_.f32();
      return a;
    };
    for (uint32_t i = 0, n = in_.u8() % 3u; i < n; ++i) ri.colorAttachments.push_back(attachment(VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL));
    if (in_.flag()) ri.depthAttachment = attachment(VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
    if (in_.u8() % 4 == 0) ri.stencilAttachment = in_.flag() ? ri.depthAttachment : attachment(VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL);
    check(cb.beginRendering(ri), "beginRendering", !cb);
  }

  // A whole frame recorded the way a correct application would, with
  // parameters from the input (target size and format, topology, polygon and
  // cull mode, depth and blend state, geometry from the input's floats), so
  // that random inputs reach the rasterizer. Its objects join the pools, so
  // later calls may destroy them while the frame is pending.
  void validFrame() {
    Device& d = *device_;
    constexpr std::array<VkFormat, 4> colorFormats = {VK_FORMAT_R8G8B8A8_UNORM, VK_FORMAT_B8G8R8A8_SRGB,
                                                      VK_FORMAT_R16G16B16A16_SFLOAT, VK_FORMAT_R32G32B32A32_SFLOAT};
    constexpr std::array<VkFormat, 4> depthFormats = {VK_FORMAT_UNDEFINED, VK_FORMAT_D32_SFLOAT, VK_FORMAT_D24_UNORM_S8_UINT,
                                                      VK_FORMAT_D16_UNORM};
    const VkFormat colorFormat = in_.pick(colorFormats), depthFormat = in_.pick(depthFormats);
    const VkExtent2D extent{in_.u8() % 48u + 1u, in_.u8() % 48u + 1u};
    auto attachment = [&](VkFormat f, VkImageUsageFlags usage, Image* im, ImageView* view) {
      if (check(d.createImage({f, extent, 1, 1, usage}, im), "createImage(frame)") != Result::Success) return false;
      images_.add(*im);
      if (check(d.createImageView({*im}, view), "createImageView(frame)") != Result::Success) return false;
      views_.add(*view);
      return true;
    };
    Image color, depth;
    ImageView colorView, depthView;
    if (!attachment(colorFormat, VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_SAMPLED_BIT,
                    &color, &colorView)) {
      return;
    }
    if (depthFormat != VK_FORMAT_UNDEFINED &&
        !attachment(depthFormat, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT, &depth, &depthView)) {
      return;
    }
    // Vertices: clip-space position and colour (two vec4), 64 of them; indices below 70.
    std::vector<float> vertices(64 * 8);
    for (float& v : vertices) v = in_.f32();
    for (size_t i = 3; i < vertices.size(); i += 8) vertices[i] = in_.u8() % 4 == 0 ? in_.f32() : 1.0f;  // w
    std::vector<uint32_t> indices(128);
    for (uint32_t& i : indices) i = in_.u8() % 70u;
    Buffer vb, ib;
    if (check(createBufferWithData(d, std::as_bytes(std::span(vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &vb),
              "createBufferWithData(vertices)") != Result::Success) {
      return;
    }
    buffers_.add(vb);
    bufferSizes_[vb] = vertices.size() * sizeof(float);
    if (check(createBufferWithData(d, std::as_bytes(std::span(indices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, &ib),
              "createBufferWithData(indices)") != Result::Success) {
      return;
    }
    buffers_.add(ib);
    bufferSizes_[ib] = indices.size() * sizeof(uint32_t);

    PipelineLayout layout;
    if (check(d.createPipelineLayout({}, &layout), "createPipelineLayout(frame)") != Result::Success) return;
    pipelineLayouts_.add(layout);
    GraphicsPipelineCreateInfo ci;
    ci.vertexBindings = {{0, 32, VK_VERTEX_INPUT_RATE_VERTEX}};
    ci.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
    ci.inputAssembly.topology = static_cast<VkPrimitiveTopology>(in_.u8() % 6);
    ci.rasterization.polygonMode = static_cast<VkPolygonMode>(in_.u8() % 3);
    ci.rasterization.cullMode = in_.u8() % 4u;
    ci.rasterization.frontFace = static_cast<VkFrontFace>(in_.u8() % 2);
    ci.rasterization.depthClampEnable = in_.flag();
    ci.rasterization.lineMode = static_cast<LineMode>(in_.u8() % 2);
    ci.depthStencil.depthTestEnable = depthFormat != VK_FORMAT_UNDEFINED && in_.flag();
    ci.depthStencil.depthWriteEnable = in_.flag();
    ci.depthStencil.depthCompareOp = static_cast<VkCompareOp>(in_.u8() % 8);
    VkPipelineColorBlendAttachmentState blend{};
    blend.blendEnable = in_.flag();
    blend.srcColorBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 15);
    blend.dstColorBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 15);
    blend.colorBlendOp = static_cast<VkBlendOp>(in_.u8() % 5);
    blend.srcAlphaBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 15);
    blend.dstAlphaBlendFactor = static_cast<VkBlendFactor>(in_.u8() % 15);
    blend.alphaBlendOp = static_cast<VkBlendOp>(in_.u8() % 5);
    blend.colorWriteMask = 0xf;
    ci.colorBlendAttachments = {blend};
    ci.dynamicStates = {VK_DYNAMIC_STATE_VIEWPORT, VK_DYNAMIC_STATE_SCISSOR, VK_DYNAMIC_STATE_BLEND_CONSTANTS};
    ci.rendering.colorAttachmentFormats = {colorFormat};
    ci.rendering.depthAttachmentFormat = depthFormat;
    ci.rendering.stencilAttachmentFormat = depthFormat == VK_FORMAT_D24_UNORM_S8_UINT ? depthFormat : VK_FORMAT_UNDEFINED;
    ci.layout = layout;
    Pipeline pipeline;
    const Result created = in_.flag()
        ? d.createGraphicsPipeline(ci, shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, &pipeline)
        : d.createGraphicsPipeline(ci, shaders::ClipSpaceColorVS<shaders::NoPerspectiveColorVaryings>{}, shaders::ColorFS{}, &pipeline);
    if (check(created, "createGraphicsPipeline(frame)") != Result::Success) return;
    pipelines_.add(pipeline);

    if (pools_.live.empty()) {
      CommandPool p;
      if (check(d.createCommandPool({}, &p), "createCommandPool(frame)") != Result::Success) return;
      pools_.add(p);
    }
    CommandBuffer cb;
    if (check(d.allocateCommandBuffers({pools_.live.front(), 1}, &cb), "allocateCommandBuffers(frame)") != Result::Success) return;
    if (cbs_.size() < 8) {
      cbs_.push_back(cb);
      cbPools_.push_back(pools_.live.front());
    }

    std::vector<ImageMemoryBarrier> toAttachment = {
        {color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}}};
    RenderingInfo ri;
    ri.renderArea = {{0, 0}, extent};
    RenderingAttachmentInfo ca;
    ca.imageView = colorView;
    ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    for (float& x : ca.clearValue.color.float32) x = in_.f32();
    ri.colorAttachments = {ca};
    if (depthFormat != VK_FORMAT_UNDEFINED) {
      const VkImageAspectFlags aspects = depthFormat == VK_FORMAT_D24_UNORM_S8_UINT
                                             ? VK_IMAGE_ASPECT_DEPTH_BIT | VK_IMAGE_ASPECT_STENCIL_BIT
                                             : VK_IMAGE_ASPECT_DEPTH_BIT;
      toAttachment.push_back({depth, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, {aspects, 0, 1, 0, 1}});
      RenderingAttachmentInfo da;
      da.imageView = depthView;
      da.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
      da.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
      da.clearValue.depthStencil = {static_cast<float>(in_.u8()) / 255.0f, in_.u8()};
      ri.depthAttachment = da;
      if (ri.depthAttachment.imageView && depthFormat == VK_FORMAT_D24_UNORM_S8_UINT) ri.stencilAttachment = da;
    }
    const VkDeviceSize zero = 0;
    const float vx = static_cast<float>(static_cast<int8_t>(in_.u8()) / 8), vy = static_cast<float>(static_cast<int8_t>(in_.u8()) / 8);
    const VkViewport viewport{vx, vy, static_cast<float>(in_.u8() % 96 + 1), static_cast<float>(in_.u8() % 96 + 1), 0.0f, 1.0f};
    const VkRect2D scissor{{in_.u8() % 8, in_.u8() % 8}, {in_.u8() % 64u, in_.u8() % 64u}};
    const uint32_t n = in_.u8(), instances = in_.u8() % 3u + 1u;
    const bool indexed = in_.flag();
    bool ok = check(cb.begin(in_.flag()), "begin(frame)") == Result::Success &&
              check(cb.pipelineBarrier(toAttachment), "pipelineBarrier(frame)") == Result::Success &&
              check(cb.beginRendering(ri), "beginRendering(frame)") == Result::Success &&
              check(cb.bindPipeline(pipeline), "bindPipeline(frame)") == Result::Success &&
              check(cb.bindVertexBuffers(0, {&vb, 1}, {&zero, 1}), "bindVertexBuffers(frame)") == Result::Success &&
              check(cb.setViewport(viewport), "setViewport(frame)") == Result::Success &&
              check(cb.setScissor(scissor), "setScissor(frame)") == Result::Success &&
              check(cb.setBlendConstants({0.25f, 0.5f, 0.75f, 1.0f}), "setBlendConstants(frame)") == Result::Success;
    if (ok && indexed) {
      ok = check(cb.bindIndexBuffer(ib, 0, in_.flag() ? VK_INDEX_TYPE_UINT16 : VK_INDEX_TYPE_UINT32), "bindIndexBuffer(frame)") ==
               Result::Success &&
           check(cb.drawIndexed(n, instances), "drawIndexed(frame)") == Result::Success;
    } else if (ok) {
      ok = check(cb.draw(n, instances), "draw(frame)") == Result::Success;
    }
    const ImageMemoryBarrier toTransfer{color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_TRANSFER_SRC_OPTIMAL,
                                        {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
    ok = ok && check(cb.endRendering(), "endRendering(frame)") == Result::Success &&
         check(cb.pipelineBarrier({&toTransfer, 1}), "pipelineBarrier(frame)") == Result::Success &&
         check(cb.end(), "end(frame)") == Result::Success;
    if (!ok) {
      // A correct recording fails only for lack of memory.
      const ValidationError e = d.lastError();
      if (e.id != ValidationId::OutOfDeviceMemory) fail("a valid frame failed to record: " + e.message);
      return;
    }
    if (check(queue_.submit(cb), "submit(frame)") == Result::Success) ++result_.submissions;
    else fail("a valid frame failed to submit: " + d.lastError().message);
  }

  // Wait, destroy everything, and check the device is empty and still works.
  void finish() {
    Device& d = *device_;
    if (d.waitIdle() != Result::Success) return fail("waitIdle after the stream failed");
    for (size_t i = 0; i < cbs_.size(); ++i) {  // those of destroyed pools are gone already
      if (d.freeCommandBuffers(cbPools_[i], cbs_[i]) != Result::Success && d.lastError().id != ValidationId::InvalidHandle) {
        return fail("freeCommandBuffers after waitIdle: " + d.lastError().message);
      }
    }
    auto destroyAll = [&](auto& pool, auto destroy, const char* what) {
      for (const auto& h : pool.live) {
        if (std::invoke(destroy, d, h) != Result::Success) fail(std::string(what) + " after waitIdle: " + d.lastError().message);
      }
      pool.live.clear();
    };
    destroyAll(pipelines_, &Device::destroyPipeline, "destroyPipeline");
    destroyAll(pipelineLayouts_, &Device::destroyPipelineLayout, "destroyPipelineLayout");
    destroyAll(sets_, &Device::freeDescriptorSets, "freeDescriptorSets");
    destroyAll(setLayouts_, &Device::destroyDescriptorSetLayout, "destroyDescriptorSetLayout");
    destroyAll(views_, &Device::destroyImageView, "destroyImageView");
    destroyAll(images_, &Device::destroyImage, "destroyImage");
    destroyAll(samplers_, &Device::destroySampler, "destroySampler");
    destroyAll(pools_, &Device::destroyCommandPool, "destroyCommandPool");
    destroyAll(fences_, &Device::destroyFence, "destroyFence");
    destroyAll(buffers_, &Device::destroyBuffer, "destroyBuffer");
    if (!result_.ok) return;
    if (d.memoryInUse() != 0) return fail("device memory still in use after destroying everything: " + std::to_string(d.memoryInUse()));

    // The device still works: clear a small image and read it back.
    Image im;
    if (d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {4, 4}, 1, 1, VK_IMAGE_USAGE_TRANSFER_DST_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &im) !=
        Result::Success) {
      return fail("createImage after the stream: " + d.lastError().message);
    }
    CommandPool pool;
    CommandBuffer cb;
    if (d.createCommandPool({}, &pool) != Result::Success || d.allocateCommandBuffers({pool, 1}, &cb) != Result::Success) {
      return fail("command buffer after the stream: " + d.lastError().message);
    }
    VkClearColorValue c{};
    c.float32[0] = 1.0f;
    c.float32[3] = 1.0f;
    const VkImageSubresourceRange all{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
    if (cb.begin() != Result::Success ||
        cb.pipelineBarrier(std::array{ImageMemoryBarrier{im, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, all}}) !=
            Result::Success ||
        cb.clearColorImage(im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, c, all) != Result::Success || cb.end() != Result::Success ||
        queue_.submit(cb) != Result::Success || queue_.waitIdle() != Result::Success) {
      return fail("clear after the stream: " + d.lastError().message);
    }
    std::vector<std::byte> texels;
    if (readImage(d, im, VK_IMAGE_LAYOUT_TRANSFER_DST_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, texels) != Result::Success) {
      return fail("readImage after the stream: " + d.lastError().message);
    }
    for (size_t i = 0; i < texels.size(); i += 4) {
      if (texels[i] != std::byte{255} || texels[i + 1] != std::byte{0} || texels[i + 3] != std::byte{255}) {
        return fail("the clear after the stream read back wrong texels");
      }
    }
    if (d.freeCommandBuffers(pool, cb) != Result::Success || d.destroyCommandPool(pool) != Result::Success ||
        d.destroyImage(im) != Result::Success || d.memoryInUse() != 0) {
      return fail("cleaning up after the final clear: " + d.lastError().message);
    }
  }

  Bytes in_;
  std::unique_ptr<Device> device_;
  Queue queue_;
  CommandStreamResult result_;
  std::atomic<bool> emptyCallbackError_{false};
  Pool<Buffer> buffers_;
  std::unordered_map<Buffer, VkDeviceSize> bufferSizes_;
  Pool<Image> images_;
  Pool<ImageView> views_;
  Pool<Sampler> samplers_;
  Pool<DescriptorSetLayout> setLayouts_;
  Pool<DescriptorSet> sets_;
  Pool<PipelineLayout> pipelineLayouts_;
  Pool<Pipeline> pipelines_;
  Pool<CommandPool> pools_;
  Pool<Fence> fences_;
  std::vector<CommandBuffer> cbs_;
  std::vector<CommandPool> cbPools_;  // the pool each of cbs_ came from
  std::vector<CommandBuffer> deadCbs_;
  CommandBuffer nullCb_;
};

}  // namespace

CommandStreamResult runCommandStream(std::span<const uint8_t> bytes) { return Interpreter(bytes).run(); }

}  // namespace softvk::fuzz
