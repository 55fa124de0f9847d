// The queue: submit-time validation, in-order execution on the queue thread,
// and retirement (fences, pending counts, command buffer states).
//
// At submit the recorded commands are walked once: every object they name
// must still exist, and image layouts are simulated from the layouts the
// earlier submissions leave, so a barrier whose oldLayout is wrong or a copy
// from an image in the wrong layout is reported before anything runs (as the
// validation layers do). Objects a pending submission uses cannot be
// destroyed, so execution holds plain pointers to them.
#include <algorithm>
#include <chrono>
#include <cstring>

#include "device_core.hpp"
#include "softvk/device.hpp"

namespace softvk {

using detail::DeviceCore;

Result Queue::submit(std::span<const CommandBuffer> cbs, Fence fence) {
  if (!core_) return Result::ErrorValidation;
  for (const CommandBuffer& cb : cbs) {
    if (cb.core_ != core_) {
      return core_->fail(ValidationId::InvalidHandle, "submit", "a command buffer of another device (or null)");
    }
  }
  return core_->submit(cbs, fence);
}

Result Queue::waitIdle() {
  if (!core_) return Result::ErrorValidation;
  return core_->waitIdle();
}

namespace detail {
namespace {

template <class... F> struct Overloaded : F... { using F::operator()...; };
template <class... F> Overloaded(F...) -> Overloaded<F...>;

template <class H> void uniq(std::vector<H>& v) {
  std::sort(v.begin(), v.end(), [](H a, H b) { return std::tie(a.device, a.index, a.generation) < std::tie(b.device, b.index, b.generation); });
  v.erase(std::unique(v.begin(), v.end()), v.end());
}

// Walks one command buffer at submit time.
class SubmitCheck {
 public:
  SubmitCheck(DeviceCore& core, References& refs) : core_(core), refs_(refs), sim_(core.layoutScratch) {}

  Result run(const CommandBufferObject& cb, size_t index) {
    cbIndex_ = index;
    for (size_t i = 0; i < cb.commands.size(); ++i) {
      cmdIndex_ = i;
      const Result r = std::visit([&](const auto& c) { return check(c); }, cb.commands[i]);
      if (r != Result::Success) return r;
    }
    return Result::Success;
  }

  void commitLayouts() {
    for (size_t i = 0; i < simUsed_; ++i) core_.images.get(sim_[i].first)->layouts = sim_[i].second;
  }

 private:
  std::string where() const {
    return "commandBuffers[" + std::to_string(cbIndex_) + "], command " + std::to_string(cmdIndex_);
  }
  Result stale(const char* what) { return core_.fail(ValidationId::SubmitStaleReference, "submit", where() + ": " + what); }

  std::vector<VkImageLayout>* layouts(Image h) {
    ImageObject* im = core_.images.get(h);
    if (im == nullptr) return nullptr;
    for (size_t i = 0; i < simUsed_; ++i) {
      if (sim_[i].first == h) return &sim_[i].second;
    }
    if (simUsed_ == sim_.size()) sim_.emplace_back();
    auto& [handle, layouts] = sim_[simUsed_++];
    handle = h;
    layouts.assign(im->layouts.begin(), im->layouts.end());  // reuses the capacity
    return &layouts;
  }
  // Every (level, layer) in the range must be in `expected` (UNDEFINED accepts any when `anyIfUndefined`).
  Result expect(Image h, uint32_t level0, uint32_t levels, uint32_t layer0, uint32_t layers, VkImageLayout expected,
                bool anyIfUndefined, const char* what) {
    std::vector<VkImageLayout>* l = layouts(h);
    if (l == nullptr) return stale(what);
    const ImageObject& im = *core_.images.get(h);
    for (uint32_t m = level0; m < level0 + levels; ++m) {
      for (uint32_t a = layer0; a < layer0 + layers; ++a) {
        const VkImageLayout actual = (*l)[size_t{m} * im.info.arrayLayers + a];
        if (actual != expected && !(anyIfUndefined && expected == VK_IMAGE_LAYOUT_UNDEFINED)) {
          return core_.fail(ValidationId::ImageLayoutMismatch, "submit",
                            where() + ": " + what + " level " + std::to_string(m) + " layer " + std::to_string(a) +
                                " is in layout " + describe(actual) + ", expected " + describe(expected));
        }
      }
    }
    return Result::Success;
  }
  void setLayout(Image h, const VkImageSubresourceRange& r, VkImageLayout layout) {
    std::vector<VkImageLayout>& l = *layouts(h);
    const ImageObject& im = *core_.images.get(h);
    for (uint32_t m = r.baseMipLevel; m < r.baseMipLevel + r.levelCount; ++m) {
      for (uint32_t a = r.baseArrayLayer; a < r.baseArrayLayer + r.layerCount; ++a) l[size_t{m} * im.info.arrayLayers + a] = layout;
    }
  }
  VkImageSubresourceRange resolve(const ImageObject& im, VkImageSubresourceRange r) const {
    if (r.levelCount == VK_REMAINING_MIP_LEVELS) r.levelCount = im.info.mipLevels - r.baseMipLevel;
    if (r.layerCount == VK_REMAINING_ARRAY_LAYERS) r.layerCount = im.info.arrayLayers - r.baseArrayLayer;
    return r;
  }
  Result useView(ImageView v, VkImageLayout layout, const char* what) {
    const ImageViewObject* view = core_.imageViews.get(v);
    if (view == nullptr) return stale(what);
    refs_.views.push_back(v);
    refs_.images.push_back(view->info.image);
    const VkImageSubresourceRange& r = view->info.subresourceRange;
    return expect(view->info.image, r.baseMipLevel, r.levelCount, r.baseArrayLayer, r.layerCount, layout, false, what);
  }

