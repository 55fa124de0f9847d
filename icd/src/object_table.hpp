// The handle plumbing every object type shares: a slot table with a
// generation per slot, so stale handles are detected instead of dereferenced.
// Not thread-safe by itself: DeviceCore's mutex guards every table.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "softvk/handle.hpp"

namespace softvk::detail {

template <class Tag, class T>
class ObjectTable {
 public:
  using HandleType = Handle<Tag>;
  // device: the identity its handles carry (a handle of another device is
  // not found).
  explicit ObjectTable(uint32_t device) : device_(device) {}

  HandleType add(std::unique_ptr<T> object) {
    uint32_t index;
    if (!free_.empty()) {
      index = free_.back();
      free_.pop_back();
    } else {
      index = static_cast<uint32_t>(slots_.size());
      slots_.push_back({});
    }
    Slot& s = slots_[index];
    s.object = std::move(object);
    ++live_;
    return {index, s.generation, device_};
  }

  T* get(HandleType h) const {
    if (h.generation == 0 || h.device != device_ || h.index >= slots_.size()) return nullptr;
    const Slot& s = slots_[h.index];
    return s.generation == h.generation ? s.object.get() : nullptr;
  }

  // Frees the object; the slot's generation moves on so old handles go stale.
  std::unique_ptr<T> remove(HandleType h) {
    if (get(h) == nullptr) return nullptr;
    Slot& s = slots_[h.index];
    std::unique_ptr<T> out = std::move(s.object);
    if (++s.generation == 0) s.generation = 1;
    free_.push_back(h.index);
    --live_;
    return out;
  }

  template <class F> void forEach(F f) const {
    for (uint32_t i = 0; i < slots_.size(); ++i) {
      if (slots_[i].object) f(HandleType{i, slots_[i].generation, device_}, *slots_[i].object);
    }
  }

  size_t live() const { return live_; }
  void clear() {
    slots_.clear();
    free_.clear();
    live_ = 0;
  }

 private:
  struct Slot {
    std::unique_ptr<T> object;
    uint32_t generation = 1;
  };
  uint32_t device_;
  std::vector<Slot> slots_;
  std::vector<uint32_t> free_;
  size_t live_ = 0;
};

}  // namespace softvk::detail
