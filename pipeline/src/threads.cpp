#include "softvk/pipeline/threads.hpp"

namespace softvk {

WorkerPool::WorkerPool(uint32_t workers) : shareNext_(workers), shareEnd_(workers) {
  threads_.reserve(workers);
  for (uint32_t i = 0; i < workers; ++i) threads_.emplace_back([this, i] { workerLoop(i); });
}

WorkerPool::~WorkerPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

void WorkerPool::run(uint32_t count, void (*fn)(void*, uint32_t), void* ctx, bool affine) {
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
  affine_ = affine;
  if (affine) {
    const uint64_t workers = threads_.size();
    for (uint64_t w = 0; w < workers; ++w) {
      shareNext_[w] = static_cast<uint32_t>(w * count / workers);
      shareEnd_[w] = static_cast<uint32_t>((w + 1) * count / workers);
    }
  }
  busy_ = static_cast<uint32_t>(threads_.size());
  ++generation_;
  wake_.notify_all();
  done_.wait(lock, [this] { return busy_ == 0; });
  fn_ = nullptr;
  ctx_ = nullptr;
}

bool WorkerPool::takeIndex(uint32_t self, uint32_t* index) {
  if (!affine_) {
    if (next_ >= count_) return false;
    *index = next_++;
    return true;
  }
  // Own share first, then the others' (from the worker after self on).
  const auto workers = static_cast<uint32_t>(threads_.size());
  for (uint32_t k = 0; k < workers; ++k) {
    const uint32_t w = (self + k) % workers;
    if (shareNext_[w] < shareEnd_[w]) {
      *index = shareNext_[w]++;
      return true;
    }
  }
  return false;
}

void WorkerPool::workerLoop(uint32_t self) {
  uint64_t seen = 0;
  std::unique_lock lock(mutex_);
  for (;;) {
    wake_.wait(lock, [&] { return stop_ || generation_ != seen; });
    if (stop_) return;
    seen = generation_;
    uint32_t i;
    while (takeIndex(self, &i)) {
      lock.unlock();
      fn_(ctx_, i);
      lock.lock();
    }
    if (--busy_ == 0) done_.notify_one();
  }
}

}  // namespace softvk
