// Results and validation errors.
//
// Every entry point returns a Result. API misuse returns
// Result::ErrorValidation and records a ValidationError: the rule broken
// (a ValidationId, named after the Vulkan valid-usage rule it models) and a
// message naming the object and values involved. The object the call was
// about is left as it was (or inert); nothing is corrupted.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>

namespace softvk {

enum class Result : int32_t {
  Success = 0,
  NotReady = 1,
  Timeout = 2,
  ErrorOutOfHostMemory = -1,
  ErrorOutOfDeviceMemory = -2,
  ErrorInitializationFailed = -3,
  ErrorDeviceLost = -4,
  ErrorFormatNotSupported = -11,
  ErrorValidation = -1000011001,  // VK_ERROR_VALIDATION_FAILED_EXT
};

std::string_view resultName(Result r);
inline bool succeeded(Result r) { return static_cast<int32_t>(r) >= 0; }

// The validation rules softvk checks: identifier, then the rule in words.
#define SOFTVK_VALIDATION_IDS(X)                                                                                   \
  X(InvalidHandle, "the handle does not name a live object (never created, or already destroyed)")              \
  X(NullPointer, "a required output pointer is null")                                                          \
  X(ObjectInUse, "the object is used by a command buffer that is pending execution")                          \
  X(DeviceLimitExceeded, "a value exceeds the device's advertised limit")                                      \
  X(OutOfDeviceMemory, "the allocation exceeds the device memory budget")                                      \
  X(BufferSizeZero, "VUID-VkBufferCreateInfo-size-00912: buffer size must be greater than 0")                  \
  X(BufferUsageMissing, "the buffer was not created with the usage this operation requires")                  \
  X(BufferRangeOutOfBounds, "offset and size must lie within the buffer")                                      \
  X(BufferNotMapped, "VUID-vkUnmapMemory-memory-00689: the buffer is not mapped")                                                               \
  X(ImageFormatUnsupported, "the format is not supported for this use")                                       \
  X(ImageExtentInvalid, "VUID-VkImageCreateInfo-extent-00944: image extent must be non-zero and within limits")\
  X(ImageMipLevelsInvalid, "VUID-VkImageCreateInfo-mipLevels-00958: mipLevels must be 1..floor(log2(max(w,h)))+1") \
  X(ImageArrayLayersInvalid, "VUID-VkImageCreateInfo-arrayLayers-00948: arrayLayers must be 1..maxImageArrayLayers") \
  X(ImageUsageInvalid, "the image usage is empty or not supported by its format")                            \
  X(ImageUsageMissing, "the image was not created with the usage this operation requires")                   \
  X(SubresourceRangeInvalid, "the subresource range lies outside the image")                                  \
  X(ImageViewFormatMismatch, "VUID-VkImageViewCreateInfo-image-01762: view format must equal the image format")\
  X(ImageViewAspectInvalid, "the aspect mask does not match the image format")                                \
  X(ImageLayoutMismatch, "the image subresource is not in the layout the operation requires or states")       \
  X(ImageLayoutInvalid, "the layout is not valid for this operation")                                          \
  X(SamplerInvalid, "sampler parameters are out of range (LOD clamps, bias, enums)")                           \
  X(DescriptorLayoutInvalid, "VUID-VkDescriptorSetLayoutCreateInfo-binding-00279: descriptor set layout bindings must be unique, below the binding limit, and of a supported type") \
  X(DescriptorBindingOutOfRange, "VUID-VkWriteDescriptorSet-dstBinding-00315: the binding does not exist in the descriptor set's layout")                 \
  X(DescriptorTypeMismatch, "VUID-VkWriteDescriptorSet-descriptorType-00319: the descriptor type does not match the layout's binding")                        \
  X(DescriptorOffsetAlignment, "VUID-VkDescriptorBufferInfo-offset: offset must be a multiple of minUniformBufferOffsetAlignment") \
  X(DescriptorNotWritten, "VUID-vkCmdDraw-None-08114: a descriptor the pipeline layout declares was never written")                      \
  X(PipelineLayoutInvalid, "VUID-VkPipelineLayoutCreateInfo-setLayoutCount-00286: pipeline layout: too many sets, or push constant range over the limit")           \
  X(PipelineTopologyUnsupported, "the primitive topology is not supported")                                    \
  X(PipelinePrimitiveRestartList, "VUID-VkPipelineInputAssemblyStateCreateInfo-topology-06252: primitive restart is not allowed for list topologies") \
  X(PipelineVertexInputInvalid, "vertex input: bindings and locations must be unique, formats supported, every attribute's binding described, strides within limits") \
  X(PipelineRasterizationInvalid, "rasterization state: polygon mode, cull mode, front face or line width is invalid") \
  X(PipelineDepthStencilInvalid, "depth/stencil state: compare or stencil op is invalid")                     \
  X(PipelineBlendInvalid, "colour blend state: one state per colour attachment, core factors and ops only (no dual-source)") \
  X(PipelineRenderingFormatInvalid, "pipeline rendering formats must be supported attachment formats")        \
  X(PipelineDynamicStateInvalid, "the dynamic state is not supported")                                        \
  X(CommandBufferNotRecording, "VUID-vkCmdDraw-commandBuffer-recording: the command buffer must be in the recording state") \
  X(CommandBufferNotInitial, "VUID-vkBeginCommandBuffer-commandBuffer-00049: begin requires the initial or executable state (or a reset)") \
  X(CommandBufferRecordingFailed, "a command recorded earlier was invalid; the command buffer must be reset")  \
  X(CommandBufferPending, "VUID-vkResetCommandBuffer-commandBuffer-00045: the command buffer is pending execution") \
  X(RenderingActive, "VUID-vkCmdBeginRendering-renderpass, VUID-vkEndCommandBuffer-commandBuffer-00060: rendering is already active (begin) or still active (end)") \
  X(RenderingNotActive, "VUID-vkCmdDraw-renderpass: the command must be recorded inside vkCmdBeginRendering/vkCmdEndRendering") \
  X(RenderingCommandInside, "VUID-vkCmdCopyBuffer-renderpass (and each transfer command's): transfer and barrier commands must be recorded outside rendering")               \
  X(RenderingAttachmentInvalid, "rendering attachments: views must be colour/depth as used, one mip level and layer, same size, render area inside") \
  X(NoPipelineBound, "VUID-vkCmdDraw-None-08606: a graphics pipeline must be bound")                           \
  X(PipelineFormatMismatch, "VUID-vkCmdDraw-colorAttachmentCount-06179: the pipeline's rendering formats must match the current attachments") \
  X(DynamicStateNotSet, "VUID-vkCmdDraw-None-07831: dynamic state the pipeline uses must be set before the draw") \
  X(ViewportInvalid, "VUID-VkViewport-width-01770: viewport size must be positive, within limits and bounds; depth range in [0,1]") \
  X(ScissorInvalid, "VUID-vkCmdSetScissor-x-00595: scissor offset must be non-negative and offset+extent must not overflow") \
  X(VertexBufferNotBound, "VUID-vkCmdDraw-None-04007: every vertex binding the pipeline uses must be bound")   \
  X(IndexBufferNotBound, "VUID-vkCmdDrawIndexed-None-07312: an index buffer must be bound")                     \
  X(IndexTypeInvalid, "the index type must be UINT16 or UINT32")                                                \
  X(DescriptorSetNotBound, "VUID-vkCmdDraw-None-02697: every set of the pipeline layout must be bound with a compatible layout") \
  X(DescriptorSetIndexOutOfRange, "VUID-vkCmdBindDescriptorSets-firstSet-00360: firstSet + count exceeds the layout's set count") \
  X(PushConstantRangeInvalid, "VUID-vkCmdPushConstants-offset-01795: offset and size must be multiples of 4 within the layout's range") \
  X(DrawCountTooLarge, "the draw's vertex, index or instance count, or their product, exceeds the device's limit")              \
  X(CopyRegionInvalid, "VUID-vkCmdCopyBufferToImage-pRegions-06218: the copy region must lie inside both resources") \
  X(CopyAspectInvalid, "VUID-VkBufferImageCopy-aspectMask-00212: the copy must name exactly one aspect that the image has")                             \
  X(BarrierInvalid, "the barrier's image, subresource range or layouts are invalid")                           \
  X(SubmitNotExecutable, "VUID-vkQueueSubmit-pCommandBuffers-00070: submitted command buffers must be executable (ended, not invalid)") \
  X(SubmitAlreadyPending, "VUID-vkQueueSubmit-pCommandBuffers-00071: the command buffer is already pending (no simultaneous use)") \
  X(SubmitStaleReference, "a command buffer refers to an object destroyed since it was recorded")             \
  X(FenceNotUnsignaled, "VUID-vkQueueSubmit-fence-00063: the fence must be unsignaled and not pending")       \
  X(FenceNeverSignaled, "the fence is unsignaled and no pending submission will signal it: waiting would never return") \
  X(FenceResetPending, "VUID-vkResetFences-pFences-01123: a fence in use by a pending submission cannot be reset") \
  X(DeviceHasLiveObjects, "VUID-vkDestroyDevice-device-05137: objects were still alive when the device was destroyed (they were freed)")

enum class ValidationId : uint16_t {
  None = 0,
#define SOFTVK_ID(name, text) name,
  SOFTVK_VALIDATION_IDS(SOFTVK_ID)
#undef SOFTVK_ID
};

std::string_view validationIdName(ValidationId id);
std::string_view validationIdRule(ValidationId id);

struct ValidationError {
  ValidationId id = ValidationId::None;
  Result result = Result::Success;
  std::string message;  // "<entry point>: <rule> (<details>)"
};

}  // namespace softvk
