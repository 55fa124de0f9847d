// Graphics pipelines: create-info validation and normalization.
#include "softvk/pipeline/mutation.hpp"
#include <cmath>
#include <optional>
#include <string>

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

// What is wrong with a create info: the validation id and the details.
struct Invalid {
  ValidationId id;
  std::string details;
};
using Check = std::optional<Invalid>;

Check vertexInputState(const GraphicsPipelineCreateInfo& info, const DeviceLimits& lim, VertexInputState& out) {
  if (info.vertexBindings.size() > kMaxVertexBindings || info.vertexAttributes.size() > kMaxVertexAttributes) {
    return Invalid{ValidationId::PipelineVertexInputInvalid, "too many bindings or attributes"};
  }
  uint32_t bindingMask = 0, locationMask = 0;
  for (const auto& b : info.vertexBindings) {
    if (b.binding >= kMaxVertexBindings || (bindingMask & (1u << b.binding)) || b.stride > lim.maxVertexInputBindingStride ||
        (b.inputRate != VK_VERTEX_INPUT_RATE_VERTEX && b.inputRate != VK_VERTEX_INPUT_RATE_INSTANCE)) {
      return Invalid{ValidationId::PipelineVertexInputInvalid,
                     "binding " + std::to_string(b.binding) + " (stride " + std::to_string(b.stride) + ")"};
    }
    bindingMask |= 1u << b.binding;
    out.bindings[out.bindingCount++] = b;
  }
  for (const auto& a : info.vertexAttributes) {
    if (a.location >= kMaxVertexAttributes || (locationMask & (1u << a.location)) || a.binding >= kMaxVertexBindings ||
        !(bindingMask & (1u << a.binding)) || vertexFormatSize(a.format) == 0) {
      return Invalid{ValidationId::PipelineVertexInputInvalid, "attribute location " + std::to_string(a.location) + ", binding " +
                                                                   std::to_string(a.binding) + ", format " +
                                                                   detail::describeFormat(a.format)};
    }
    locationMask |= 1u << a.location;
    out.attributes[out.attributeCount++] = a;
  }
  return std::nullopt;
}

Check inputAssemblyState(const InputAssemblyState& ia, InputAssemblyState& out) {
  const VkPrimitiveTopology topo = ia.topology;
  if (topo > VK_PRIMITIVE_TOPOLOGY_TRIANGLE_FAN) {
    return Invalid{ValidationId::PipelineTopologyUnsupported, "topology " + detail::describe(topo)};
  }
  const bool list = topo == VK_PRIMITIVE_TOPOLOGY_POINT_LIST || topo == VK_PRIMITIVE_TOPOLOGY_LINE_LIST ||
                    topo == VK_PRIMITIVE_TOPOLOGY_TRIANGLE_LIST;
  if (list && ia.primitiveRestartEnable) return Invalid{ValidationId::PipelinePrimitiveRestartList, "topology " + detail::describe(topo)};
  out = ia;
  return std::nullopt;
}

Check rasterizationState(const RasterizationState& rs, const DeviceLimits& lim, RasterizationState& out) {
  if (rs.polygonMode > VK_POLYGON_MODE_POINT || (rs.cullMode & ~VkCullModeFlags{VK_CULL_MODE_FRONT_AND_BACK}) != 0 ||
      (rs.frontFace != VK_FRONT_FACE_COUNTER_CLOCKWISE && rs.frontFace != VK_FRONT_FACE_CLOCKWISE) ||
      !(rs.lineWidth >= lim.lineWidthRange[0] && rs.lineWidth <= lim.lineWidthRange[1]) ||
      !std::isfinite(rs.depthBiasConstantFactor) || !std::isfinite(rs.depthBiasSlopeFactor) || std::isinf(rs.depthBiasClamp)) {
    return Invalid{ValidationId::PipelineRasterizationInvalid, "polygonMode " + detail::describe(rs.polygonMode) + ", cullMode " +
                                                                   detail::describeCullMode(rs.cullMode) + ", lineWidth " +
                                                                   std::to_string(rs.lineWidth)};
  }
  out = rs;
  return std::nullopt;
}

Check depthStencilState(const DepthStencilState& ds, DepthStencilState& out) {
  if ((ds.depthTestEnable && !validCompare(ds.depthCompareOp)) ||
      (ds.stencilTestEnable && (!validStencil(ds.front) || !validStencil(ds.back)))) {
    return Invalid{ValidationId::PipelineDepthStencilInvalid, ""};
  }
  out = ds;
  if (mutation::on(mutation::Mutant::DepthCompareSwapped)) {
    VkCompareOp& op = out.depthCompareOp;
    op = op == VK_COMPARE_OP_LESS ? VK_COMPARE_OP_LESS_OR_EQUAL : op == VK_COMPARE_OP_LESS_OR_EQUAL ? VK_COMPARE_OP_LESS : op;
  }
  if (!ds.depthTestEnable) {  // normalize what the disabled tests never read
    out.depthWriteEnable = false;
    out.depthCompareOp = VK_COMPARE_OP_ALWAYS;
  }
  if (!ds.stencilTestEnable) out.front = out.back = {};
  return std::nullopt;
}

