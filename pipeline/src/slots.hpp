// Vertex slots: which vertex record each element of a draw's stream reads.
// A slot is shaded once per instance; the elements that name the same
// vertex share its slot when the draw's indices span a compact range.
#pragma once

#include <cstdint>
#include <vector>

#include "softvk/pipeline/draw.hpp"

namespace softvk {

inline constexpr uint32_t kElementBlock = 65536;  // elements per index-fetch task

struct SlotMap {
  std::vector<uint32_t> stream;  // per element: its slot, or kRestart
  std::vector<uint32_t> vertex;  // per slot: the vertex index it shades
  // Per block of kElementBlock elements: the highest slot its elements
  // name, when the slots are the compact index range (else unused).
  std::vector<uint32_t> blockHi;
  std::vector<uint32_t> blockLo;  // the same for the lowest index, while the range is found
  bool rangeSlots = false;        // the slots are the index range, lowest index first
};

// Fills `map` for the draw's elements. Non-indexed draws give element i
// slot i, or i modulo slotsPerBatch when slotsPerBatch is not 0 (batches
// of slots shaded one after the other, each numbered from 0). Indexed
// draws shade the referenced index range once when it is compact (at most
// twice the element count, plus 1024), else one slot per element. restart:
// the restart index ends a strip and names no vertex. Returns false when
// no element names a vertex.
bool assignSlots(WorkerPool& pool, const DrawCall& call, bool restart, uint32_t slotsPerBatch, SlotMap& map);

}  // namespace softvk
