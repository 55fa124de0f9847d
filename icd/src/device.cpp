// Device creation, validation reporting, memory accounting, fences.
#include <chrono>
#include <new>

#include <cstdio>
#include "device_core.hpp"
#include "softvk/device.hpp"

namespace softvk {
namespace detail {
namespace {

struct LastError {
  const DeviceCore* core = nullptr;
  ValidationError error;
};
thread_local LastError tlsLastError;

}  // namespace

bool AlignedStorage::allocate(size_t n) {
  bytes.reset(static_cast<std::byte*>(::operator new[](std::max<size_t>(n, 1), std::align_val_t{64}, std::nothrow)));
  size = bytes ? n : 0;
  return static_cast<bool>(bytes);
}

DeviceCore::DeviceCore(const DeviceCreateInfo& info) : createInfo(info), renderer(info.workerCount, info.avx512) {
  queueThread = std::thread([this] { queueLoop(); });
}

DeviceCore::~DeviceCore() {
  {
    std::lock_guard lock(mutex);
    stopping = true;
  }
  queueWake.notify_all();
  if (queueThread.joinable()) queueThread.join();
}

Result DeviceCore::fail(ValidationId id, std::string_view entryPoint, const std::string& details, Result result) {
  ValidationError e;
  e.id = id;
  e.result = result;
  e.message = std::string(entryPoint) + ": " + std::string(validationIdRule(id));
  if (!details.empty()) e.message += " (" + details + ")";
  tlsLastError = {this, e};
  if (createInfo.debugCallback) createInfo.debugCallback(e);
  return result;
}

Result DeviceCore::lost(std::string_view entryPoint) {
  ValidationError e;
  e.result = Result::ErrorDeviceLost;
  e.message = std::string(entryPoint) + ": the device is lost: " + (lostReason.empty() ? "it has been destroyed" : lostReason);
  tlsLastError = {this, e};
  return Result::ErrorDeviceLost;
}

bool DeviceCore::reserveMemory(uint64_t bytes) {
  const uint64_t budget = createInfo.memoryBudget;
  if (budget != 0 && (bytes > budget || memoryInUse > budget - bytes)) return false;
  memoryInUse += bytes;
  return true;
}

void DeviceCore::releaseMemory(uint64_t bytes) { memoryInUse -= std::min(bytes, memoryInUse); }

uint32_t mipLevelsFor(VkExtent2D e) {
  uint32_t m = std::max(e.width, e.height), levels = 1;
  while (m > 1) {
    m >>= 1;
    ++levels;
  }
  return levels;
}

}  // namespace detail

using detail::DeviceCore;

std::string_view resultName(Result r) {
  switch (r) {
    case Result::Success: return "Success";
    case Result::NotReady: return "NotReady";
    case Result::Timeout: return "Timeout";
    case Result::ErrorOutOfHostMemory: return "ErrorOutOfHostMemory";
    case Result::ErrorOutOfDeviceMemory: return "ErrorOutOfDeviceMemory";
    case Result::ErrorInitializationFailed: return "ErrorInitializationFailed";
    case Result::ErrorDeviceLost: return "ErrorDeviceLost";
    case Result::ErrorFormatNotSupported: return "ErrorFormatNotSupported";
    case Result::ErrorValidation: return "ErrorValidation";
  }
  return "unknown Result";
}

namespace {
struct IdText {
  std::string_view name, rule;
};
constexpr IdText kIdTexts[] = {
    {"None", "no error"},
#define SOFTVK_ID(name, text) {#name, text},
    SOFTVK_VALIDATION_IDS(SOFTVK_ID)
#undef SOFTVK_ID
};
}  // namespace

std::string_view validationIdName(ValidationId id) {
  const auto i = static_cast<size_t>(id);
  return i < std::size(kIdTexts) ? kIdTexts[i].name : "unknown";
}
std::string_view validationIdRule(ValidationId id) {
  const auto i = static_cast<size_t>(id);
  return i < std::size(kIdTexts) ? kIdTexts[i].rule : "unknown rule";
}

// ----------------------------------------------------------------- device --

// The instruction set the build targets (SOFTVK_ARCH) must be there.
static const char* missingCpuFeature() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
#if defined(__AVX2__)
  if (!__builtin_cpu_supports("avx2")) return "avx2";
#endif
#if defined(__FMA__)
  if (!__builtin_cpu_supports("fma")) return "fma";
#endif
#if defined(__AVX512F__)
  if (!__builtin_cpu_supports("avx512f")) return "avx512f";
#endif
#endif
  return nullptr;
}

