#include "softvk/pipeline/output_merger.hpp"

#include "softvk/pipeline/blend.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/fast_paths.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>


namespace softvk {

void writeColor(const OutputMergerOps& ops, uint32_t index, int32_t x, int32_t y, const Vec4<float>& src) {
  const ColorTarget& t = ops.color[index];
  if (t.data == nullptr) return;
  const VkPipelineColorBlendAttachmentState& st = ops.blend->attachments[index];
  const VkColorComponentFlags writeMask = st.colorWriteMask;
  if (writeMask == 0) return;
  std::byte* texel = texelAddress(t, x, y);
  const bool needDst = st.blendEnable || writeMask != 0xf;
  Vec4<float> out = src;
  if (needDst) {
    const Vec4<float> dst = loadColor(t.format, texel);
    if (st.blendEnable) {
      const auto& constants = ops.dynamicBlendConstants ? ops.dynamic->blendConstants : ops.blend->blendConstants;
      const bool clampInputs = formatInfo(t.format).numeric != NumericType::Sfloat;
      out = blend(st, src, dst, constants, clampInputs);
    }
    for (int c = 0; c < 4; ++c) {
      if (!(writeMask & (1u << c))) out[c] = dst[c];
    }
  }
  storeColor(t.format, texel, out);
}

void writeQuad(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors) {
  writeQuadWith(outputFastPath(ops), ops, x, y, mask, colors);
}

void writeQuadReference(const OutputMergerOps& ops, int32_t x, int32_t y, uint32_t mask, const Vec4<Quad>* colors) {
  for (uint32_t i = 0; i < ops.colorCount; ++i) {
    for (uint32_t lane = 0; lane < 4; ++lane) {
      if (!(mask & (1u << lane))) continue;
      const int l = static_cast<int>(lane);
      writeColor(ops, i, x + static_cast<int32_t>(lane & 1u), y + static_cast<int32_t>(lane >> 1),
                 {colors[i].x[l], colors[i].y[l], colors[i].z[l], colors[i].w[l]});
    }
  }
}

}  // namespace softvk
