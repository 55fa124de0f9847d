// Compile-fail test (tests/compile-fail/check.cmake): a varyings template
// with a member not made of T must be refused at createGraphicsPipeline,
// naming VaryingsHoldOnlyT. With SOFTVK_COMPILE_OK the member is T and the
// file compiles, which shows the failure is the concept's and not a typo.
#include "softvk/softvk.hpp"

namespace {

using namespace softvk;

template <class T> struct BadVaryings {
  Vec3<T> normal;
#if defined(SOFTVK_COMPILE_OK)
  T id;
#else
  int id;  // not interpolated per lane: refused
#endif
};

struct BadVS {
  template <class T> using Varyings = BadVaryings<T>;
  template <class T> VertexOutput<T, Varyings<T>> operator()(const VertexInput<T>&, const ShaderResources&) const {
    return {};
  }
};

struct BadFS {
  template <class T> Vec4<T> operator()(const BadVaryings<T>& v, FragmentContext<T>&) const {
    return Vec4<T>(v.normal, T(1.0f));
  }
};

}  // namespace

Result makeIt(Device& device, const GraphicsPipelineCreateInfo& info, Pipeline* pipeline) {
  return device.createGraphicsPipeline(info, BadVS{}, BadFS{}, pipeline);
}