  Result check(const CmdBeginRendering& c) {
    for (uint32_t i = 0; i < c.colorCount; ++i) {
      if (c.color[i].imageView) {
        if (Result r = useView(c.color[i].imageView, c.color[i].imageLayout, "colour attachment"); r != Result::Success) return r;
      }
    }
    if (c.depth.imageView) {
      if (Result r = useView(c.depth.imageView, c.depth.imageLayout, "depth attachment"); r != Result::Success) return r;
    }
    if (c.stencil.imageView) {
      if (Result r = useView(c.stencil.imageView, c.stencil.imageLayout, "stencil attachment"); r != Result::Success) return r;
    }
    return Result::Success;
  }
  Result check(const CmdEndRendering&) { return Result::Success; }
  Result check(const CmdBindPipeline& c) {
    pipeline_ = core_.pipelines.get(c.pipeline);
    if (pipeline_ == nullptr) return stale("pipeline");
    refs_.pipelines.push_back(c.pipeline);
    return Result::Success;
  }
  Result check(const CmdBindVertexBuffer& c) { return useBuffer(c.buffer); }
  Result check(const CmdBindIndexBuffer& c) { return useBuffer(c.buffer); }
  Result check(const CmdBindDescriptorSet& c) {
    const DescriptorSetObject* s = core_.descriptorSets.get(c.descriptorSet);
    if (s == nullptr) return stale("descriptor set");
    sets_[c.set] = s;
    refs_.sets.push_back(c.descriptorSet);
    for (uint32_t b = 0; b < kMaxBindingsPerSet; ++b) {
      const DescriptorSlot& slot = s->slots[b];
      if (!s->layoutInfo->present[b]) continue;
      if (slot.type == VK_DESCRIPTOR_TYPE_UNIFORM_BUFFER) {
        if (core_.buffers.get(slot.buffer.buffer) == nullptr) return stale("a uniform buffer of a descriptor set");
        refs_.buffers.push_back(slot.buffer.buffer);
      } else {
        const ImageViewObject* v = core_.imageViews.get(slot.image.imageView);
        if (v == nullptr || core_.samplers.get(slot.image.sampler) == nullptr) return stale("an image or sampler of a descriptor set");
        refs_.views.push_back(slot.image.imageView);
        refs_.images.push_back(v->info.image);
        refs_.samplers.push_back(slot.image.sampler);
      }
    }
    return Result::Success;
  }
  Result check(const CmdPushConstants&) { return Result::Success; }
  Result check(const CmdSetViewport&) { return Result::Success; }
  Result check(const CmdSetScissor&) { return Result::Success; }
  Result check(const CmdSetDepthBias&) { return Result::Success; }
  Result check(const CmdSetBlendConstants&) { return Result::Success; }
  Result check(const CmdSetLineWidth&) { return Result::Success; }
  Result check(const CmdSetStencil&) { return Result::Success; }
  Result check(const CmdDraw&) {
    if (pipeline_ == nullptr) return stale("pipeline");
    // Sampled images must be in the layout their descriptors state.
    for (size_t s = 0; s < pipeline_->layoutInfo->setInfo.size(); ++s) {
      const DescriptorSetObject* set = sets_[s];
      if (set == nullptr) return stale("descriptor set");
      for (uint32_t b = 0; b < kMaxBindingsPerSet; ++b) {
        const DescriptorSlot& slot = set->slots[b];
        if (!set->layoutInfo->present[b] || slot.type != VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER) continue;
        const ImageViewObject* v = core_.imageViews.get(slot.image.imageView);
        if (v == nullptr) return stale("sampled image");
        const VkImageSubresourceRange& r = v->info.subresourceRange;
        if (Result res = expect(v->info.image, r.baseMipLevel, r.levelCount, r.baseArrayLayer, r.layerCount,
                                slot.image.imageLayout, false, "sampled image");
            res != Result::Success) {
          return res;
        }
      }
    }
    return Result::Success;
  }
  Result check(const CmdImageBarrier& c) {
    const ImageObject* im = core_.images.get(c.barrier.image);
    if (im == nullptr) return stale("barrier image");
    refs_.images.push_back(c.barrier.image);
    const VkImageSubresourceRange r = resolve(*im, c.barrier.subresourceRange);
    if (Result res = expect(c.barrier.image, r.baseMipLevel, r.levelCount, r.baseArrayLayer, r.layerCount,
                            c.barrier.oldLayout, true, "barrier oldLayout: image");
        res != Result::Success) {
      return res;
    }
    setLayout(c.barrier.image, r, c.barrier.newLayout);
    return Result::Success;
  }
  Result check(const CmdCopyBuffer& c) {
    if (Result r = useBuffer(c.src); r != Result::Success) return r;
    return useBuffer(c.dst);
  }
  Result check(const CmdCopyBufferImage& c) {
    if (Result r = useBuffer(c.buffer); r != Result::Success) return r;
    if (core_.images.get(c.image) == nullptr) return stale("image");
    refs_.images.push_back(c.image);
    const VkImageSubresourceLayers& s = c.region.imageSubresource;
    return expect(c.image, s.mipLevel, 1, s.baseArrayLayer, s.layerCount, c.layout, false, "copy image");
  }
  Result check(const CmdFillBuffer& c) { return useBuffer(c.dst); }
  Result check(const CmdClearImage& c) {
    const ImageObject* im = core_.images.get(c.image);
    if (im == nullptr) return stale("image");
    refs_.images.push_back(c.image);
    const VkImageSubresourceRange r = resolve(*im, c.range);
    return expect(c.image, r.baseMipLevel, r.levelCount, r.baseArrayLayer, r.layerCount, c.layout, false, "cleared image");
  }
  Result useBuffer(Buffer b) {
    if (core_.buffers.get(b) == nullptr) return stale("buffer");
    refs_.buffers.push_back(b);
    return Result::Success;
  }

