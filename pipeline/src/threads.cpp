#include "softvk/pipeline/threads.hpp"

#include <algorithm>

namespace softvk {
namespace {

void cpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// Polls ready() for up to `limit`; whether it became true. Yields now and
// then, so a spinning thread gives way where threads outnumber cores.
template <class Ready>
bool spinUntil(Ready ready, std::chrono::microseconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  for (uint32_t k = 1;; ++k) {
    if (ready()) return true;
    cpuRelax();
    if (k % 64 == 0) {
      if (std::chrono::steady_clock::now() >= until) return false;
      std::this_thread::yield();
    }
  }
}

}  // namespace

WorkerPool::WorkerPool(uint32_t workers) : workers_(workers) {
  const uint32_t executors = std::max(workers, 1u);
  shareNext_.resize(executors);
  shareEnd_.resize(executors);
  threads_.reserve(executors - 1);
  for (uint32_t i = 1; i < executors; ++i) threads_.emplace_back([this, i] { workerLoop(i); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run(uint32_t count, void (*fn)(void*, uint32_t, uint32_t), void* ctx, bool affine) {
  if (count == 0) return;
  if (threads_.empty()) {
    for (uint32_t i = 0; i < count; ++i) fn(ctx, i, 0);
    return;
  }
  std::lock_guard runLock(runMutex_);
  std::unique_lock lock(mutex_);
  fn_ = fn;
  ctx_ = ctx;
  count_ = count;
  next_ = 0;
  affine_ = affine;
  if (affine) {
    const uint64_t executors = shareNext_.size();
    for (uint64_t w = 0; w < executors; ++w) {
      shareNext_[w] = static_cast<uint32_t>(w * count / executors);
      shareEnd_[w] = static_cast<uint32_t>((w + 1) * count / executors);
    }
  }
  generation_.fetch_add(1, std::memory_order_release);
  wake_.notify_all();
  runIndices(0, lock);
  // Every index is handed out: wait for those pool threads still run. A pool
  // thread that wakes later finds nothing left and goes back to waiting.
  if (inFlight_.load() != 0) {
    lock.unlock();
    spinUntil([this] { return inFlight_.load(std::memory_order_acquire) == 0; }, kSpin);
    lock.lock();
    done_.wait(lock, [this] { return inFlight_.load() == 0; });
  }
  fn_ = nullptr;
  ctx_ = nullptr;
}

void WorkerPool::runIndices(uint32_t self, std::unique_lock<std::mutex>& lock) {
  const bool poolThread = self != 0;
  uint32_t i;
  while (takeIndex(self, &i)) {
    void (*fn)(void*, uint32_t, uint32_t) = fn_;
    void* ctx = ctx_;
    if (poolThread) inFlight_.fetch_add(1);
    lock.unlock();
    fn(ctx, i, self);
    lock.lock();
    if (poolThread && inFlight_.fetch_sub(1) == 1) done_.notify_one();
  }
}

bool WorkerPool::takeIndex(uint32_t self, uint32_t* index) {
  if (fn_ == nullptr) return false;  // between calls
  if (!affine_) {
    if (next_ >= count_) return false;
    *index = next_++;
    return true;
  }
  // Own share first, then the others' (from the executor after self on).
  const auto executors = static_cast<uint32_t>(shareNext_.size());
  for (uint32_t k = 0; k < executors; ++k) {
    const uint32_t w = (self + k) % executors;
    if (shareNext_[w] < shareEnd_[w]) {
      *index = shareNext_[w]++;
      return true;
    }
  }
  return false;
}

void WorkerPool::workerLoop(uint32_t self) {
  uint64_t seen = 0;
  for (;;) {
    spinUntil([&] { return stop_.load(std::memory_order_relaxed) || generation_.load(std::memory_order_acquire) != seen; }, kSpin);
    std::unique_lock lock(mutex_);
    wake_.wait(lock, [&] { return stop_.load() || generation_.load() != seen; });
    if (stop_.load()) return;
    seen = generation_.load();
    runIndices(self, lock);
  }
}

}  // namespace softvk
