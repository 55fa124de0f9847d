// When the vertex stage runs on which slots, relative to the batches of
// primitives that read their records (the front end processes a draw's
// primitives kFlushPrimitives at a time). Every slot a primitive reads is
// shaded before it, whatever the order.
#pragma once

#include <algorithm>
#include <cstdint>
#include <vector>

#include "slots.hpp"

namespace softvk {

enum class VertexOrder : uint8_t {
  // Every slot before the first batch.
  AllFirst,
  // Non-indexed lists: each batch's own elements just before it (their
  // slots numbered from 0, SlotMap's slotsPerBatch), so that the records
  // stay small and in cache between the vertex stage and set-up.
  PerBatch,
  // Indexed lists whose slots are the compact index range: before each
  // batch, the slots up to the highest one its element blocks name
  // (SlotMap::blockHi), so that a batch's primitives mostly read records
  // shaded just before, by the same worker, while they are in cache.
  Windowed,
};

// One instance's schedule. Shade is called as shade(begin, end, recordBase):
// shade slots [begin, end) into the records from slot recordBase on.
class VertexSchedule {
 public:
  VertexSchedule(VertexOrder order, const SlotMap& slots, uint32_t primitiveVertices, uint32_t slotsPerBatch)
      : order_(order), slots_(slots), primitiveVertices_(primitiveVertices), slotsPerBatch_(slotsPerBatch),
        slotCount_(static_cast<uint32_t>(slots.vertex.size())) {}

  // The vertex records kept at once.
  uint32_t recordSlots() const { return order_ == VertexOrder::PerBatch ? std::min(slotCount_, slotsPerBatch_) : slotCount_; }

  // A draw with nothing to rasterize: every slot, batch by batch (the
  // vertex stage still runs, as on a GPU).
  template <class Shade>
  void shadeOnly(Shade&& shade) const {
    for (uint32_t b = 0; b < slotCount_; b += slotsPerBatch_) {
      shade(b, std::min(slotCount_, b + slotsPerBatch_), order_ == VertexOrder::PerBatch ? b : 0);
    }
  }
  template <class Shade>
  void start(Shade&& shade) {
    if (order_ == VertexOrder::AllFirst) shade(0, slotCount_, 0);
  }
  // Before primitives [batchBegin, batchEnd).
  template <class Shade>
  void beforeBatch(uint32_t batchBegin, uint32_t batchEnd, Shade&& shade) {
    if (order_ == VertexOrder::PerBatch) {
      const uint32_t slotBegin = batchBegin * primitiveVertices_;
      shade(slotBegin, batchEnd * primitiveVertices_, slotBegin);
    } else if (order_ == VertexOrder::Windowed) {
      const auto lastBlock = static_cast<uint32_t>((uint64_t{batchEnd} * primitiveVertices_ - 1) / kElementBlock);
      for (; blocksSeen_ <= lastBlock; ++blocksSeen_) highestSlot_ = std::max(highestSlot_, slots_.blockHi[blocksSeen_]);
      if (highestSlot_ >= shadedSlots_) {
        shade(shadedSlots_, highestSlot_ + 1, 0);
        shadedSlots_ = highestSlot_ + 1;
      }
    }
  }
  // After the last batch: the slots only an incomplete last primitive
  // names (the vertex stage still runs on them, as on a GPU).
  template <class Shade>
  void finish(Shade&& shade) {
    if (order_ == VertexOrder::Windowed && shadedSlots_ < slotCount_) shade(shadedSlots_, slotCount_, 0);
  }

 private:
  VertexOrder order_;
  const SlotMap& slots_;
  uint32_t primitiveVertices_, slotsPerBatch_, slotCount_;
  uint32_t shadedSlots_ = 0, blocksSeen_ = 0, highestSlot_ = 0;  // Windowed: slots [0, shadedSlots_) are shaded
};

}  // namespace softvk
