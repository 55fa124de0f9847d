// Worker threads for the draw executor.
//
// A WorkerPool owns exactly `workers` threads; 0 means everything runs
// synchronously on the calling thread. parallelFor hands out indices
// dynamically, so which thread runs which index varies, but every index
// writes only its own output, which is what keeps images bit-identical for
// any worker count.
//
// Why not oneTBB: a tbb::task_arena cannot run more threads than the
// process-wide limit (hardware threads) without a global tbb::global_control,
// so "7 workers" on this 2-core machine would silently be 2, and libtbb is not
// built with ThreadSanitizer, whose clean runs the threaded tests require.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>
#include <vector>

namespace softvk {

class WorkerPool {
 public:
  explicit WorkerPool(uint32_t workers);
  ~WorkerPool();
  WorkerPool(const WorkerPool&) = delete;
  WorkerPool& operator=(const WorkerPool&) = delete;

  uint32_t workerCount() const { return static_cast<uint32_t>(threads_.size()); }

  // Calls fn(i) for every i in [0, count); returns when all calls are done.
  template <class F>
  void parallelFor(uint32_t count, F&& fn) {
    run(count, [](void* c, uint32_t i) { (*static_cast<std::remove_reference_t<F>*>(c))(i); }, &fn, false);
  }
  // The same, but worker w takes the indices of the w-th contiguous share of
  // [0, count) first, and only then helps with the others. Two calls with the
  // same count thus mostly run index i on the same worker: a stage that
  // reads what the previous one wrote at nearby indices (the primitives of a
  // mesh read the vertices shaded just before) finds it in its own cache.
  template <class F>
  void parallelForAffine(uint32_t count, F&& fn) {
    run(count, [](void* c, uint32_t i) { (*static_cast<std::remove_reference_t<F>*>(c))(i); }, &fn, true);
  }

 private:
  void run(uint32_t count, void (*fn)(void*, uint32_t), void* ctx, bool affine);
  void workerLoop(uint32_t self);
  bool takeIndex(uint32_t self, uint32_t* index);  // under mutex_

  std::vector<std::thread> threads_;
  std::mutex runMutex_;  // one parallelFor at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  uint64_t generation_ = 0;
  bool stop_ = false;
  void (*fn_)(void*, uint32_t) = nullptr;
  void* ctx_ = nullptr;
  uint32_t count_ = 0;
  uint32_t next_ = 0;     // next index to hand out (under mutex_)
  uint32_t busy_ = 0;     // workers still inside the current job
  bool affine_ = false;
  std::vector<uint32_t> shareNext_, shareEnd_;  // per worker: its share's next index and end (affine runs)
};

}  // namespace softvk
