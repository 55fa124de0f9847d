// The targets of one tile (tile_targets.hpp).
#include "tile_targets.hpp"

#include <algorithm>
#include <cstring>

#if defined(__AVX2__)
#include <immintrin.h>
#endif

#include "softvk/pipeline/format.hpp"

namespace softvk {
namespace {

// Stores `width` copies of the 4-byte texel `v` from p on, with streaming
// stores where 32-byte aligned (the caller fences).
void streamRow4(std::byte* p, size_t width, uint32_t v) {
  size_t x = 0;
#if defined(__AVX2__)
  for (; x < width && (reinterpret_cast<uintptr_t>(p + x * 4) & 31) != 0; ++x) std::memcpy(p + x * 4, &v, 4);
  const __m256i eight = _mm256_set1_epi32(static_cast<int32_t>(v));
  for (; x + 8 <= width; x += 8) _mm256_stream_si256(reinterpret_cast<__m256i*>(p + x * 4), eight);
#endif
  for (; x < width; ++x) std::memcpy(p + x * 4, &v, 4);
}

// Copies `bytes` bytes to dst with streaming stores where dst is 32-byte
// aligned (the caller fences).
void streamCopy(std::byte* dst, const std::byte* src, size_t bytes) {
  size_t k = 0;
#if defined(__AVX2__)
  k = std::min(bytes, (32 - (reinterpret_cast<uintptr_t>(dst) & 31)) & 31);
  std::memcpy(dst, src, k);
  for (; k + 32 <= bytes; k += 32) {
    _mm256_stream_si256(reinterpret_cast<__m256i*>(dst + k), _mm256_loadu_si256(reinterpret_cast<const __m256i*>(src + k)));
  }
#endif
  std::memcpy(dst + k, src + k, bytes - k);
}

// `target` moved to the tile buffer: the same texels, addressed from the
// tile's corner at kTileSize texels per row.
template <class Target>
Target inTileBuffer(Target target, TileTexels& buffer, const PixelRect& tile) {
  target.data = buffer.texels;
  target.rowPitch = size_t{kTileSize} * target.texelBytes;
  target.originX = tile.x0;
  target.originY = tile.y0;
  return target;
}

// `to` addressed where `from` is (texelAddress's fields), its format and
// aspects as they were.
template <class To, class From>
void addressAs(To& to, const From& from) {
  to.data = from.data;
  to.rowPitch = from.rowPitch;
  to.originX = from.originX;
  to.originY = from.originY;
}

// Copies the texels of `rect` from one target to another of the same format.
template <class Target>
void copyTexels(const Target& to, const Target& from, const PixelRect& rect, bool stream) {
  const size_t rowBytes = static_cast<size_t>(rect.x1 - rect.x0) * from.texelBytes;
  for (int32_t y = rect.y0; y < rect.y1; ++y) {
    std::byte* dst = texelAddress(to, rect.x0, y);
    const std::byte* src = texelAddress(from, rect.x0, y);
    if (stream) {
      streamCopy(dst, src, rowBytes);
    } else {
      std::memcpy(dst, src, rowBytes);
    }
  }
}

}  // namespace

void applyClear(const QueuedClear& c, const PixelRect& tile, bool stream) {
  const int32_t x0 = std::max(tile.x0, c.rect.offset.x), y0 = std::max(tile.y0, c.rect.offset.y);
  const auto x1 = static_cast<int32_t>(std::min<int64_t>(tile.x1, int64_t{c.rect.offset.x} + c.rect.extent.width));
  const auto y1 = static_cast<int32_t>(std::min<int64_t>(tile.y1, int64_t{c.rect.offset.y} + c.rect.extent.height));
  if (x0 >= x1 || y0 >= y1) return;
  const size_t width = static_cast<size_t>(x1 - x0);
  for (int32_t y = y0; y < y1; ++y) {
    std::byte* p = texelAddress(c, x0, y);
    if (!c.wholeTexel) {
      for (size_t x = 0; x < width; ++x, p += c.texelBytes) {
        if (c.depth) storeDepth(c.format, p, c.depthValue);
        if (c.stencil) storeStencil(c.format, p, c.stencilValue);
      }
    } else if (c.texelBytes == 4) {
      uint32_t v;
      std::memcpy(&v, c.texel.data(), 4);
      if (stream) {
        streamRow4(p, width, v);
      } else {
        for (size_t x = 0; x < width; ++x) std::memcpy(p + x * 4, &v, 4);
      }
    } else {
      for (size_t x = 0; x < width; ++x, p += c.texelBytes) std::memcpy(p, c.texel.data(), c.texelBytes);
    }
  }
}

TileTargets::TileTargets(const Framebuffer& fb, TileScratch& scratch, const PixelRect& rect, bool drawn, bool depthInTile,
                         uint32_t startsCleared)
    : fb_(fb), rect_(rect), drawn_(drawn), depth_(fb.depthStencil) {
  const DepthStencilTarget& image = fb.depthStencil;
  const bool depthCleared = image.data != nullptr && drawn && (startsCleared & (1u << kDepthStencilAttachment)) != 0;
  depthStored_ = !depthInTile && depthCleared && scratch.depth != nullptr && image.texelBytes <= kMaxTileTexelBytes;
  depthInBuffer_ = depthInTile || depthStored_;
  if (depthInBuffer_) {
    depth_ = inTileBuffer(image, *scratch.depth, rect);
    // (A tile without a draw never reads it: its contents do not matter.)
    if (depthInTile && drawn && !depthCleared) copyTexels(depth_, image, rect, false);
  }
  if (!drawn) return;
  for (uint32_t i = 0; i < fb.colorCount; ++i) {
    const ColorTarget& c = fb.color[i];
    if (scratch.color[i] == nullptr || c.data == nullptr || c.texelBytes > kMaxTileTexelBytes || (startsCleared & (1u << i)) == 0) {
      continue;
    }
    color_[i] = inTileBuffer(c, *scratch.color[i], rect);
    heldColor_ |= 1u << i;
  }
}

void TileTargets::clear(const QueuedClear& c) {
  const bool depth = c.attachment == kDepthStencilAttachment;
  if (depth ? depthInBuffer_ : (heldColor_ & (1u << c.attachment)) != 0) {
    QueuedClear own = c;
    if (depth) {
      addressAs(own, depth_);
    } else {
      addressAs(own, color_[c.attachment]);
    }
    applyClear(own, rect_);
    return;
  }
  applyClear(c, rect_, !drawn_);
  streamed_ = streamed_ || !drawn_;
}

DepthStencilOps TileTargets::depthStencil(const DepthStencilOps& ops) const {
  DepthStencilOps own = ops;
  if (depthInBuffer_) addressAs(own.target, depth_);
  return own;
}

const OutputMergerOps* TileTargets::output(const OutputMergerOps& ops, OutputMergerOps& copy) const {
  if (heldColor_ == 0) return &ops;
  copy = ops;
  for (uint32_t i = 0; i < copy.colorCount; ++i) {
    if ((heldColor_ & (1u << i)) != 0) addressAs(copy.color[i], color_[i]);
  }
  return &copy;
}

void TileTargets::finish() {
  if (depthStored_) copyTexels(fb_.depthStencil, depth_, rect_, true);
  for (uint32_t i = 0; i < fb_.colorCount; ++i) {
    if ((heldColor_ & (1u << i)) != 0) copyTexels(fb_.color[i], color_[i], rect_, true);
  }
#if defined(__AVX2__)
  if (heldColor_ != 0 || depthStored_ || streamed_) _mm_sfence();
#endif
}

}  // namespace softvk
