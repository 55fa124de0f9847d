// The targets as one tile of the back end addresses them: the images, or
// the executor's own tile buffers, which stay in its cache while the tile
// runs (draw.hpp has the whole flow).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "softvk/pipeline/draw.hpp"
#include "softvk/pipeline/rasterizer.hpp"
#include "softvk/pipeline/setup.hpp"

namespace softvk {

// QueuedClear::attachment of the depth/stencil target, and its bit in a
// mask of attachments.
inline constexpr uint32_t kDepthStencilAttachment = kMaxColorAttachments;

// A tile's own copy of a target: the tile's texels at kTileSize texels per
// row, the tile's corner first.
inline constexpr size_t kMaxTileTexelBytes = 8;
struct TileTexels {
  alignas(64) std::byte texels[size_t{kTileSize} * kTileSize * kMaxTileTexelBytes];
};

// What one executor of the back end works in, tile after tile. The buffers
// are made by the first flush that has a target for them. Cache lines of
// its own: the rasterizer rewrites `quads`' end for every primitive.
struct alignas(64) TileScratch {
  std::vector<QuadCoverage> quads;    // one primitive's quads in the tile: reserved for all of them
  std::unique_ptr<TileTexels> depth;  // the depth/stencil target (discarded by the flush, or stored from the tile)
  std::array<std::unique_ptr<TileTexels>, kMaxColorAttachments> color;
};

// Applies the part of a clear inside `tile`. stream: no later entry of the
// flush reads or writes the tile (it has no primitive binned), so a clear of
// 4-byte texels goes straight to memory with streaming stores, not through
// the cache: a tile that only gets cleared costs a write of its lines
// instead of a read for ownership and a write back. The caller fences
// (_mm_sfence) before anything reads them.
void applyClear(const QueuedClear& c, const PixelRect& tile, bool stream = false);

// Where a tile's entries find the targets.
//  - Depth/stencil, when the flush discards it (Renderer::flush's
//    discardDepthStencil): a tile buffer, loaded from the image unless the
//    tile starts with a clear of it (or has no draw), never written back.
//  - Any target of at most kMaxTileTexelBytes per texel, colour or a
//    stored depth/stencil, in a tile with a draw that starts by clearing
//    the whole tile: a tile buffer written to the image at the end with
//    streaming stores, so the image's lines are never read into the cache
//    (a clear through the cache reads each line for ownership first, and
//    the images are far larger than the cache).
// A tile with no draw keeps its other targets in the images, its clears
// of 4-byte texels streamed (applyClear's stream). The values are the same
// whichever way a tile goes.
class TileTargets {
 public:
  // drawn: some draw of the flush has a primitive binned in the tile.
  // depthInTile: the flush discards the depth/stencil target. startsCleared:
  // bit a set when the first of the flush's entries that touches attachment
  // a (kDepthStencilAttachment: the depth/stencil target) is a clear that
  // replaces every byte of the tile's texels.
  TileTargets(const Framebuffer& fb, TileScratch& scratch, const PixelRect& rect, bool drawn, bool depthInTile, uint32_t startsCleared);

  // The clear as the tile applies it.
  void clear(const QueuedClear& c);
  // A draw's depth/stencil and output operations as the tile addresses them
  // (`ops` when no colour target of it is in a tile buffer, else `copy`).
  DepthStencilOps depthStencil(const DepthStencilOps& ops) const;
  const OutputMergerOps* output(const OutputMergerOps& ops, OutputMergerOps& copy) const;
  // The end of the tile: the held targets written to the images, and the
  // streaming stores fenced, before the flush returns.
  void finish();

 private:
  const Framebuffer& fb_;
  PixelRect rect_;
  bool drawn_;
  DepthStencilTarget depth_;     // the image's, or the tile buffer's when depthInBuffer_
  bool depthInBuffer_ = false;
  bool depthStored_ = false;     // depth/stencil held in the tile buffer, written back at the end
  std::array<ColorTarget, kMaxColorAttachments> color_{};  // the tile buffers of the held colour targets
  uint32_t heldColor_ = 0;       // bit i: colour target i is in color_[i]
  bool streamed_ = false;
};

}  // namespace softvk
