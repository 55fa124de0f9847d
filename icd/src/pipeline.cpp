// Graphics pipelines: create-info validation and normalization.
#include "softvk/pipeline/mutation.hpp"
#include <cmath>

#include "device_core.hpp"
#include "softvk/device.hpp"
#include "softvk/pipeline/blend.hpp"

namespace softvk {

using detail::DeviceCore;

namespace {

bool validCompare(VkCompareOp op) { return op >= VK_COMPARE_OP_NEVER && op <= VK_COMPARE_OP_ALWAYS; }
bool validStencilOp(VkStencilOp op) { return op >= VK_STENCIL_OP_KEEP && op <= VK_STENCIL_OP_DECREMENT_AND_WRAP; }
bool validStencil(const VkStencilOpState& s) {
  return validStencilOp(s.failOp) && validStencilOp(s.passOp) && validStencilOp(s.depthFailOp) && validCompare(s.compareOp);
}
bool coreFactor(VkBlendFactor f) { return f >= VK_BLEND_FACTOR_ZERO && f <= VK_BLEND_FACTOR_SRC_ALPHA_SATURATE; }
bool coreOp(VkBlendOp op) { return op >= VK_BLEND_OP_ADD && op <= VK_BLEND_OP_MAX; }

uint32_t dynamicBit(VkDynamicState s) {
  switch (s) {
    case VK_DYNAMIC_STATE_VIEWPORT: return kDynamicViewport;
    case VK_DYNAMIC_STATE_SCISSOR: return kDynamicScissor;
    case VK_DYNAMIC_STATE_DEPTH_BIAS: return kDynamicDepthBias;
    case VK_DYNAMIC_STATE_BLEND_CONSTANTS: return kDynamicBlendConstants;
    case VK_DYNAMIC_STATE_LINE_WIDTH: return kDynamicLineWidth;
    case VK_DYNAMIC_STATE_STENCIL_REFERENCE: return kDynamicStencilReference;
    case VK_DYNAMIC_STATE_STENCIL_COMPARE_MASK: return kDynamicStencilCompareMask;
    case VK_DYNAMIC_STATE_STENCIL_WRITE_MASK: return kDynamicStencilWriteMask;
    default: return 0;
  }
}

}  // namespace

Result Device::createGraphicsPipeline(const GraphicsPipelineCreateInfo& info, ShaderProgram program, Pipeline* pipeline) {
  constexpr std::string_view fn = "createGraphicsPipeline";
  if (pipeline == nullptr) return core_->fail(ValidationId::NullPointer, fn, "pipeline");
  if (program.vertex == nullptr || program.fragment == nullptr) {
    return core_->fail(ValidationId::NullPointer, fn, "the shader program has no entry points");
  }
  auto obj = std::make_unique<detail::PipelineObject>();
  GraphicsState& st = obj->state;
  const DeviceLimits& lim = limits();

  // Vertex input.
  if (info.vertexBindings.size() > kMaxVertexBindings || info.vertexAttributes.size() > kMaxVertexAttributes) {
    return core_->fail(ValidationId::PipelineVertexInputInvalid, fn, "too many bindings or attributes");
  }
  uint32_t bindingMask = 0, locationMask = 0;
  for (const auto& b : info.vertexBindings) {
    if (b.binding >= kMaxVertexBindings || (bindingMask & (1u << b.binding)) || b.stride > lim.maxVertexInputBindingStride ||
        (b.inputRate != VK_VERTEX_INPUT_RATE_VERTEX && b.inputRate != VK_VERTEX_INPUT_RATE_INSTANCE)) {
      return core_->fail(ValidationId::PipelineVertexInputInvalid, fn,
                         "binding " + std::to_string(b.binding) + " (stride " + std::to_string(b.stride) + ")");
    }
    bindingMask |= 1u << b.binding;
    st.vertexInput.bindings[st.vertexInput.bindingCount++] = b;
  }
  for (const auto& a : info.vertexAttributes) {
    if (a.location >= kMaxVertexAttributes || (locationMask & (1u << a.location)) || a.binding >= kMaxVertexBindings ||
        !(bindingMask & (1u << a.binding)) || vertexFormatSize(a.format) == 0) {
      return core_->fail(ValidationId::PipelineVertexInputInvalid, fn,
                         "attribute location " + std::to_string(a.location) + ", binding " + std::to_string(a.binding) +
                             ", format " + detail::describeFormat(a.format));
    }
    locationMask |= 1u << a.location;
    st.vertexInput.attributes[st.vertexInput.attributeCount++] = a;
  }

  // Input assembly.
  const VkPrimitiveTopology topo = info.inputAssembly.topology;
  if (topo > VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN) {
    return core_->fail(ValidationId::PipelineTopologyUnsupported, fn, "topology " + std::to_string(topo));
  }
  const bool list = topo == VK_PRIMITIVE_TOPOLOGY_POINT_LIST || topo == VK_PRIMITIVE_TOPOLOGY_LINE_LIST ||
                    topo == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  if (list && info.inputAssembly.primitiveRestartEnable) {
    return core_->fail(ValidationId::PipelinePrimitiveRestartList, fn, "topology " + std::to_string(topo));
  }
  st.inputAssembly = info.inputAssembly;

  // Rasterization.
  const RasterizationState& rs = info.rasterization;
  if (rs.polygonMode > VK_POLYGON_MODE_POINT || (rs.cullMode & ~VkCullModeFlags{VK_CULL_MODE_FRONT_AND_BACK}) != 0 ||
      (rs.frontFace != VK_FRONT_FACE_COUNTER_CLOCKWISE && rs.frontFace != VK_FRONT_FACE_CLOCKWISE) ||
      !(rs.lineWidth >= lim.lineWidthRange[0] && rs.lineWidth <= lim.lineWidthRange[1]) ||
      !std::isfinite(rs.depthBiasConstantFactor) || !std::isfinite(rs.depthBiasSlopeFactor) || std::isinf(rs.depthBiasClamp)) {
    return core_->fail(ValidationId::PipelineRasterizationInvalid, fn,
                       "polygonMode " + std::to_string(rs.polygonMode) + ", cullMode " + std::to_string(rs.cullMode) +
                           ", lineWidth " + std::to_string(rs.lineWidth));
  }
  st.rasterization = rs;

  // Depth/stencil.
  const DepthStencilState& ds = info.depthStencil;
  if ((ds.depthTestEnable && !validCompare(ds.depthCompareOp)) ||
      (ds.stencilTestEnable && (!validStencil(ds.front) || !validStencil(ds.back)))) {
    return core_->fail(ValidationId::PipelineDepthStencilInvalid, fn, "");
  }
  st.depthStencil = ds;
  if (mutation::on(mutation::Mutant::DepthCompareSwapped)) {
    VkCompareOp& op = st.depthStencil.depthCompareOp;
    op = op == VK_COMPARE_OP_LESS ? VK_COMPARE_OP_LESS_OR_EQUAL : op == VK_COMPARE_OP_LESS_OR_EQUAL ? VK_COMPARE_OP_LESS : op;
  }
  if (!ds.depthTestEnable) {  // normalize what the disabled tests never read
    st.depthStencil.depthWriteEnable = false;
    st.depthStencil.depthCompareOp = VK_COMPARE_OP_ALWAYS;
  }
  if (!ds.stencilTestEnable) st.depthStencil.front = st.depthStencil.back = {};

  // Rendering formats.
  const PipelineRenderingInfo& ri = info.rendering;
  if (ri.colorAttachmentFormats.size() > kMaxColorAttachments) {
    return core_->fail(ValidationId::PipelineRenderingFormatInvalid, fn, "more than 8 colour attachments");
  }
  for (VkFormat f : ri.colorAttachmentFormats) {
    const FormatInfo& fi = formatInfo(f);
    if (f != VK_FORMAT_UNDEFINED && !(fi.klass == FormatClass::Color && fi.renderable)) {
      return core_->fail(ValidationId::PipelineRenderingFormatInvalid, fn, "colour format " + detail::describeFormat(f));
    }
  }
  if ((ri.depthAttachmentFormat != VK_FORMAT_UNDEFINED && !formatInfo(ri.depthAttachmentFormat).hasDepth) ||
      (ri.stencilAttachmentFormat != VK_FORMAT_UNDEFINED && !formatInfo(ri.stencilAttachmentFormat).hasStencil) ||
      (ri.depthAttachmentFormat != VK_FORMAT_UNDEFINED && ri.stencilAttachmentFormat != VK_FORMAT_UNDEFINED &&
       ri.depthAttachmentFormat != ri.stencilAttachmentFormat)) {
    return core_->fail(ValidationId::PipelineRenderingFormatInvalid, fn,
                       "depth " + detail::describeFormat(ri.depthAttachmentFormat) + ", stencil " +
                           detail::describeFormat(ri.stencilAttachmentFormat));
  }
  obj->rendering = ri;

  // Colour blend: one state per colour attachment (or defaults for all).
  const size_t colorCount = ri.colorAttachmentFormats.size();
  if (!info.colorBlendAttachments.empty() && info.colorBlendAttachments.size() != colorCount) {
    return core_->fail(ValidationId::PipelineBlendInvalid, fn,
                       std::to_string(info.colorBlendAttachments.size()) + " blend states for " +
                           std::to_string(colorCount) + " colour attachments");
  }
  st.colorBlend.attachmentCount = static_cast<uint32_t>(colorCount);
  st.colorBlend.blendConstants = info.blendConstants;
  for (size_t i = 0; i < colorCount; ++i) {
    VkPipelineColorBlendAttachmentState a{};
    a.colorWriteMask = 0xf;
    if (!info.colorBlendAttachments.empty()) a = info.colorBlendAttachments[i];
    if (a.blendEnable && (!coreFactor(a.srcColorBlendFactor) || !coreFactor(a.dstColorBlendFactor) ||
                          !coreFactor(a.srcAlphaBlendFactor) || !coreFactor(a.dstAlphaBlendFactor) ||
                          !coreOp(a.colorBlendOp) || !coreOp(a.alphaBlendOp))) {
      return core_->fail(ValidationId::PipelineBlendInvalid, fn, "attachment " + std::to_string(i));
    }
    if (!a.blendEnable) {
      a.srcColorBlendFactor = a.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
      a.dstColorBlendFactor = a.dstAlphaBlendFactor = VK_BLEND_FACTOR_ZERO;
      a.colorBlendOp = a.alphaBlendOp = VK_BLEND_OP_ADD;
    }
    if (mutation::on(mutation::Mutant::BlendFactorSwapped)) {
      VkBlendFactor& f = a.dstColorBlendFactor;
      f = f == VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA   ? VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA
          : f == VK_BLEND_FACTOR_ONE_MINUS_DST_ALPHA ? VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA
                                                     : f;
    }
    a.colorWriteMask &= 0xf;
    st.colorBlend.attachments[i] = a;
  }

  // Dynamic state and the static values of what is not dynamic.
  for (VkDynamicState d : info.dynamicStates) {
    const uint32_t bit = dynamicBit(d);
    if (bit == 0) return core_->fail(ValidationId::PipelineDynamicStateInvalid, fn, "dynamic state " + std::to_string(d));
    st.dynamicMask |= bit;
  }
  DynamicValues& sv = st.staticValues;
  sv.viewport = info.viewport;
  sv.scissor = info.scissor;
  sv.depthBiasConstantFactor = rs.depthBiasConstantFactor;
  sv.depthBiasClamp = rs.depthBiasClamp;
  sv.depthBiasSlopeFactor = rs.depthBiasSlopeFactor;
  sv.lineWidth = rs.lineWidth;
  sv.blendConstants = info.blendConstants;
  sv.stencilReference[0] = ds.front.reference;
  sv.stencilReference[1] = ds.back.reference;
  sv.stencilCompareMask[0] = ds.front.compareMask;
  sv.stencilCompareMask[1] = ds.back.compareMask;
  sv.stencilWriteMask[0] = ds.front.writeMask;
  sv.stencilWriteMask[1] = ds.back.writeMask;
  if (!(st.dynamicMask & kDynamicViewport) &&
      !(info.viewport.width > 0.0f && info.viewport.height != 0.0f && std::isfinite(info.viewport.x))) {
    return core_->fail(ValidationId::ViewportInvalid, fn, "the static viewport is empty");
  }

  std::lock_guard lock(core_->mutex);
  const auto* layout = core_->pipelineLayouts.get(info.layout);
  if (layout == nullptr) return core_->fail(ValidationId::InvalidHandle, fn, "layout");
  obj->layout = info.layout;
  obj->layoutInfo = *layout;
  obj->program = std::move(program);
  *pipeline = core_->pipelines.add(std::move(obj));
  return Result::Success;
}

Result Device::destroyPipeline(Pipeline pipeline) {
  std::lock_guard lock(core_->mutex);
  const detail::PipelineObject* p = core_->pipelines.get(pipeline);
  if (p == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyPipeline", "pipeline");
  if (p->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, "destroyPipeline", "pipeline");
  core_->pipelines.remove(pipeline);
  return Result::Success;
}

}  // namespace softvk
