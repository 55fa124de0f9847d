// Two interpenetrating coloured triangles with a depth buffer, written to a
// PNG. The smallest complete softvk program: device, buffers, images,
// pipeline, command buffer, submit, readback.
//
//   triangle [out.png]
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "softvk/readback.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/shaders/basic.hpp"
#include "softvk/softvk.hpp"

namespace {

struct Vertex {
  float x, y, z, w;
  float r, g, b, a;
};

int fail(softvk::Device& device, const char* what) {
  std::fprintf(stderr, "triangle: %s failed: %s\n", what, device.lastError().message.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace softvk;
  const std::string out = argc > 1 ? argv[1] : "triangle.png";
  constexpr uint32_t kW = 512, kH = 512;
  DeviceCreateInfo deviceInfo;
  deviceInfo.workerCount = 2;
  auto device = Device::create(deviceInfo);
  if (!device) return 1;

  // Two triangles that cross in depth: red leans back to the right, blue to the left.
  const std::vector<Vertex> vertices = {
      {-0.8f, 0.7f, 0.2f, 1, 1, 0.2f, 0.1f, 1}, {0.9f, 0.5f, 0.8f, 1, 1, 0.6f, 0.1f, 1}, {0.0f, -0.8f, 0.5f, 1, 0.9f, 0.1f, 0.1f, 1},
      {0.8f, 0.7f, 0.2f, 1, 0.1f, 0.3f, 1, 1},  {-0.9f, 0.4f, 0.8f, 1, 0.1f, 0.8f, 1, 1}, {0.1f, -0.7f, 0.5f, 1, 0.2f, 0.2f, 0.9f, 1},
  };
  Buffer vb;
  if (createBufferWithData(*device, std::as_bytes(std::span(vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &vb) != Result::Success) {
    return fail(*device, "createBufferWithData");
  }

  Image color, depth;
  ImageView colorView, depthView;
  if (device->createImage({VK_FORMAT_R8G8B8A8_UNORM, {kW, kH}, 1, 1,
                           VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &color) != Result::Success ||
      device->createImage({VK_FORMAT_D32_SFLOAT, {kW, kH}, 1, 1, VK_IMAGE_USAGE_DEPTH_STENCIL_ATTACHMENT_BIT}, &depth) != Result::Success ||
      device->createImageView({color}, &colorView) != Result::Success ||
      device->createImageView({depth}, &depthView) != Result::Success) {
    return fail(*device, "image creation");
  }

  PipelineLayout layout;
  if (device->createPipelineLayout({}, &layout) != Result::Success) return fail(*device, "createPipelineLayout");
  GraphicsPipelineCreateInfo pi;
  pi.vertexBindings = {{0, sizeof(Vertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  pi.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
  pi.depthStencil.depthTestEnable = true;
  pi.depthStencil.depthWriteEnable = true;
  pi.depthStencil.depthCompareOp = VK_COMPARE_OP_LESS;
  pi.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  pi.rendering.depthAttachmentFormat = VK_FORMAT_D32_SFLOAT;
  pi.layout = layout;
  Pipeline pipeline;
  if (device->createGraphicsPipeline(pi, shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, &pipeline) != Result::Success) {
    return fail(*device, "createGraphicsPipeline");
  }

  CommandPool pool;
  CommandBuffer cb;
  if (device->createCommandPool({}, &pool) != Result::Success || device->allocateCommandBuffers({pool, 1}, &cb) != Result::Success) {
    return fail(*device, "command buffer allocation");
  }
  cb.begin();
  const ImageMemoryBarrier toAttachment[] = {
      {color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}},
      {depth, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_DEPTH_BIT, 0, 1, 0, 1}}};
  cb.pipelineBarrier(toAttachment);
  RenderingInfo ri;
  ri.renderArea = {{0, 0}, {kW, kH}};
  RenderingAttachmentInfo ca;
  ca.imageView = colorView;
  ca.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  ca.clearValue.color = {{0.08f, 0.08f, 0.1f, 1.0f}};
  ri.colorAttachments = {ca};
  ri.depthAttachment.imageView = depthView;
  ri.depthAttachment.imageLayout = VK_IMAGE_LAYOUT_DEPTH_STENCIL_ATTACHMENT_OPTIMAL;
  ri.depthAttachment.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  ri.depthAttachment.clearValue.depthStencil = {1.0f, 0};
  cb.beginRendering(ri);
  cb.setViewport({0, 0, float(kW), float(kH), 0, 1});
  cb.setScissor({{0, 0}, {kW, kH}});
  cb.bindPipeline(pipeline);
  const VkDeviceSize offset = 0;
  cb.bindVertexBuffers(0, {&vb, 1}, {&offset, 1});
  cb.draw(6);
  cb.endRendering();
  // end() reports the first recording error, if any call above failed.
  if (cb.end() != Result::Success) return fail(*device, "recording");
  Fence fence;
  if (device->createFence({}, &fence) != Result::Success || device->getQueue().submit(cb, fence) != Result::Success ||
      device->waitForFences(fence) != Result::Success) {
    return fail(*device, "submit");
  }

  std::vector<std::byte> texels;
  if (readImage(*device, color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, texels) != Result::Success) {
    return fail(*device, "readImage");
  }
  std::string error;
  if (!scene::writePng(out, kW, kH, scene::toRgba8(VK_FORMAT_R8G8B8A8_UNORM, texels, kW, kH), &error)) {
    std::fprintf(stderr, "triangle: %s\n", error.c_str());
    return 1;
  }
  std::printf("triangle: wrote %s (%ux%u)\n", out.c_str(), kW, kH);
  device->destroyFence(fence);
  device->destroyCommandPool(pool);
  device->destroyPipeline(pipeline);
  device->destroyPipelineLayout(layout);
  device->destroyImageView(colorView);
  device->destroyImageView(depthView);
  device->destroyImage(color);
  device->destroyImage(depth);
  device->destroyBuffer(vb);
  return 0;
}
