// The shader testing kit: what a unit test of a functor shader pair needs,
// without a device.
//
//   testing::Resources res;
//   res.uniform(0, 0, MyUniforms{...});                     // bind a uniform block
//   res.texture(1, 0, testing::Texture::rgba8(2, 2, pixels)); // a texture from pixels
//   auto out = testing::runVertex<double>(MyVS{}, testing::vertex({{x, y, z, 1}}), res);
//   Vec4<float> c = testing::runFragment<float>(MyFS{}, varyings, res);
//   testing::Image img = testing::shadeTriangles(MyVS{}, MyFS{}, vertices, 16, 16, res);
//
// Stages run on float, double, Quad or QuadPair exactly as the pipeline runs
// them; shadeTriangles draws through softvk's own rasterizer and fragment
// entry (the same code as a device's draw, on the calling thread) into a
// float target. docs/api.md walks through a complete test.
#pragma once

#include <array>
#include <cmath>
#include <cstring>
#include <deque>
#include <limits>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "softvk/pipeline/draw.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/pipeline/program.hpp"
#include "softvk/pipeline/sampler.hpp"
#include "softvk/pipeline/shader.hpp"
#include "softvk/types.hpp"

namespace softvk::testing {

// One mip level of texels, tightly packed rows, top row first.
struct Texture {
  VkFormat format = VK_FORMAT_UNDEFINED;
  uint32_t width = 0, height = 0;
  std::vector<std::byte> texels;

  // RGBA8 (UNORM, or SRGB when `srgb`) from width·height·4 bytes.
  static Texture rgba8(uint32_t width, uint32_t height, std::span<const uint8_t> rgba, bool srgb = false) {
    Texture t{srgb ? VK_FORMAT_R8G8B8A8_SRGB : VK_FORMAT_R8G8B8A8_UNORM, width, height, {}};
    t.texels.resize(rgba.size());
    std::memcpy(t.texels.data(), rgba.data(), rgba.size());
    return t;
  }
  // RGBA32F from width·height·4 floats.
  static Texture rgba32f(uint32_t width, uint32_t height, std::span<const float> rgba) {
    Texture t{VK_FORMAT_R32G32B32A32_SFLOAT, width, height, {}};
    t.texels.resize(rgba.size() * sizeof(float));
    std::memcpy(t.texels.data(), rgba.data(), t.texels.size());
    return t;
  }
};

// ShaderResources that own what they bind: uniform blocks, push constants
// and textures with their samplers. Converts to the ShaderResources the
// stages take. Not copyable (the bindings point into it).
class Resources {
 public:
  Resources() = default;
  Resources(const Resources&) = delete;
  Resources& operator=(const Resources&) = delete;

  // Binds a copy of `value` as the uniform buffer at (set, binding).
  template <class U>
  Resources& uniform(uint32_t set, uint32_t binding, const U& value) {
    static_assert(std::is_trivially_copyable_v<U> && alignof(U) <= 16);
    Block& b = blocks_.emplace_back();
    b.bytes.resize(sizeof(U));
    std::memcpy(b.bytes.data(), &value, sizeof(U));
    DescriptorBinding& d = slot(set, binding);
    d = {};
    d.kind = DescriptorBinding::Kind::UniformBuffer;
    d.uniform = {b.bytes.data(), sizeof(U)};
    return *this;
  }
  // The push-constant block (from byte 0).
  template <class P>
  Resources& pushConstants(const P& value) {
    static_assert(std::is_trivially_copyable_v<P> && sizeof(P) <= kMaxPushConstantBytes);
    std::memcpy(resources_.pushConstantData.data(), &value, sizeof(P));
    return *this;
  }
  // Binds `texture` (one level) with `sampler` as the combined image sampler
  // at (set, binding). Throws std::invalid_argument when the texel count
  // does not match the size and format.
  Resources& texture(uint32_t set, uint32_t binding, Texture texture, const SamplerCreateInfo& sampler = {}) {
    const FormatInfo& f = formatInfo(texture.format);
    if (f.klass == FormatClass::Unsupported || !f.sampleable) throw std::invalid_argument("testing::Resources::texture: format not sampleable");
    if (texture.texels.size() != size_t{texture.width} * texture.height * f.texelBytes || texture.width == 0 || texture.height == 0) {
      throw std::invalid_argument("testing::Resources::texture: " + std::to_string(texture.texels.size()) + " bytes for " +
                                  std::to_string(texture.width) + "x" + std::to_string(texture.height) + " " + std::string(f.name));
    }
    Bound& b = textures_.emplace_back();
    b.texture = std::move(texture);
    b.sampler = samplerState(sampler);
    b.view.format = b.texture.format;
    b.view.levelCount = 1;
    b.view.layerCount = 1;
    const size_t pitch = size_t{b.texture.width} * f.texelBytes;
    b.view.levels[0] = {b.texture.texels.data(), b.texture.width, b.texture.height, pitch, pitch * b.texture.height, nullptr, nullptr};
    DescriptorBinding& d = slot(set, binding);
    d = {};
    d.kind = DescriptorBinding::Kind::CombinedImageSampler;
    d.image = {&b.view, &b.sampler, planSampling(b.view, b.sampler)};
    return *this;
  }