Check renderingFormats(const PipelineRenderingInfo& ri) {
  if (ri.colorAttachmentFormats.size() > kMaxColorAttachments) {
    return Invalid{ValidationId::PipelineRenderingFormatInvalid, "more than 8 colour attachments"};
  }
  for (VkFormat f : ri.colorAttachmentFormats) {
    const FormatInfo& fi = formatInfo(f);
    if (f != VK_FORMAT_UNDEFINED && !(fi.klass == FormatClass::Color && fi.renderable)) {
      return Invalid{ValidationId::PipelineRenderingFormatInvalid, "colour format " + detail::describeFormat(f)};
    }
  }
  if ((ri.depthAttachmentFormat != VK_FORMAT_UNDEFINED && !formatInfo(ri.depthAttachmentFormat).hasDepth) ||
      (ri.stencilAttachmentFormat != VK_FORMAT_UNDEFINED && !formatInfo(ri.stencilAttachmentFormat).hasStencil) ||
      (ri.depthAttachmentFormat != VK_FORMAT_UNDEFINED && ri.stencilAttachmentFormat != VK_FORMAT_UNDEFINED &&
       ri.depthAttachmentFormat != ri.stencilAttachmentFormat)) {
    return Invalid{ValidationId::PipelineRenderingFormatInvalid, "depth " + detail::describeFormat(ri.depthAttachmentFormat) +
                                                                     ", stencil " +
                                                                     detail::describeFormat(ri.stencilAttachmentFormat)};
  }
  return std::nullopt;
}

// One blend state per colour attachment (or defaults for all).
Check colorBlendState(const GraphicsPipelineCreateInfo& info, ColorBlendState& out) {
  const size_t colorCount = info.rendering.colorAttachmentFormats.size();
  if (!info.colorBlendAttachments.empty() && info.colorBlendAttachments.size() != colorCount) {
    return Invalid{ValidationId::PipelineBlendInvalid, std::to_string(info.colorBlendAttachments.size()) + " blend states for " +
                                                           std::to_string(colorCount) + " colour attachments"};
  }
  out.attachmentCount = static_cast<uint32_t>(colorCount);
  out.blendConstants = info.blendConstants;
  for (size_t i = 0; i < colorCount; ++i) {
    VkPipelineColorBlendAttachmentState a{};
    a.colorWriteMask = 0xf;
    if (!info.colorBlendAttachments.empty()) a = info.colorBlendAttachments[i];
    if (a.blendEnable && (!coreFactor(a.srcColorBlendFactor) || !coreFactor(a.dstColorBlendFactor) ||
                          !coreFactor(a.srcAlphaBlendFactor) || !coreFactor(a.dstAlphaBlendFactor) ||
                          !coreOp(a.colorBlendOp) || !coreOp(a.alphaBlendOp))) {
      return Invalid{ValidationId::PipelineBlendInvalid, "attachment " + std::to_string(i)};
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
    out.attachments[i] = a;
  }
  return std::nullopt;
}

// The dynamic-state mask, and the static values of what is not dynamic.
Check dynamicState(const GraphicsPipelineCreateInfo& info, GraphicsState& st) {
  for (VkDynamicState d : info.dynamicStates) {
    const uint32_t bit = dynamicBit(d);
    if (bit == 0) return Invalid{ValidationId::PipelineDynamicStateInvalid, "dynamic state " + detail::describe(d)};
    st.dynamicMask |= bit;
  }
  const RasterizationState& rs = info.rasterization;
  const DepthStencilState& ds = info.depthStencil;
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
    return Invalid{ValidationId::ViewportInvalid, "the static viewport is empty"};
  }
  return std::nullopt;
}

// The pipeline's state from the create info, validated and normalized.
Check graphicsState(const GraphicsPipelineCreateInfo& info, const DeviceLimits& lim, GraphicsState& st) {
  Check bad;
  if ((bad = vertexInputState(info, lim, st.vertexInput)) || (bad = inputAssemblyState(info.inputAssembly, st.inputAssembly)) ||
      (bad = rasterizationState(info.rasterization, lim, st.rasterization)) ||
      (bad = depthStencilState(info.depthStencil, st.depthStencil)) || (bad = renderingFormats(info.rendering)) ||
      (bad = colorBlendState(info, st.colorBlend)) || (bad = dynamicState(info, st))) {
    return bad;
  }
  return std::nullopt;
}

}  // namespace

Result Device::createGraphicsPipeline(const GraphicsPipelineCreateInfo& info, ShaderProgram program, Pipeline* pipeline) {
  constexpr std::string_view fn = "createGraphicsPipeline";
  if (pipeline == nullptr) return core_->fail(ValidationId::NullPointer, fn, "pipeline");
  if (program.vertex == nullptr || program.fragment == nullptr) {
    return core_->fail(ValidationId::NullPointer, fn, "the shader program has no entry points");
  }
  auto obj = std::make_unique<detail::PipelineObject>();
  if (const Check bad = graphicsState(info, limits(), obj->state)) return core_->fail(bad->id, fn, bad->details);
  obj->rendering = info.rendering;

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
  if (!pipeline) return Result::Success;  // destroying a null handle does nothing, as in Vulkan
  std::lock_guard lock(core_->mutex);
  const detail::PipelineObject* p = core_->pipelines.get(pipeline);
  if (p == nullptr) return core_->fail(ValidationId::InvalidHandle, "destroyPipeline", "pipeline");
  if (p->pendingUses != 0) return core_->fail(ValidationId::ObjectInUse, "destroyPipeline", "pipeline");
  core_->pipelines.remove(pipeline);
  return Result::Success;
}

}  // namespace softvk
