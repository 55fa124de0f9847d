// Renders one triangle through the installed softvk and checks a pixel;
// then, given an output prefix, the demo scene (scene_render.cpp).
#include <cstdio>
#include <string>
#include <vector>

#include <softvk/readback.hpp>
#include <softvk/shaders/basic.hpp>
#include <softvk/softvk.hpp>
#include <softvk/testing.hpp>

int renderDemo(const std::string& prefix);

int main(int argc, char** argv) {
  using namespace softvk;
  auto device = Device::create({});
  struct V {
    float x, y, z, w, r, g, b, a;
  };
  const std::vector<V> vertices = {{-1, -1, 0.5f, 1, 0, 1, 0, 1}, {-1, 3, 0.5f, 1, 0, 1, 0, 1}, {3, -1, 0.5f, 1, 0, 1, 0, 1}};
  Buffer vb;
  Image image;
  ImageView view;
  PipelineLayout layout;
  Pipeline pipeline;
  CommandPool pool;
  CommandBuffer cb;
  bool ok = createBufferWithData(*device, std::as_bytes(std::span(vertices)), VK_BUFFER_USAGE_VERTEX_BUFFER_BIT, &vb) == Result::Success &&
            device->createImage({VK_FORMAT_R8G8B8A8_UNORM, {8, 8}, 1, 1,
                                 VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT}, &image) == Result::Success &&
            device->createImageView({image}, &view) == Result::Success &&
            device->createPipelineLayout({}, &layout) == Result::Success;
  GraphicsPipelineCreateInfo info;
  info.vertexBindings = {{0, sizeof(V), VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{0, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 0}, {1, 0, VK_FORMAT_R32G32B32A32_SFLOAT, 16}};
  info.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  info.layout = layout;
  ok = ok && device->createGraphicsPipeline(info, shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, &pipeline) == Result::Success &&
       device->createCommandPool({}, &pool) == Result::Success && device->allocateCommandBuffers({pool, 1}, &cb) == Result::Success &&
       cb.begin() == Result::Success;
  if (!ok) {
    std::fprintf(stderr, "consumer: %s\n", device->lastError().message.c_str());
    return 1;
  }
  ImageMemoryBarrier b{image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 1, 0, 1}};
  cb.pipelineBarrier({&b, 1});
  RenderingInfo ri;
  ri.renderArea = {{0, 0}, {8, 8}};
  RenderingAttachmentInfo a;
  a.imageView = view;
  a.loadOp = VK_ATTACHMENT_LOAD_OP_CLEAR;
  ri.colorAttachments = {a};
  cb.beginRendering(ri);
  cb.setViewport({0, 0, 8, 8, 0, 1});
  cb.setScissor({{0, 0}, {8, 8}});
  cb.bindPipeline(pipeline);
  const VkDeviceSize off = 0;
  cb.bindVertexBuffers(0, {&vb, 1}, {&off, 1});
  cb.draw(3);
  cb.endRendering();
  std::vector<std::byte> texels;
  if (cb.end() != Result::Success || device->getQueue().submit(cb) != Result::Success || device->waitIdle() != Result::Success ||
      readImage(*device, image, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, texels) !=
          Result::Success) {
    std::fprintf(stderr, "consumer: %s\n", device->lastError().message.c_str());
    return 1;
  }
  const int green = std::to_integer<int>(texels[(3 * 8 + 3) * 4 + 1]);
  std::printf("consumer: pixel (3,3) green = %d\n", green);
  if (green != 255) return 1;
  // The shader testing kit from the installed headers: the same pair
  // without a device gives the same green.
  const std::vector<VertexInput<float>> tri = {testing::vertex({{-1, -1, 0.5f, 1}, {0, 1, 0, 1}}),
                                               testing::vertex({{-1, 3, 0.5f, 1}, {0, 1, 0, 1}}),
                                               testing::vertex({{3, -1, 0.5f, 1}, {0, 1, 0, 1}})};
  const testing::Image kit = testing::shadeTriangles(shaders::ClipSpaceColorVS<>{}, shaders::ColorFS{}, tri, 8, 8);
  std::printf("consumer: testing kit pixel (3,3) green = %g, %zu covered\n", kit.at(3, 3).y, kit.coveredCount());
  if (kit.at(3, 3).y != 1.0f || kit.coveredCount() != 64) return 1;
  return argc > 1 ? renderDemo(argv[1]) : 0;
}
