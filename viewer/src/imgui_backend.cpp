#include "imgui_backend.hpp"

#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "softvk/readback.hpp"
#include "softvk/softvk.hpp"

namespace softvk::viewer {
namespace {

// ImGui's projection: display pixels to clip space (Vulkan's y points down, as ImGui's).
struct ImGuiPush {
  float scale[2], translate[2];
};

template <class T> struct ImGuiVaryings {
  Vec2<T> uv;
  Vec4<T> color;
};

struct ImGuiVS {
  template <class T> using Varyings = ImGuiVaryings<T>;
  static constexpr bool kQuadVertices = true;
  template <class T>
  VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>& in, const ShaderResources& r) const {
    const ImGuiPush p = pushConstants<ImGuiPush>(r);
    const Vec4<T> pos = in.attribute(0), uv = in.attribute(1);
    VertexOutput<T, Varyings<T>> out;
    out.position = {pos.x * T(p.scale[0]) + T(p.translate[0]), pos.y * T(p.scale[1]) + T(p.translate[1]), T(0.0f), T(1.0f)};
    out.varyings.uv = {uv.x, uv.y};
    out.varyings.color = in.attribute(2);
    return out;
  }
};

struct ImGuiFS {
  template <class T>
  Vec4<T> operator()(const ImGuiVaryings<T>& v, FragmentContext<T>& ctx) const {
    const Vec4<T> t = ctx.texture(0, 0, v.uv);
    return {v.color.x * t.x, v.color.y * t.y, v.color.z * t.z, v.color.w * t.w};
  }
};

class Failed : public std::runtime_error {
  using std::runtime_error::runtime_error;
};

void check(Device& d, Result r, const char* what) {
  if (r != Result::Success) throw Failed(std::string(what) + ": " + d.lastError().message);
}

}  // namespace

// A texture ImGui can draw: the font (slot 0) or an image (ImGui::Image).
struct Texture {
  Image image;
  ImageView view;
  DescriptorSet set;
};
constexpr uint32_t kTextureSlots = 8;

struct ImGuiRenderer::Impl {
  std::unique_ptr<Device> device;
  Sampler sampler;
  DescriptorSetLayout setLayout;
  Texture textures[kTextureSlots];
  PipelineLayout layout;
  Pipeline pipeline;
  CommandPool pool;
  CommandBuffer cb;
  Fence fence;
  Buffer vertices, indices;
  VkDeviceSize vertexBytes = 0, indexBytes = 0;
  Image target;
  ImageView targetView;
  uint32_t width = 0, height = 0;

  void createFont();
  void setTexture(uint32_t slot, const std::byte* rgba, uint32_t w, uint32_t h);
  void createPipeline();
  void ensureTarget(uint32_t w, uint32_t h);
  void upload(const ImDrawData& data);
  void record(const ImDrawData& data, int32_t originX, int32_t originY);
};

void ImGuiRenderer::Impl::setTexture(uint32_t slot, const std::byte* rgba, uint32_t w, uint32_t h) {
  Device& d = *device;
  Texture& t = textures[slot];
  d.freeDescriptorSets(t.set);
  d.destroyImageView(t.view);
  d.destroyImage(t.image);
  check(d, d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {w, h}, 1, 1, VK_IMAGE_USAGE_SAMPLED_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT}, &t.image),
        "texture image");
  check(d, writeImage(d, t.image, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0},
                      {rgba, size_t(w) * h * 4}), "texture upload");
  check(d, d.createImageView({t.image}, &t.view), "texture view");
  check(d, d.allocateDescriptorSets({{setLayout}}, &t.set), "texture set");
  WriteDescriptorSet write;
  write.dstSet = t.set;
  write.descriptorType = VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER;
  write.imageInfo = {sampler, t.view, VK_IMAGE_LAYOUT_SHADER_READ_ONLY_OPTIMAL};
  check(d, d.updateDescriptorSets({&write, 1}), "texture descriptor");
}

