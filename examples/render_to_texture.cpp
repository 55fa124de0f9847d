// Two passes: render a triangle into an offscreen image, then sample that
// image as a texture on a quad seen in perspective. Shows image layouts and
// barriers, descriptor sets with a combined image sampler, and
// perspective-correct texturing.
//
//   render_to_texture [out.png]
#include <cstdio>
#include <string>
#include <vector>

#include "softvk/readback.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/shaders/basic.hpp"
#include "softvk/softvk.hpp"

namespace {

struct ColorVertex {
  float x, y, z, w;
  float r, g, b, a;
};
struct UvVertex {
  float x, y, z, w;
  float u, v;
};

bool ok(softvk::Device& device, softvk::Result r, const char* what) {
  if (r == softvk::Result::Success) return true;
  std::fprintf(stderr, "render_to_texture: %s failed: %s\n", what, device.lastError().message.c_str());
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace softvk;
  const std::string out = argc > 1 ? argv[1] : "render_to_texture.png";
  constexpr uint32_t kTex = 128, kW = 512, kH = 384;
  DeviceCreateInfo deviceInfo;
  deviceInfo.workerCount = 2;
  auto device = Device::create(deviceInfo);
  if (!device) return 1;
  Device& d = *device;

  // Resources: the offscreen texture, the final image, vertex buffers.
  Image texture, color;
  ImageView textureView, colorView;
  const std::vector<ColorVertex> tri = {{-1, -1, 0.5f, 1, 1, 0.2f, 0.2f, 1},
                                        {-1, 1, 0.5f, 1, 0.2f, 1, 0.2f, 1},
                                        {1, 0, 0.5f, 1, 0.2f, 0.3f, 1, 1}};
  // A floor-like quad: the far edge has w = 3, the near edge w = 1.
  const std::vector<UvVertex> quad = {{-0.9f, 0.9f, 0.2f, 1, 0, 2}, {0.9f, 0.9f, 0.2f, 1, 2, 2},
                                      {1.5f, -2.7f, 2.4f, 3, 2, 0}, {-1.5f, -2.7f, 2.4f, 3, 0, 0}};
  const std::vector<uint16_t> quadIndices = {0, 1, 2, 0, 2, 3};
  Buffer triBuffer, quadBuffer, indexBuffer;
  if (!ok(d, d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {kTex, kTex}, 1, 1,
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_SAMPLED_BIT}, &texture), "createImage") ||
      !ok(d, d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {kW, kH}, 1, 1,
                            VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &color), "createImage") ||
      !ok(d, d.createImageView({texture}, &textureView), "createImageView") ||
      !ok(d, d.createImageView({color}, &colorView), "createImageView") ||
      !ok(d, createBufferWithData(d, std::as_bytes(std::span(tri)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &triBuffer), "buffer") ||
      !ok(d, createBufferWithData(d, std::as_bytes(std::span(quad)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &quadBuffer), "buffer") ||
      !ok(d, createBufferWithData(d, std::as_bytes(std::span(quadIndices)), VK_BUFFER_USAGE_INDEX_BUFFER_BIT, &indexBuffer), "buffer")) {
    return 1;
  }

  // Descriptors: binding 0 of set 0 is the texture with a linear, repeating sampler.
  Sampler sampler;
  DescriptorSetLayout setLayout;
  DescriptorSet set;
  PipelineLayout emptyLayout, texturedLayout;
  SamplerCreateInfo si;
  si.magFilter = si.minFilter = VK_FILTER_LINEAR;
  if (!ok(d, d.createSampler(si, &sampler), "createSampler") ||
      !ok(d, d.createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER}}}, &setLayout), "setLayout") ||
      !ok(d, d.allocateDescriptorSets({{setLayout}}, &set), "allocateDescriptorSets") ||
      !ok(d, d.createPipelineLayout({}, &emptyLayout), "pipelineLayout") ||
      !ok(d, d.createPipelineLayout({{setLayout}}, &texturedLayout), "pipelineLayout")) {
    return 1;
  }
  WriteDescriptorSet write;
  write.dstSet = set;
  write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  write.imageInfo = {sampler, textureView, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  if (!ok(d, d.updateDescriptorSets({&write, 1}), "updateDescriptorSets")) return 1;

  // Pipelines.
  GraphicsPipelineCreateInfo colorInfo;
  colorInfo.vertexBindings = {{0, sizeof(ColorVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  colorInfo.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
  colorInfo.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  colorInfo.layout = emptyLayout;
  GraphicsPipelineCreateInfo texInfo = colorInfo;
  texInfo.vertexBindings = {{0, sizeof(UvVertex), VK_VERTEX_INPUT_RATE_VERTEX}};
  texInfo.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32_SFLOAT, 16}};
  texInfo.layout = texturedLayout;
  Pipeline colorPipeline, texPipeline;
  if (!ok(d, d.createGraphicsPipeline(colorInfo, shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, &colorPipeline), "pipeline") ||
      !ok(d, d.createGraphicsPipeline(texInfo, shaders::ClipSpaceUvVS{}, shaders::TextureFS{}, &texPipeline), "pipeline")) {
    return 1;
  }

  CommandPool pool;
  CommandBuffer cb;
  if (!ok(d, d.createCommandPool({}, &pool), "pool") || !ok(d, d.allocateCommandBuffers({pool, 1}, &cb), "commandBuffer")) return 1;
  cb.begin();
  const VkImageSubresourceRange colorRange{VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1};
  const VkDeviceSize zero = 0;
  auto pass = [&](ImageView view, uint32_t w, uint32_t h, VkClearColorValue clear) {
    RenderingInfo ri;
    ri.renderArea = {{0, 0}, {w, h}};
    RenderingAttachmentInfo a;
    a.imageView = view;
    a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
    a.clearValue.color = clear;
    ri.colorAttachments = {a};
    cb.beginRendering(ri);
    cb.setViewport({0, 0, float(w), float(h), 0, 1});
    cb.setScissor({{0, 0}, {w, h}});
  };
  // Pass 1: the triangle into the texture.
  ImageMemoryBarrier b0{texture, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, colorRange};
  cb.pipelineBarrier({&b0, 1});
  pass(textureView, kTex, kTex, {{0.95f, 0.95f, 0.85f, 1}});
  cb.bindPipeline(colorPipeline);
  cb.bindVertexBuffers(0, {&triBuffer, 1}, {&zero, 1});
  cb.draw(3);
  cb.endRendering();
  // Pass 2: sample it on the quad.
  const ImageMemoryBarrier b1[] = {
      {texture, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, colorRange},
      {color, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, colorRange}};
  cb.pipelineBarrier(b1);
  pass(colorView, kW, kH, {{0.1f, 0.1f, 0.12f, 1}});
  cb.bindPipeline(texPipeline);
  cb.bindDescriptorSets(texturedLayout, 0, {&set, 1});
  cb.bindVertexBuffers(0, {&quadBuffer, 1}, {&zero, 1});
  cb.bindIndexBuffer(indexBuffer, 0, VK_INDEX_TYPE_UINT16);
  cb.drawIndexed(6);
  cb.endRendering();
  if (!ok(d, cb.end(), "recording")) return 1;
  if (!ok(d, d.getQueue().submit(cb), "submit") || !ok(d, d.waitIdle(), "waitIdle")) return 1;

  std::vector<std::byte> texels;
  if (!ok(d, readImage(d, color, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, texels), "readImage")) {
    return 1;
  }
  std::string error;
  if (!scene::writePng(out, kW, kH, scene::toRgba8(VK_FORMAT_R8G8B8A8_UNORM, texels, kW, kH), &error)) {
    std::fprintf(stderr, "render_to_texture: %s\n", error.c_str());
    return 1;
  }
  std::printf("render_to_texture: wrote %s (%ux%u)\n", out.c_str(), kW, kH);
  return 0;
}