  const ShaderResources& get() const { return resources_; }
  operator const ShaderResources&() const { return resources_; }  // NOLINT: used where stages take ShaderResources

 private:
  struct Block {
    alignas(16) std::vector<std::byte> bytes;
  };
  struct Bound {
    Texture texture;
    SamplerState sampler;
    TextureView view;
  };
  DescriptorBinding& slot(uint32_t set, uint32_t binding) {
    if (set >= kMaxDescriptorSets || binding >= kMaxBindingsPerSet) {
      throw std::invalid_argument("testing::Resources: set " + std::to_string(set) + ", binding " + std::to_string(binding) +
                                  " is outside the device's limits");
    }
    return resources_.sets[set][binding];
  }
  ShaderResources resources_;
  std::deque<Block> blocks_;    // a deque: bindings keep pointing at earlier elements
  std::deque<Bound> textures_;
};

// A vertex's attributes by location (the rest read (0, 0, 0, 1)).
inline VertexInput<float> vertex(std::initializer_list<Vec4<float>> attributes, uint32_t vertexIndex = 0) {
  VertexInput<float> in;
  for (auto& a : in.attributes) a = {0.0f, 0.0f, 0.0f, 1.0f};
  size_t i = 0;
  for (const Vec4<float>& a : attributes) {
    if (i == in.attributes.size()) break;
    in.attributes[i++] = a;
  }
  in.vertexIndex = vertexIndex;
  return in;
}

// The vertex stage on one vertex, computed in T (float or double).
template <class T, class VS>
VertexOutput<T, typename VS::template Varyings<T>> runVertex(const VS& vs, const VertexInput<float>& in, const ShaderResources& res) {
  static_assert(std::is_floating_point_v<T>, "one vertex runs on float or double; use runVertex4 for Quad");
  VertexInput<T> v;
  v.attributes = in.attributes;
  v.vertexIndex = in.vertexIndex;
  v.instanceIndex = in.instanceIndex;
  return vs(v, res);
}
// The vertex stage on four vertices at once (one per Quad lane), for a
// stage that declares kQuadVertices.
template <class VS>
VertexOutput<Quad, typename VS::template Varyings<Quad>> runVertex4(const VS& vs, const std::array<VertexInput<float>, 4>& in,
                                                                    const ShaderResources& res) {
  VertexInput<Quad> q;
  for (size_t l = 0; l < 4; ++l) q.vertices[l] = &in[l];
  return vs(q, res);
}

// The fragment stage on varyings of T (float, double, Quad or QuadPair) at
// `fragCoord` (window x, y, depth, 1/w... as gl_FragCoord; every lane the
// same when T has lanes). `discarded`, if given, receives whether the
// stage discarded (any lane).
template <class T, class FS, class V>
Vec4<T> runFragment(const FS& fs, const V& varyings, const ShaderResources& res, const Vec4<T>& fragCoord = {}, bool frontFacing = true,
                    bool* discarded = nullptr) {
  FragmentContext<T> ctx(res, fragCoord, frontFacing);
  const Vec4<T> c = fs(varyings, ctx);
  if (discarded != nullptr) {
    bool any = false;
    if constexpr (is_lanes_v<T>) {
      for (int l = 0; l < T::kWidth; ++l) any = any || ctx.discarded()[l];
    } else {
      any = ctx.discarded();
    }
    *discarded = any;
  }
  return c;
}

// A float image, top row first, and which pixels a primitive covered.
struct Image {
  uint32_t width = 0, height = 0;
  std::vector<Vec4<float>> pixels;
  std::vector<uint8_t> covered;  // 1 where a fragment was written
  const Vec4<float>& at(uint32_t x, uint32_t y) const { return pixels[size_t{y} * width + x]; }
  bool coveredAt(uint32_t x, uint32_t y) const { return covered[size_t{y} * width + x] != 0; }
  size_t coveredCount() const {
    size_t n = 0;
    for (uint8_t c : covered) n += c;
    return n;
  }
};

// Draws `vertices` as a triangle list (every three make one triangle)
// through softvk's rasterizer and the pair's fragment entry into a
// width×height RGBA32F target cleared to `clear`, the viewport covering it
// (depth 0..1), no depth test, no blending, no culling unless `raster`
// says. Vertex i gets vertexIndex i. The image is what a device draw with
// the same state gives.
template <class VS, class FS>
Image shadeTriangles(const VS& vs, const FS& fs, std::span<const VertexInput<float>> vertices, uint32_t width, uint32_t height,
                     const ShaderResources& res = ShaderResources{}, const RasterizationState& raster = {},
                     const Vec4<float>& clear = {0.0f, 0.0f, 0.0f, 0.0f}) {
  if (width == 0 || height == 0 || width > 4096 || height > 4096) throw std::invalid_argument("testing::shadeTriangles: size 1..4096");
  const ShaderProgram program = makeShaderProgram(vs, fs);
  // Every attribute location from one interleaved buffer of Vec4s.
  constexpr uint32_t kLocations = std::min<uint32_t>(kMaxAttributeLocations, kMaxVertexAttributes);
  std::vector<Vec4<float>> attributes;
  attributes.reserve(vertices.size() * kLocations);
  for (const VertexInput<float>& v : vertices) attributes.insert(attributes.end(), v.attributes.begin(), v.attributes.begin() + kLocations);
  GraphicsState state;
  state.vertexInput.bindingCount = 1;
  state.vertexInput.bindings[0] = {0, kLocations * sizeof(Vec4<float>), VK_VERTEX_INPUT_RATE_VERTEX};
  state.vertexInput.attributeCount = kLocations;
  for (uint32_t l = 0; l < kLocations; ++l) {
    state.vertexInput.attributes[l] = {l, 0, VK_FORMAT_R32G32B32A32_SFLOAT, static_cast<uint32_t>(l * sizeof(Vec4<float>))};
  }
  state.rasterization = raster;
  // The stencil marks covered pixels: always pass, replace with 1.
  state.depthStencil.stencilTestEnable = true;
  state.depthStencil.front = state.depthStencil.back = {VK_STENCIL_OP_KEEP, VK_STENCIL_OP_REPLACE, VK_STENCIL_OP_KEEP,
                                                        VK_COMPARE_OP_ALWAYS, 0xff, 0xff, 1};
  state.colorBlend.attachmentCount = 1;
  state.colorBlend.attachments[0].colorWriteMask = 0xf;
  DrawCall call;
  call.program = &program;
  call.state = &state;
  call.dynamic.viewport = {0.0f, 0.0f, static_cast<float>(width), static_cast<float>(height), 0.0f, 1.0f};
  call.dynamic.scissor = {{0, 0}, {width, height}};
  call.dynamic.lineWidth = raster.lineWidth;
  call.dynamic.stencilReference[0] = call.dynamic.stencilReference[1] = 1;
  call.resources = &res;
  call.vertexBuffers.bindings[0] = {reinterpret_cast<const std::byte*>(attributes.data()), attributes.size() * sizeof(Vec4<float>)};
  call.count = static_cast<uint32_t>(vertices.size() / 3 * 3);

  Image out;
  out.width = width;
  out.height = height;
  out.pixels.assign(size_t{width} * height, clear);
  std::vector<uint32_t> depthStencil(size_t{width} * height, 0u);  // D24_UNORM_S8_UINT, stencil 0
  Framebuffer fb;
  fb.width = width;
  fb.height = height;
  fb.colorCount = 1;
  fb.color[0] = {reinterpret_cast<std::byte*>(out.pixels.data()), size_t{width} * sizeof(Vec4<float>), VK_FORMAT_R32G32B32A32_SFLOAT,
                 sizeof(Vec4<float>), 0, 0};
  fb.depthStencil = {reinterpret_cast<std::byte*>(depthStencil.data()), size_t{width} * 4, VK_FORMAT_D24_UNORM_S8_UINT, 4, false, true, 0, 0};
  Renderer renderer(0);
  renderer.draw(call, fb);
  renderer.flush();
  out.covered.resize(depthStencil.size());
  for (size_t i = 0; i < depthStencil.size(); ++i) out.covered[i] = (depthStencil[i] >> 24) != 0 ? 1 : 0;
  return out;
}

}  // namespace softvk::testing