void ImGuiRenderer::Impl::createFont() {
  Device& d = *device;
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  ImGui::GetIO().Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  SamplerCreateInfo s;
  s.magFilter = s.minFilter = VK_FILTER_LINEAR;
  s.addressModeU = s.addressModeV = VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE;
  check(d, d.createSampler(s, &sampler), "sampler");
  check(d, d.createDescriptorSetLayout({{{0, VK_DESCRIPTOR_TYPE_COMBINED_IMAGE_SAMPLER}}}, &setLayout), "set layout");
  setTexture(0, reinterpret_cast<const std::byte*>(pixels), uint32_t(w), uint32_t(h));
  ImGui::GetIO().Fonts->SetTexID(reinterpret_cast<ImTextureID>(uintptr_t{1}));  // slot + 1: never null
}

void ImGuiRenderer::Impl::createPipeline() {
  Device& d = *device;
  check(d, d.createPipelineLayout({{setLayout}, sizeof(ImGuiPush)}, &layout), "pipeline layout");
  GraphicsPipelineCreateInfo info;
  info.vertexBindings = {{0, sizeof(ImDrawVert), VK_VERTEX_INPUT_RATE_VERTEX}};
  info.vertexAttributes = {{0, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(ImDrawVert, pos)},
                           {1, 0, VK_FORMAT_R32G32_SFLOAT, offsetof(ImDrawVert, uv)},
                           {2, 0, VK_FORMAT_R8G8B8A8_UNORM, offsetof(ImDrawVert, col)}};
  VkPipelineColorBlendAttachmentState blend{};
  blend.blendEnable = VK_TRUE;
  blend.srcColorBlendFactor = VK_BLEND_FACTOR_SRC_ALPHA;
  blend.dstColorBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  blend.colorBlendOp = VK_BLEND_OP_ADD;
  blend.srcAlphaBlendFactor = VK_BLEND_FACTOR_ONE;
  blend.dstAlphaBlendFactor = VK_BLEND_FACTOR_ONE_MINUS_SRC_ALPHA;
  blend.alphaBlendOp = VK_BLEND_OP_ADD;
  blend.colorWriteMask = 0xf;
  info.colorBlendAttachments = {blend};
  info.rendering.colorAttachmentFormats = {VK_FORMAT_R8G8B8A8_UNORM};
  info.layout = layout;
  check(d, d.createGraphicsPipeline(info, ImGuiVS{}, ImGuiFS{}, &pipeline), "ImGui pipeline");
  check(d, d.createCommandPool({}, &pool), "pool");
  check(d, d.allocateCommandBuffers({pool, 1}, &cb), "command buffer");
  check(d, d.createFence({}, &fence), "fence");
}

void ImGuiRenderer::Impl::ensureTarget(uint32_t w, uint32_t h) {
  if (target && w == width && h == height) return;
  Device& d = *device;
  d.destroyImageView(targetView);
  d.destroyImage(target);
  check(d, d.createImage({VK_FORMAT_R8G8B8A8_UNORM, {w, h}, 1, 1,
                          VK_IMAGE_USAGE_COLOR_ATTACHMENT_BIT | VK_IMAGE_USAGE_TRANSFER_SRC_BIT | VK_IMAGE_USAGE_TRANSFER_DST_BIT},
                         &target), "target");
  check(d, d.createImageView({target}, &targetView), "target view");
  width = w;
  height = h;
}

