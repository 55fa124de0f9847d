// The draw's back end: the queue of draws and clears a flush runs, and the
// tile loop that runs them (draw.hpp has the whole flow).
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "front_end.hpp"
#include "tile_targets.hpp"
#include "softvk/pipeline/draw.hpp"

namespace softvk {

// A draw (or a clear) whose front end has run and whose back end waits for
// the flush: its own copies of the call and its resources, so the command
// stream can move on. The pointers inside point into the record itself, so
// a record is never copied or moved (the queue holds it by pointer).
struct PendingDraw {
  PendingDraw() = default;
  PendingDraw(const PendingDraw&) = delete;
  PendingDraw& operator=(const PendingDraw&) = delete;

  // Sets the record up for a draw into fb whose chunks start at `chunk`.
  void beginDraw(const DrawCall& drawCall, const Framebuffer& fb, bool otherCores, size_t chunk);
  void beginClear(const QueuedClear& c, size_t chunk);

  bool isClear = false;
  QueuedClear clear;  // when isClear
  DrawCall call;
  ShaderResources resources;
  FrontEnd fe;
  DepthStencilOps ds;
  OutputMergerOps om;
  size_t chunkBegin = 0, chunkEnd = 0;  // its chunks in the flush's chunk list
};

// What a flush runs: the queued entries, in API order, into one framebuffer.
struct BackEndWork {
  std::span<const std::unique_ptr<PendingDraw>> pending;
  const std::vector<Chunk>* chunks = nullptr;
  const Framebuffer* fb = nullptr;
  bool avx512 = false;       // fragment stages run their AVX-512 entries
  bool depthInTile = false;  // the depth/stencil target lives in tile buffers (Renderer::flush's discardDepthStencil)
  const Deadline* deadline = nullptr;
};

// Back end: every tile visits the pending draws in order, each draw's
// chunks in order and their primitives in order, so each pixel sees the
// primitives of the whole batch in API order while its tile stays in cache.
// quadCounts and scratch (one per executor of the pool) are reused from
// flush to flush.
void runBackEnd(WorkerPool& pool, const BackEndWork& work, std::vector<uint64_t>& quadCounts, std::vector<TileScratch>& scratch,
                DrawStats& stats);

}  // namespace softvk