std::unique_ptr<Device> Device::create(const DeviceCreateInfo& info) {
  if (const char* missing = missingCpuFeature()) {
    std::fprintf(stderr, "softvk: this build needs the CPU feature %s (configured with SOFTVK_ARCH); rebuild with "
                 "-DSOFTVK_ARCH= for the baseline instruction set\n", missing);
    return nullptr;
  }
  try {
    return std::unique_ptr<Device>(new Device(std::make_shared<DeviceCore>(info)));
  } catch (const std::exception&) {
    return nullptr;  // threads could not be started or memory is exhausted
  }
}

Device::Device(std::shared_ptr<DeviceCore> core) : core_(std::move(core)) {}

Device::~Device() {
  // Lost first, under the lock: a submit on another thread either queued
  // before (and the wait lets it finish) or gets ErrorDeviceLost, so no
  // submission reads an object cleared below.
  {
    std::lock_guard lock(core_->mutex);
    core_->deviceLost = true;
    core_->lostReason = "it has been destroyed";
  }
  (void)core_->waitIdle();
  std::lock_guard lock(core_->mutex);
  const size_t live = core_->buffers.live() + core_->images.live() + core_->imageViews.live() + core_->samplers.live() +
                      core_->descriptorSets.live() + core_->pipelines.live() + core_->commandPools.live() +
                      core_->fences.live();
  if (live != 0 && core_->createInfo.debugCallback) {
    ValidationError e;
    e.id = ValidationId::DeviceHasLiveObjects;
    e.result = Result::Success;
    e.message = "~Device: " + std::string(validationIdRule(e.id)) + " (" + std::to_string(live) + " objects)";
    core_->createInfo.debugCallback(e);
  }
  core_->buffers.clear();
  core_->images.clear();
  core_->imageViews.clear();
  core_->samplers.clear();
  core_->descriptorSets.clear();
  core_->setLayouts.clear();
  core_->pipelineLayouts.clear();
  core_->pipelines.clear();
  core_->commandBuffers.clear();
  core_->commandPools.clear();
  core_->fences.clear();
  core_->memoryInUse = 0;
}

const DeviceProperties& Device::properties() const { return core_->properties; }
uint32_t Device::workerCount() const { return core_->renderer.workerCount(); }
bool Device::usesAvx512() const { return core_->renderer.usesAvx512(); }
Queue Device::getQueue() const { return Queue(core_); }
uint64_t Device::memoryInUse() const {
  std::lock_guard lock(core_->mutex);
  return core_->memoryInUse;
}

ValidationError Device::lastError() const {
  const auto& tl = detail::tlsLastError;
  return tl.core == core_.get() ? tl.error : ValidationError{};
}

SubmissionStatistics Device::lastSubmissionStatistics() const {
  std::lock_guard lock(core_->mutex);
  return core_->lastStatistics;
}

void Device::clearLastError() {
  auto& tl = detail::tlsLastError;
  if (tl.core == core_.get()) tl.error = {};
}

bool Device::isFormatSupported(VkFormat format, VkFormatFeatureFlags features) const {
  const FormatInfo& f = formatInfo(format);
  if (f.klass == FormatClass::Unsupported) return false;
  VkFormatFeatureFlags have = VK_FORMAT_FEATURE_TRANSFER_SRC_BIT | VK_FORMAT_FEATURE_TRANSFER_DST_BIT;
  if (f.sampleable) have |= VK_FORMAT_FEATURE_SAMPLED_IMAGE_BIT | VK_FORMAT_FEATURE_SAMPLED_IMAGE_FILTER_LINEAR_BIT;
  if (f.renderable && f.klass == FormatClass::Color) {
    have |= VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BIT | VK_FORMAT_FEATURE_COLOR_ATTACHMENT_BLEND_BIT;
  }
  if (f.renderable && f.hasDepth) have |= VK_FORMAT_FEATURE_DEPTH_STENCIL_ATTACHMENT_BIT;
  if (vertexFormatSize(format) != 0) have |= VK_FORMAT_FEATURE_VERTEX_BUFFER_BIT;
  return (features & ~have) == 0;
}