// Every list's vertices and indices, one after another in two buffers
// (grown when too small).
void ImGuiRenderer::Impl::upload(const ImDrawData& data) {
  Device& d = *device;
  const VkDeviceSize vb = std::max<VkDeviceSize>(1, VkDeviceSize(data.TotalVtxCount) * sizeof(ImDrawVert));
  const VkDeviceSize ib = std::max<VkDeviceSize>(1, VkDeviceSize(data.TotalIdxCount) * sizeof(ImDrawIdx));
  if (vb > vertexBytes) {
    d.destroyBuffer(vertices);
    vertexBytes = std::max(vb, vertexBytes * 2);
    check(d, d.createBuffer({vertexBytes, VK_BUFFER_USAGE_VERTEX_BUFFER_BIT}, &vertices), "vertex buffer");
  }
  if (ib > indexBytes) {
    d.destroyBuffer(indices);
    indexBytes = std::max(ib, indexBytes * 2);
    check(d, d.createBuffer({indexBytes, VK_BUFFER_USAGE_INDEX_BUFFER_BIT}, &indices), "index buffer");
  }
  void* v = nullptr;
  void* i = nullptr;
  check(d, d.mapBuffer(vertices, &v), "map vertices");
  check(d, d.mapBuffer(indices, &i), "map indices");
  auto* vp = static_cast<ImDrawVert*>(v);
  auto* ip = static_cast<ImDrawIdx*>(i);
  for (int n = 0; n < data.CmdListsCount; ++n) {
    const ImDrawList* list = data.CmdLists[n];
    std::memcpy(vp, list->VtxBuffer.Data, size_t(list->VtxBuffer.Size) * sizeof(ImDrawVert));
    std::memcpy(ip, list->IdxBuffer.Data, size_t(list->IdxBuffer.Size) * sizeof(ImDrawIdx));
    vp += list->VtxBuffer.Size;
    ip += list->IdxBuffer.Size;
  }
  d.unmapBuffer(vertices);
  d.unmapBuffer(indices);
}

// Draws into a target that holds the frame's pixels from (originX, originY) on.
void ImGuiRenderer::Impl::record(const ImDrawData& data, int32_t originX, int32_t originY) {
  Device& d = *device;
  check(d, cb.reset(), "reset");
  check(d, cb.begin(), "begin");
  RenderingInfo ri;
  ri.renderArea = {{0, 0}, {width, height}};
  RenderingAttachmentInfo a;
  a.imageView = targetView;
  a.loadOp = VK_ATTACHMENT_LOAD_OP_LOAD;
  ri.colorAttachments = {a};
  cb.beginRendering(ri);
  cb.bindPipeline(pipeline);
  uintptr_t bound = 0;
  const VkDeviceSize zero = 0;
  cb.bindVertexBuffers(0, {&vertices, 1}, {&zero, 1});
  cb.bindIndexBuffer(indices, 0, sizeof(ImDrawIdx) == 2 ? VK_INDEX_TYPE_UINT16 : VK_INDEX_TYPE_UINT32);
  cb.setViewport({0, 0, float(width), float(height), 0, 1});
  const float left = data.DisplayPos.x + float(originX), top = data.DisplayPos.y + float(originY);
  const ImGuiPush push{{2.0f / float(width), 2.0f / float(height)}, {-1.0f - left * 2.0f / float(width), -1.0f - top * 2.0f / float(height)}};
  cb.pushConstants(layout, 0, std::as_bytes(std::span(&push, 1)));
  uint32_t firstIndex = 0;
  int32_t firstVertex = 0;
  for (int n = 0; n < data.CmdListsCount; ++n) {
    const ImDrawList* list = data.CmdLists[n];
    for (const ImDrawCmd& c : list->CmdBuffer) {
      const float x0 = std::clamp(c.ClipRect.x - left, 0.0f, float(width));
      const float y0 = std::clamp(c.ClipRect.y - top, 0.0f, float(height));
      const float x1 = std::clamp(c.ClipRect.z - left, 0.0f, float(width));
      const float y1 = std::clamp(c.ClipRect.w - top, 0.0f, float(height));
      if (c.UserCallback != nullptr || x1 <= x0 || y1 <= y0) continue;
      const auto id = reinterpret_cast<uintptr_t>(c.TextureId);
      if (id == 0 || id > kTextureSlots || !textures[id - 1].set) continue;
      if (id != bound) {
        cb.bindDescriptorSets(layout, 0, {&textures[id - 1].set, 1});
        bound = id;
      }
      cb.setScissor({{int32_t(x0), int32_t(y0)}, {uint32_t(x1 - x0), uint32_t(y1 - y0)}});
      cb.drawIndexed(c.ElemCount, 1, firstIndex + c.IdxOffset, firstVertex + int32_t(c.VtxOffset));
    }
    firstIndex += uint32_t(list->IdxBuffer.Size);
    firstVertex += list->VtxBuffer.Size;
  }
  cb.endRendering();
  check(d, cb.end(), "end");
}

