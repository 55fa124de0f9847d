// Rasterizer: which pixels of a region a set-up primitive covers, as 2x2
// quads ("Rasterization", single sample at the pixel centre).
//
// Quads are aligned to even pixel coordinates. Lane order within a quad is
// TL, TR, BL, BR (bit 0..3 of the mask); lanes outside the region or the
// primitive are not covered but still exist as helper lanes for derivatives.
#pragma once

#include <cstdint>
#include <vector>

#include "softvk/pipeline/setup.hpp"

namespace softvk {

struct QuadCoverage {
  int32_t x = 0, y = 0;  // top-left pixel (even)
  uint32_t mask = 0;     // covered lanes
};

// Appends the covered quads of `prim` inside `region`. The region is walked
// in 8x8-pixel blocks: a block whose four corner pixels are all outside one
// edge is skipped, one whose corners are inside every edge is emitted as
// full quads without per-pixel tests (edges are linear, so the corners
// decide), and the rest are tested pixel by pixel. Quads come block by
// block; within a primitive every pixel appears at most once, so the order
// does not change any result.
void rasterizePrimitive(const PrimitiveSetup& prim, const PixelRect& region, std::vector<QuadCoverage>& out);
// The plain version: every quad of the bounding box, pixel by pixel, in row
// order. The test of the block walk above (same quads, same masks).
void rasterizePrimitiveReference(const PrimitiveSetup& prim, const PixelRect& region, std::vector<QuadCoverage>& out);

}  // namespace softvk
