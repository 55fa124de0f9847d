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

// Appends the covered quads of `prim` inside `region` (in row order).
void rasterizePrimitive(const PrimitiveSetup& prim, const PixelRect& region, std::vector<QuadCoverage>& out);

}  // namespace softvk