ImGuiRenderer::ImGuiRenderer(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
ImGuiRenderer::~ImGuiRenderer() = default;

std::unique_ptr<ImGuiRenderer> ImGuiRenderer::create(uint32_t threads, std::string& error) {
  auto impl = std::make_unique<Impl>();
  DeviceCreateInfo info;
  info.workerCount = threads;
  impl->device = Device::create(info);
  if (!impl->device) {
    error = "cannot create the display's device";
    return nullptr;
  }
  try {
    impl->createFont();
    impl->createPipeline();
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
  return std::unique_ptr<ImGuiRenderer>(new ImGuiRenderer(std::move(impl)));
}

void* ImGuiRenderer::setImage(uint32_t slot, const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, std::string& error) {
  if (slot == 0 || slot >= kTextureSlots || rgba.size() != size_t(width) * height * 4 || width == 0 || height == 0) {
    error = "setImage: slot 1..7 and width·height·4 bytes";
    return nullptr;
  }
  try {
    impl_->setTexture(slot, reinterpret_cast<const std::byte*>(rgba.data()), width, height);
  } catch (const std::exception& e) {
    error = e.what();
    return nullptr;
  }
  return reinterpret_cast<void*>(uintptr_t{slot} + 1);
}

std::string ImGuiRenderer::render(const ImDrawData& data, std::vector<uint8_t>& rgba, uint32_t width, uint32_t height) {
  if (data.TotalIdxCount == 0) return {};
  // Only the rectangle the draw commands can touch goes to the device and back.
  float bx0 = float(width), by0 = float(height), bx1 = 0.0f, by1 = 0.0f;
  for (int n = 0; n < data.CmdListsCount; ++n) {
    for (const ImDrawCmd& c : data.CmdLists[n]->CmdBuffer) {
      bx0 = std::min(bx0, c.ClipRect.x - data.DisplayPos.x);
      by0 = std::min(by0, c.ClipRect.y - data.DisplayPos.y);
      bx1 = std::max(bx1, c.ClipRect.z - data.DisplayPos.x);
      by1 = std::max(by1, c.ClipRect.w - data.DisplayPos.y);
    }
  }
  const auto x0 = uint32_t(std::clamp(std::floor(bx0), 0.0f, float(width))), y0 = uint32_t(std::clamp(std::floor(by0), 0.0f, float(height)));
  const auto x1 = uint32_t(std::clamp(std::ceil(bx1), 0.0f, float(width))), y1 = uint32_t(std::clamp(std::ceil(by1), 0.0f, float(height)));
  if (x1 <= x0 || y1 <= y0) return {};
  // Rounded up to 64 pixels (within the frame), so that the target keeps
  // its size while the display's text changes width from frame to frame.
  const uint32_t w = std::min(width - x0, (x1 - x0 + 63) / 64 * 64), h = std::min(height - y0, (y1 - y0 + 63) / 64 * 64);
  Impl& m = *impl_;
  Device& d = *m.device;
  try {
    m.ensureTarget(w, h);
    std::vector<std::byte> region(size_t(w) * h * 4);
    for (uint32_t y = 0; y < h; ++y) std::memcpy(&region[size_t(y) * w * 4], &rgba[(size_t(y0 + y) * width + x0) * 4], size_t(w) * 4);
    check(d, writeImage(d, m.target, VK_IMAGE_LAYOUT_UNDEFINED, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0},
                        region), "frame upload");
    m.upload(data);
    m.record(data, int32_t(x0), int32_t(y0));
    check(d, d.getQueue().submit(m.cb, m.fence), "submit");
    check(d, d.waitForFences(m.fence), "waitForFences");
    check(d, d.resetFences(m.fence), "resetFences");
    check(d, readImage(d, m.target, VK_IMAGE_LAYOUT_COLOR_ATTACHMENT_OPTIMAL, {VK_IMAGE_ASPECT_COLOR_BIT, 0, 0}, region), "readback");
    for (uint32_t y = 0; y < h; ++y) std::memcpy(&rgba[(size_t(y0 + y) * width + x0) * 4], &region[size_t(y) * w * 4], size_t(w) * 4);
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

}  // namespace softvk::viewer
