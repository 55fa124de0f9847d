// Worker threads for the draw executor.
//
// A WorkerPool runs tasks on `workers` executors: the thread that calls
// parallelFor is one of them, and the pool owns the other workers - 1
// threads (0 and 1 both mean everything runs on the calling thread).
// parallelFor hands out indices dynamically, so which thread runs which index
// varies, but every index writes only its own output, which is what keeps
// images bit-identical for any worker count.
//
// The caller works instead of waiting: a pool thread that is slow to wake
// (waking a sleeping CPU of a virtual machine can take a scheduler tick)
// only means fewer hands for that call, never a stall,
// since the caller waits only for indices a pool thread already runs. Pool
// threads spin a short while (kSpin) after a call before they sleep, so the
// calls a frame makes one after the other find them awake.
//
// Why not oneTBB: a tbb::task_arena cannot run more threads than the
// process-wide limit (hardware threads) without a global tbb::global_control,
// so "7 workers" on a 2-core machine would silently be 2, and libtbb is not
// built with ThreadSanitizer, whose clean runs the threaded tests require.
#pragma once

#include <atomic>
#include <chrono>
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

  // The count it was made with (0: synchronous; the executors are max(1, it)).
  uint32_t workerCount() const { return workers_; }
  uint32_t executorCount() const { return static_cast<uint32_t>(shareNext_.size()); }

  // Calls fn(i) for every i in [0, count); returns when all calls are done.
  template <class F>
  void parallelFor(uint32_t count, F&& fn) {
    run(count, [](void* c, uint32_t i, uint32_t) { (*static_cast<std::remove_reference_t<F>*>(c))(i); }, &fn, false);
  }
  // The same, but executor w (0: the caller) takes the indices of the w-th
  // contiguous share of [0, count) first, and only then helps with the
  // others. Two calls with the same count thus mostly run index i on the
  // same thread: a stage that reads what the previous one wrote at nearby
  // indices (the primitives of a mesh read the vertices shaded just before)
  // finds it in its own cache.
  template <class F>
  void parallelForAffine(uint32_t count, F&& fn) {
    run(count, [](void* c, uint32_t i, uint32_t) { (*static_cast<std::remove_reference_t<F>*>(c))(i); }, &fn, true);
  }
  // parallelForAffine calling fn(i, executor), where executor, in
  // [0, executorCount()), is the one running index i (0: the caller). An
  // executor runs one index at a time, so fn may use scratch owned per
  // executor, made before the call: unlike thread_local scratch made on
  // first use, it cannot be allocated in whichever later call first finds
  // a pool thread awake.
  template <class F>
  void parallelForAffineOnExecutors(uint32_t count, F&& fn) {
    run(count, [](void* c, uint32_t i, uint32_t e) { (*static_cast<std::remove_reference_t<F>*>(c))(i, e); }, &fn, true);
  }

  // How long a pool thread spins for the next call before it sleeps, and
  // the caller for the last running indices before it sleeps.
  static constexpr std::chrono::microseconds kSpin{200};

 private:
  void run(uint32_t count, void (*fn)(void*, uint32_t, uint32_t), void* ctx, bool affine);
  void workerLoop(uint32_t self);
  void runIndices(uint32_t self, std::unique_lock<std::mutex>& lock);  // takes and runs indices until none is left
  bool takeIndex(uint32_t self, uint32_t* index);                        // under mutex_

  uint32_t workers_;
  std::vector<std::thread> threads_;  // workers_ - 1 of them
  std::mutex runMutex_;  // one parallelFor at a time
  std::mutex mutex_;
  std::condition_variable wake_, done_;
  std::atomic<uint64_t> generation_{0};  // one per call; written under mutex_, read spinning without it
  std::atomic<bool> stop_{false};
  std::atomic<uint32_t> inFlight_{0};  // indices being run by pool threads; written under mutex_
  void (*fn_)(void*, uint32_t, uint32_t) = nullptr;
  void* ctx_ = nullptr;
  uint32_t count_ = 0;
  uint32_t next_ = 0;  // next index to hand out (under mutex_)
  bool affine_ = false;
  std::vector<uint32_t> shareNext_, shareEnd_;  // per executor: its share's next index and end (affine runs)
};

}  // namespace softvk