  DeviceCore& core_;
  References& refs_;
  std::vector<std::pair<Image, std::vector<VkImageLayout>>>& sim_;  // DeviceCore::layoutScratch
  size_t simUsed_ = 0;
  const PipelineObject* pipeline_ = nullptr;
  std::array<const DescriptorSetObject*, kMaxDescriptorSets> sets_{};
  size_t cbIndex_ = 0, cmdIndex_ = 0;
};

template <class Table, class H> void addUses(Table& table, const std::vector<H>& handles, int delta) {
  for (H h : handles) {
    if (auto* o = table.get(h)) o->pendingUses = static_cast<uint32_t>(static_cast<int64_t>(o->pendingUses) + delta);
  }
}

void adjustUses(DeviceCore& core, const References& refs, int delta) {
  addUses(core.buffers, refs.buffers, delta);
  addUses(core.images, refs.images, delta);
  addUses(core.imageViews, refs.views, delta);
  addUses(core.samplers, refs.samplers, delta);
  addUses(core.descriptorSets, refs.sets, delta);
  addUses(core.pipelines, refs.pipelines, delta);
}

}  // namespace

Result DeviceCore::submit(std::span<const CommandBuffer> cbs, Fence fence) {
  std::unique_lock lock(mutex);
  if (deviceLost) return lost("submit");
  FenceObject* f = nullptr;
  if (fence) {
    f = fences.get(fence);
    if (f == nullptr) return fail(ValidationId::InvalidHandle, "submit", "fence");
    if (f->signaled || f->pendingSubmissions != 0) return fail(ValidationId::FenceNotUnsignaled, "submit", "");
  }
  // The submission is built in a node taken from the spares (or a new one),
  // which goes back to the spares if validation fails.
  std::list<Submission> node;
  if (spareSubmissions.empty()) node.emplace_back();
  else node.splice(node.begin(), spareSubmissions, spareSubmissions.begin());
  Submission& s = node.front();
  s.fence = fence;
  const auto reject = [&](Result r) {
    s.clear();
    spareSubmissions.splice(spareSubmissions.begin(), node);
    return r;
  };
  SubmitCheck check(*this, s.refs);
  for (size_t i = 0; i < cbs.size(); ++i) {
    const CommandBufferObject* cb = commandBuffers.get(cbs[i].handle());
    const auto which = [i] { return "commandBuffers[" + std::to_string(i) + "]"; };
    if (cb == nullptr) return reject(fail(ValidationId::InvalidHandle, "submit", which()));
    const bool repeated = std::any_of(cbs.begin(), cbs.begin() + static_cast<ptrdiff_t>(i),
                                      [&](const CommandBuffer& o) { return o.handle() == cbs[i].handle(); });
    if (cb->state == CommandBufferState::Pending || repeated) return reject(fail(ValidationId::SubmitAlreadyPending, "submit", which()));
    if (cb->state != CommandBufferState::Executable) {
      return reject(fail(ValidationId::SubmitNotExecutable, "submit",
                         which() + " is in state " + describe(cb->state)));
    }
    if (Result r = check.run(*cb, i); r != Result::Success) return reject(r);
    s.commandBuffers.push_back(cbs[i].handle());
  }
  check.commitLayouts();
  uniq(s.refs.buffers);
  uniq(s.refs.images);
  uniq(s.refs.views);
  uniq(s.refs.samplers);
  uniq(s.refs.sets);
  uniq(s.refs.pipelines);
  adjustUses(*this, s.refs, +1);
  for (CommandBufferHandle h : s.commandBuffers) commandBuffers.get(h)->state = CommandBufferState::Pending;
  if (f != nullptr) ++f->pendingSubmissions;
  queue.splice(queue.end(), node);
  ++submitted;
  lock.unlock();
  queueWake.notify_one();
  return Result::Success;
}

Result DeviceCore::waitIdle() {
  std::unique_lock lock(mutex);
  queueDone.wait(lock, [&] { return queue.empty(); });
  return deviceLost ? lost("waitIdle") : Result::Success;
}

void DeviceCore::retire(Submission& s) {  // under mutex
  adjustUses(*this, s.refs, -1);
  for (CommandBufferHandle h : s.commandBuffers) {
    if (CommandBufferObject* cb = commandBuffers.get(h)) {
      cb->state = cb->oneTimeSubmit ? CommandBufferState::Invalid : CommandBufferState::Executable;
    }
  }
  if (FenceObject* f = fences.get(s.fence)) {
    --f->pendingSubmissions;
    f->signaled = true;
  }
  ++retired;
}

void DeviceCore::queueLoop() {
  std::unique_lock lock(mutex);
  for (;;) {
    queueWake.wait(lock, [&] { return stopping || !queue.empty(); });
    if (queue.empty()) return;  // stopping, and everything has run
    Submission& s = queue.front();  // list references survive submits
    lock.unlock();
    std::string failed;
    if (createInfo.submitTimeoutMs != 0) {
      renderer.deadline().set(Deadline::Clock::now() + std::chrono::milliseconds(createInfo.submitTimeoutMs));
    }
    renderer.resetTotals();
    const auto start = std::chrono::steady_clock::now();
    try {
      execute(s);
    } catch (const std::exception&) {
      failed = "out of host memory while rendering";
    }
    const RenderTotals& t = renderer.totals();
    const SubmissionStatistics statistics{t.counts.verticesShaded, t.counts.primitivesAssembled, t.counts.primitivesSetUp,
                                          t.counts.quadsShaded, t.frontEndMs, t.backEndMs,
                                          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count()};
    if (renderer.deadline().expired()) {
      failed = "a submission ran over DeviceCreateInfo::submitTimeoutMs (" + std::to_string(createInfo.submitTimeoutMs) + " ms)";
    }
    renderer.deadline().disarm();
    lock.lock();
    if (!failed.empty() && !deviceLost) {
      deviceLost = true;
      lostReason = failed;
    }
    lastStatistics = statistics;
    retire(s);
    s.clear();
    spareSubmissions.splice(spareSubmissions.begin(), queue, queue.begin());
    // Keep a few spare nodes for reuse, not every node a burst of submits made.
    if (spareSubmissions.size() > 16) spareSubmissions.pop_back();
    queueDone.notify_all();
  }
}

}  // namespace detail
}  // namespace softvk
