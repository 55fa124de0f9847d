#include "softvk/pipeline/threads.hpp"

namespace softvk {

WorkerPool::WorkerPool(uint32_t workers) {
  threads_.reserve(workers);
  for (uint32_t i = 0; i < workers; ++i) threads_.emplace_back([this] { workerLoop(); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run(uint32_t count, void (*fn)(void*, uint32_t), void* ctx) {
  if (count == 0) return;
  if (threads_.empty()) {
    for (uint32_t i = 0; i < count; ++i) fn(ctx, i);
    return;
  }
  std::lock_guard runLock(runMutex_);
  std::unique_lock lock(mutex_);
  fn_ = fn;
  ctx_ = ctx;
  count_ = count;
  next_ = 0;
  busy_ = static_cast<uint32_t>(threads_.size());
  ++generation_;
  wake_.notify_all();
  done_.wait(lock, [this] { return busy_ == 0; });
  fn_ = nullptr;
  ctx_ = nullptr;
}

void WorkerPool::workerLoop() {
  uint64_t seen = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    while (next_ < count_) {
      const uint32_t i = next_++;
      lock.unlock();
      fn_(ctx_, i);
      lock.lock();
    }
    if (--busy_ == 0) done_.notify_one();
  }
}

}  // namespace softvk