// ----------------------------------------------------------------- fences --

Result Device::createFence(const FenceCreateInfo& info, Fence* fence) {
  if (fence == nullptr) return core_->fail(ValidationId::NullPointer, "createFence", "fence");
  auto obj = std::make_unique<detail::FenceObject>();
  obj->signaled = (info.flags & VK_FENCE_CREATE_SIGNALED_BIT) != 0;
  std::lock_guard lock(core_->mutex);
  *fence = core_->fences.add(std::move(obj));
  return Result::Success;
}

Result Device::destroyFence(Fence fence) {
  if (!fence) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  detail::FenceObject* f = core_->fences.get(fence);
  if (f == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyFence", "fence");
  if (f->pendingSubmissions != 0) return core_->fail(ValidationId::ObjectInUse, "destroyFence", "a pending submission signals it");
  core_->fences.remove(fence);
  return Result::Success;
}

Result Device::resetFences(ArrayProxy<const Fence> fences) {
  std::lock_guard lock(core_->mutex);
  for (size_t i = 0; i < fences.size(); ++i) {
    const detail::FenceObject* f = core_->fences.get(fences[i]);
    const std::string which = "fences[" + std::to_string(i) + "]";
    if (f == nullptr) return core_->fail(ValidationId::InvalidHandle, "resetFences", which);
    if (f->pendingSubmissions != 0) return core_->fail(ValidationId::FenceResetPending, "resetFences", which);
  }
  for (Fence fence : fences) core_->fences.get(fence)->signaled = false;
  return Result::Success;
}

Result Device::getFenceStatus(Fence fence) const {
  std::lock_guard lock(core_->mutex);
  const detail::FenceObject* f = core_->fences.get(fence);
  if (f == nullptr) return core_->fail(ValidationId::InvalidHandle, "getFenceStatus", "fence");
  return f->signaled ? Result::Success : Result::NotReady;
}

Result Device::waitForFences(ArrayProxy<const Fence> fences, bool waitAll, uint64_t timeoutNs) {
  constexpr std::string_view fn = "waitForFences";
  std::unique_lock lock(core_->mutex);
  if (fences.empty()) return core_->fail(ValidationId::FenceNeverSignaled, fn, "no fences");
  bool anyCanSignal = false, allCanSignal = true;
  for (size_t i = 0; i < fences.size(); ++i) {
    const detail::FenceObject* f = core_->fences.get(fences[i]);
    if (f == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, "fences[" + std::to_string(i) + "]");
    const bool canSignal = f->signaled || f->pendingSubmissions != 0;
    anyCanSignal = anyCanSignal || canSignal;
    allCanSignal = allCanSignal && canSignal;
  }
  // A fence nothing will ever signal would make the wait hang: report a
  // timeout at once (an error unless the caller only polls).
  if (waitAll ? !allCanSignal : !anyCanSignal) {
    if (timeoutNs == 0) return Result::Timeout;
    return core_->fail(ValidationId::FenceNeverSignaled, fn, "", Result::Timeout);
  }
  auto ready = [&] {
    bool all = true, any = false;
    for (Fence fence : fences) {
      const detail::FenceObject* g = core_->fences.get(fence);
      const bool done = g == nullptr || g->signaled;
      all = all && done;
      any = any || done;
    }
    return waitAll ? all : any;
  };
  if (timeoutNs == UINT64_MAX) {
    core_->queueDone.wait(lock, ready);
  } else if (!core_->queueDone.wait_for(lock, std::chrono::nanoseconds(std::min<uint64_t>(timeoutNs, INT64_MAX)), ready)) {
    return Result::Timeout;
  }
  return core_->deviceLost ? core_->lost(fn) : Result::Success;
}

Result Device::waitIdle() { return core_->waitIdle(); }

}  // namespace softvk
