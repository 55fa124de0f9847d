// The oracle (oracle.hpp): docs/shading.md in double.
#include "softvk/conformance/oracle.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <functional>
#include <numbers>
#include <stdexcept>

#include "raster_rules.hpp"
#include "softvk/pipeline/format.hpp"

namespace softvk::conformance {
namespace {

using scene::ShadingMode;

class Failed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// ------------------------------------------------------------ vectors --

struct V3 {
  double x = 0, y = 0, z = 0;
  double operator[](int i) const { return i == 0 ? x : i == 1 ? y : z; }
};
V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
V3 operator-(V3 a) { return {-a.x, -a.y, -a.z}; }
V3 operator*(V3 a, double s) { return {a.x * s, a.y * s, a.z * s}; }
V3 operator*(V3 a, V3 b) { return {a.x * b.x, a.y * b.y, a.z * b.z}; }
V3& operator+=(V3& a, V3 b) { return a = a + b; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
double length(V3 a) { return std::sqrt(dot(a, a)); }
V3 normalizeOr(V3 a, V3 fallback) {
  const double l = length(a);
  return l > 0 && std::isfinite(l) ? a * (1.0 / l) : fallback;
}
double clamp01(double x) { return std::clamp(x, 0.0, 1.0); }
V3 clamp01(V3 a) { return {clamp01(a.x), clamp01(a.y), clamp01(a.z)}; }
V3 toV3(const Vec3<float>& v) { return {v.x, v.y, v.z}; }
V3 toV3(const float* p) { return {p[0], p[1], p[2]}; }

struct V4 {
  double x = 0, y = 0, z = 0, w = 0;
};

// Row-major 4×4.
struct M4 {
  std::array<double, 16> m{};
  static M4 identity() {
    M4 r;
    for (int i = 0; i < 4; ++i) r.m[size_t(i * 5)] = 1;
    return r;
  }
  double& at(int r, int c) { return m[size_t(r * 4 + c)]; }
  double at(int r, int c) const { return m[size_t(r * 4 + c)]; }
  M4 operator*(const M4& b) const {
    M4 r;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j)
        for (int k = 0; k < 4; ++k) r.at(i, j) += at(i, k) * b.at(k, j);
    return r;
  }
  V4 apply(V3 p, double w) const {
    double o[4];
    for (int i = 0; i < 4; ++i) o[i] = at(i, 0) * p.x + at(i, 1) * p.y + at(i, 2) * p.z + at(i, 3) * w;
    return {o[0], o[1], o[2], o[3]};
  }
  V3 point(V3 p) const {
    const V4 q = apply(p, 1);
    return {q.x, q.y, q.z};
  }
};

// shading.md §1: T · Rz · Ry · Rx · S.
M4 modelMatrix(const scene::Transform& t) {
  const double k = std::numbers::pi / 180.0;
  const double rx = t.rotateDegrees.x * k, ry = t.rotateDegrees.y * k, rz = t.rotateDegrees.z * k;
  M4 S = M4::identity(), X = S, Y = S, Z = S, T = S;
  S.at(0, 0) = t.scale.x;
  S.at(1, 1) = t.scale.y;
  S.at(2, 2) = t.scale.z;
  X.at(1, 1) = std::cos(rx), X.at(1, 2) = -std::sin(rx), X.at(2, 1) = std::sin(rx), X.at(2, 2) = std::cos(rx);
  Y.at(0, 0) = std::cos(ry), Y.at(0, 2) = std::sin(ry), Y.at(2, 0) = -std::sin(ry), Y.at(2, 2) = std::cos(ry);
  Z.at(0, 0) = std::cos(rz), Z.at(0, 1) = -std::sin(rz), Z.at(1, 0) = std::sin(rz), Z.at(1, 1) = std::cos(rz);
  T.at(0, 3) = t.translate.x;
  T.at(1, 3) = t.translate.y;
  T.at(2, 3) = t.translate.z;
  return T * Z * Y * X * S;
}

// The inverse-transpose of the upper 3×3: its cofactors over its determinant.
M4 normalMatrix(const M4& a) {
  M4 c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      const int i1 = (i + 1) % 3, i2 = (i + 2) % 3, j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      c.at(i, j) = a.at(i1, j1) * a.at(i2, j2) - a.at(i1, j2) * a.at(i2, j1);
    }
  }
  const double det = a.at(0, 0) * c.at(0, 0) + a.at(0, 1) * c.at(0, 1) + a.at(0, 2) * c.at(0, 2);
  if (det != 0) {
    for (double& x : c.m) x /= det;
  }
  return c;
}

M4 lookAt(V3 eye, V3 target, V3 up) {
  const V3 f = normalizeOr(target - eye, {0, 0, -1});
  const V3 s = normalizeOr(cross(f, up), {1, 0, 0});
  const V3 u = cross(s, f);
  M4 m = M4::identity();
  const V3 rows[3] = {s, u, -f};
  for (int r = 0; r < 3; ++r) {
    m.at(r, 0) = rows[r].x, m.at(r, 1) = rows[r].y, m.at(r, 2) = rows[r].z;
    m.at(r, 3) = -dot(rows[r], eye);
  }
  return m;
}

M4 perspective(double fovy, double aspect, double n, double f) {
  const double g = 1.0 / std::tan(fovy / 2);
  M4 m;
  m.at(0, 0) = g / aspect;
  m.at(1, 1) = -g;
  m.at(2, 2) = f / (n - f);
  m.at(2, 3) = n * f / (n - f);
  m.at(3, 2) = -1;
  return m;
}

// ----------------------------------------------------------- textures --

using Texel = std::array<double, 4>;

double srgbDecode(double c) { return c <= 0.04045 ? c / 12.92 : std::pow((c + 0.055) / 1.055, 2.4); }
double srgbEncode(double x) { return x <= 0.0031308 ? 12.92 * x : 1.055 * std::pow(x, 1.0 / 2.4) - 0.055; }

Texel decodeTexel(VkFormat f, const std::byte* p) {
  if (f == VK_FORMAT_R32G32B32A32_SFLOAT) {
    float v[4];
    std::memcpy(v, p, 16);
    return {v[0], v[1], v[2], v[3]};
  }
  Texel t;
  for (int c = 0; c < 4; ++c) {
    const double u = std::to_integer<int>(p[c]) / 255.0;
    t[size_t(c)] = (f == VK_FORMAT_R8G8B8A8_SRGB && c < 3) ? srgbDecode(u) : u;
  }
  return t;
}

// The value a texel of format f stores for the linear value t (shading.md §6).
Texel quantize(VkFormat f, Texel t) {
  for (int c = 0; c < 4; ++c) {
    double& x = t[size_t(c)];
    if (f == VK_FORMAT_R32G32B32A32_SFLOAT) x = static_cast<float>(x);
    else if (f == VK_FORMAT_R8G8B8A8_SRGB && c < 3) x = srgbDecode(std::nearbyint(srgbEncode(clamp01(x)) * 255.0) / 255.0);
    else x = std::nearbyint(clamp01(x) * 255.0) / 255.0;
  }
  return t;
}

struct Level {
  uint32_t w = 0, h = 0;
  std::vector<Texel> texels;
  const Texel& at(uint32_t x, uint32_t y) const { return texels[size_t{y} * w + x]; }
};

struct Texture {
  std::vector<Level> levels;
  VkFilter mag = VK_FILTER_LINEAR, min = VK_FILTER_LINEAR;
  VkSamplerMipmapMode mip = VK_SAMPLER_MIPMAP_MODE_LINEAR;
  VkSamplerAddressMode u = VK_SAMPLER_ADDRESS_MODE_REPEAT, v = VK_SAMPLER_ADDRESS_MODE_REPEAT;
  Texel border{0, 0, 0, 0};  // the sampler's border colour
  int mode = 0;  // TextureMode
};

// "Texel Replacement": the border colours as RGBA.
Texel borderColour(VkBorderColor c) {
  switch (c) {
    case VK_BORDER_COLOR_FLOAT_OPAQUE_BLACK:
    case VK_BORDER_COLOR_INT_OPAQUE_BLACK: return {0, 0, 0, 1};
    case VK_BORDER_COLOR_FLOAT_OPAQUE_WHITE:
    case VK_BORDER_COLOR_INT_OPAQUE_WHITE: return {1, 1, 1, 1};
    default: return {0, 0, 0, 0};
  }
}

// Level 0 decoded from the plan's image; the chain made anew (2×2 box in
// linear space, each level stored in the format before the next is made).
Texture makeTexture(const scene::PlanTexture& pt, const scene::TextureStage& stage) {
  Texture t;
  const scene::TextureImage& im = pt.image;
  const uint32_t bytes = formatInfo(im.format).texelBytes;
  Level l0{im.width, im.height, {}};
  l0.texels.resize(size_t{im.width} * im.height);
  for (size_t i = 0; i < l0.texels.size(); ++i) l0.texels[i] = decodeTexel(im.format, im.levels[0].data() + i * bytes);
  t.levels.push_back(std::move(l0));
  while (im.levels.size() > 1 && (t.levels.back().w > 1 || t.levels.back().h > 1)) {
    const Level& a = t.levels.back();
    Level b{std::max(1u, a.w / 2), std::max(1u, a.h / 2), {}};
    b.texels.resize(size_t{b.w} * b.h);
    for (uint32_t y = 0; y < b.h; ++y) {
      for (uint32_t x = 0; x < b.w; ++x) {
        Texel s{};
        for (uint32_t k = 0; k < 4; ++k) {
          const Texel& c = a.at(std::min(a.w - 1, 2 * x + (k & 1)), std::min(a.h - 1, 2 * y + (k >> 1)));
          for (int ch = 0; ch < 4; ++ch) s[size_t(ch)] += c[size_t(ch)] / 4;
        }
        b.texels[size_t{y} * b.w + x] = quantize(im.format, s);
      }
    }
    t.levels.push_back(std::move(b));
  }
  t.mag = stage.magFilter;
  t.min = stage.minFilter;
  t.mip = stage.mipmapMode;
  t.u = stage.addressU;
  t.v = stage.addressV;
  t.border = borderColour(pt.sampler.borderColor);
  t.mode = stage.mode;
  return t;
}

// Vulkan's wrap of an integer texel coordinate; -1 means the border.
int64_t wrap(VkSamplerAddressMode m, int64_t i, int64_t size) {
  switch (m) {
    case VK_SAMPLER_ADDRESS_MODE_REPEAT: return ((i % size) + size) % size;
    case VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT: {
      const int64_t t = ((i % (2 * size)) + 2 * size) % (2 * size) - size;
      return (size - 1) - (t >= 0 ? t : -(1 + t));
    }
    case VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER: return i < 0 || i >= size ? -1 : i;
    default: return std::clamp<int64_t>(i, 0, size - 1);
  }
}

Texel fetch(const Texture& t, const Level& l, int64_t x, int64_t y) {
  const int64_t i = wrap(t.u, x, l.w), j = wrap(t.v, y, l.h);
  if (i < 0 || j < 0) return t.border;
  return l.at(uint32_t(i), uint32_t(j));
}

double texelCoordinate(double s, uint32_t size) { return std::clamp(s * size, -1e9, 1e9); }

Texel filterLevel(const Texture& t, const Level& l, VkFilter f, double s, double r) {
  const double u = texelCoordinate(s, l.w), v = texelCoordinate(r, l.h);
  if (f == VK_FILTER_NEAREST) return fetch(t, l, int64_t(std::floor(u)), int64_t(std::floor(v)));
  const double fu = std::floor(u - 0.5), fv = std::floor(v - 0.5);
  const double a = u - 0.5 - fu, b = v - 0.5 - fv;
  const auto i0 = int64_t(fu), j0 = int64_t(fv);
  const Texel t00 = fetch(t, l, i0, j0), t10 = fetch(t, l, i0 + 1, j0), t01 = fetch(t, l, i0, j0 + 1), t11 = fetch(t, l, i0 + 1, j0 + 1);
  Texel o;
  for (size_t c = 0; c < 4; ++c) {
    o[c] = (1 - a) * (1 - b) * t00[c] + a * (1 - b) * t10[c] + (1 - a) * b * t01[c] + a * b * t11[c];
  }
  return o;
}

// One quad's samples: λ = log2 ρ from the quad's derivatives (∂/∂x from its
// top row, ∂/∂y from its left column), then the level or levels.
std::array<Texel, 4> sampleQuad(const Texture& t, const std::array<std::array<double, 2>, 4>& st) {
  const Level& l0 = t.levels[0];
  const double dxu = (st[1][0] - st[0][0]) * l0.w, dxv = (st[1][1] - st[0][1]) * l0.h;
  const double dyu = (st[2][0] - st[0][0]) * l0.w, dyv = (st[2][1] - st[0][1]) * l0.h;
  const double rho = std::max(std::hypot(dxu, dxv), std::hypot(dyu, dyv));
  double lambda = std::log2(rho);
  if (!(lambda > 0)) lambda = 0;  // minLod 0: λ ≤ 0 magnifies at level 0
  const bool magnify = !(std::log2(rho) > 0);
  const VkFilter f = magnify ? t.mag : t.min;
  const double q = double(t.levels.size() - 1);
  const double d = std::min(lambda, q);
  std::array<Texel, 4> out;
  for (size_t l = 0; l < 4; ++l) {
    if (t.mip == VK_SAMPLER_MIPMAP_MODE_NEAREST || q == 0) {
      out[l] = filterLevel(t, t.levels[size_t(std::floor(d + 0.5))], f, st[l][0], st[l][1]);
      continue;
    }
    const double lo = std::floor(d), delta = d - lo;
    const size_t hi = std::min<size_t>(size_t(lo) + 1, size_t(q));
    const Texel a = filterLevel(t, t.levels[size_t(lo)], f, st[l][0], st[l][1]);
    const Texel b = filterLevel(t, t.levels[hi], f, st[l][0], st[l][1]);
    for (size_t c = 0; c < 4; ++c) out[l][c] = (1 - delta) * a[c] + delta * b[c];
  }
  return out;
}

// ------------------------------------------------------------ targets --

struct Target {
  uint32_t width = 0, height = 0;
  VkFormat format = VK_FORMAT_UNDEFINED;  // UNDEFINED: depth only
  std::vector<double> color, depth;
  std::vector<uint8_t> covered;
  std::vector<uint8_t> atThreshold;  // empty unless OracleOptions::thresholdPixels
};

struct DrawState {
  bool cull = true, depthTest = true, depthWrite = true, blend = false;
  double biasConstant = 0, biasClamp = 0, biasSlope = 0;
  bool bias = false;
};

// A triangle's clip-space corners; each covered quad gets, per lane, the
// perspective-correct barycentrics of the original corners (also for the
// lanes outside it, for derivatives) and whether it passed the depth test.
struct Quad {
  std::array<std::array<double, 3>, 4> lambda;
  std::array<bool, 4> live;
  std::array<int64_t, 4> px, py;
};
// Each lane's colour, and whether a thresholded quantity of its shading lay
// within the margins of OracleOptions::thresholdPixels.
struct ShadedQuad {
  std::array<Texel, 4> color;
  std::array<bool, 4> atThreshold{};
};
using ShadeFn = std::function<ShadedQuad(const Quad&)>;

struct ClipVertex {
  std::array<double, 4> c;
  std::array<double, 3> b;  // barycentrics of the original corners
};

std::vector<ClipVertex> clipPolygon(std::vector<ClipVertex> poly) {
  return rules::clipToViewVolume(
      std::move(poly), [](const ClipVertex& v) -> const std::array<double, 4>& { return v.c; },
      [](const ClipVertex& a, const ClipVertex& b, double s) {
        ClipVertex c;
        for (size_t k = 0; k < 4; ++k) c.c[k] = a.c[k] + s * (b.c[k] - a.c[k]);
        for (size_t k = 0; k < 3; ++k) c.b[k] = a.b[k] + s * (b.b[k] - a.b[k]);
        return c;
      });
}

void writeFragment(Target& t, const DrawState& ds, size_t i, const Texel& s) {
  Texel r = s;
  if (ds.blend) {  // SRC_ALPHA, ONE_MINUS_SRC_ALPHA; alpha ONE, ONE_MINUS_SRC_ALPHA (shading.md §4)
    const double a = s[3];
    for (size_t c = 0; c < 3; ++c) r[c] = a * s[c] + (1 - a) * t.color[i * 4 + c];
    r[3] = a + (1 - a) * t.color[i * 4 + 3];
  }
  for (size_t c = 0; c < 4; ++c) t.color[i * 4 + c] = rules::storedValue(t.format, r[c], c == 3);
}

class Rasterizer {
 public:
  Rasterizer(Target& t, const DrawState& ds) : t_(t), ds_(ds) {}

  void triangle(const std::array<V4, 3>& corners, const ShadeFn& shade) {
    std::vector<ClipVertex> poly(3);
    for (size_t k = 0; k < 3; ++k) {
      poly[k].c = {corners[k].x, corners[k].y, corners[k].z, corners[k].w};
      poly[k].b = {k == 0 ? 1.0 : 0.0, k == 1 ? 1.0 : 0.0, k == 2 ? 1.0 : 0.0};
    }
    poly = clipPolygon(std::move(poly));
    for (size_t k = 2; k < poly.size(); ++k) part({poly[0], poly[k - 1], poly[k]}, shade);
  }

 private:
  void part(std::array<ClipVertex, 3> v, const ShadeFn& shade) {
    std::array<rules::WindowVertex, 3> w;
    for (size_t i = 0; i < 3; ++i) {
      const auto& c = v[i].c;
      if (!(c[3] != 0) || !std::isfinite(c[0] / c[3])) return;
      const double oow = 1.0 / c[3];
      w[i] = {(c[0] * oow + 1) * t_.width / 2, (c[1] * oow + 1) * t_.height / 2, c[2] * oow, oow};
    }
    rules::Edges e = rules::Edges::snap(w);
    if (e.area == 0 || (ds_.cull && e.area < 0)) return;  // counter-clockwise is front (shading.md §1)
    if (e.area < 0) {
      std::swap(v[1], v[2]);
      std::swap(w[1], w[2]);
      e.swap12();
    }
    e.setUp();
    const double A = rules::screenArea(w);
    if (A == 0) return;
    const double offset = ds_.bias ? rules::depthBias(w, A, ds_.biasConstant, ds_.biasClamp, ds_.biasSlope) : 0.0;
    int64_t minX, maxX, minY, maxY;
    e.bounds(t_.width, t_.height, minX, maxX, minY, maxY);
    for (int64_t qy = minY & ~int64_t{1}; qy <= maxY; qy += 2) {
      for (int64_t qx = minX & ~int64_t{1}; qx <= maxX; qx += 2) quad(v, w, A, e, offset, qx, qy, shade);
    }
  }

  void quad(const std::array<ClipVertex, 3>& v, const std::array<rules::WindowVertex, 3>& w, double A, const rules::Edges& e,
            double offset, int64_t qx, int64_t qy, const ShadeFn& shade) {
    Quad q;
    bool any = false;
    for (size_t l = 0; l < 4; ++l) {
      const int64_t px = qx + int64_t(l & 1), py = qy + int64_t(l >> 1);
      q.px[l] = px;
      q.py[l] = py;
      const auto b = rules::barycentrics(w, A, double(px) + 0.5, double(py) + 0.5);
      const double invW = b[0] * w[0].oow + b[1] * w[1].oow + b[2] * w[2].oow;
      for (size_t k = 0; k < 3; ++k) {
        q.lambda[l][k] = (b[0] * w[0].oow * v[0].b[k] + b[1] * w[1].oow * v[1].b[k] + b[2] * w[2].oow * v[2].b[k]) / invW;
      }
      q.live[l] = px < t_.width && py < t_.height && e.covers(px, py) && depthTest(size_t(py * t_.width + px),
                                                                                   b[0] * w[0].z + b[1] * w[1].z + b[2] * w[2].z + offset);
      any = any || q.live[l];
    }
    if (!any || t_.color.empty()) return;
    const ShadedQuad s = shade(q);
    for (size_t l = 0; l < 4; ++l) {
      if (!q.live[l]) continue;
      const size_t i = size_t(q.py[l] * t_.width + q.px[l]);
      writeFragment(t_, ds_, i, s.color[l]);
      if (!t_.atThreshold.empty()) t_.atThreshold[i] = (ds_.blend && t_.atThreshold[i]) || s.atThreshold[l];  // a blend keeps what shows through
    }
  }

  bool depthTest(size_t i, double z) {
    const double zc = std::clamp(z, 0.0, 1.0);
    if (ds_.depthTest && !(zc < t_.depth[i])) return false;
    if (ds_.depthTest && ds_.depthWrite) t_.depth[i] = zc;
    if (!t_.covered.empty()) t_.covered[i] = 1;
    return true;
  }

  Target& t_;
  const DrawState& ds_;
};

// ------------------------------------------------------------ shading --

struct Surface {
  V3 emission, ambient, diffuse, specular;
  double alpha = 1, shininess = 0;
};

struct Lit {
  V3 base, specular;
};

// C and B (shading.md §2) and alpha at one lane.
struct LaneColor {
  V3 C, B;
  double alpha = 1;
};

struct TriangleLighting {
  LaneColor face;                           // flat
  std::array<LaneColor, 3> vertex;          // Gouraud: C, B (no shadowing light) and alpha
  std::array<Lit, 3> unshadowed;            // Gouraud with shadowing lights: the part no shadow affects
  std::vector<std::array<Lit, 3>> direct;   // and per light (the shadowing ones) its terms
  bool atThreshold = false;                 // a shadow lookup of the face's centroid was (flat)
};

struct OracleVertex {
  V3 P, N;
  std::array<double, 4> color;
  std::array<double, 2> uv;
};

struct OracleObject {
  const scene::Object* src = nullptr;
  ShadingMode mode = ShadingMode::Phong;
  M4 model, normal;
  bool transparent = false;
  V3 worldLo, worldHi;
  bool hasBounds = false;
  std::vector<OracleVertex> vertices;
  std::vector<uint32_t> indices;  // three per triangle
  std::vector<Texture> textures;
};

// exactShadows: casters binned by their projection from a light.
constexpr int64_t kCasterGrid = 256;
int64_t cellOf(double ndc) { return std::clamp<int64_t>(int64_t(std::floor((ndc * 0.5 + 0.5) * kCasterGrid)), 0, kCasterGrid - 1); }
struct CasterTriangle {
  std::array<V3, 3> world;
  std::array<std::array<double, 2>, 3> ndc;
};
struct CasterGrid {
  std::vector<CasterTriangle> triangles;
  std::vector<std::vector<uint32_t>> cells;
};

struct ShadowMap {
  uint32_t size = 0;
  M4 viewProj;
  std::vector<float> depth;
};

}  // namespace

class Oracle {
 public:
  Oracle(const scene::Scene& s, const scene::FramePlan& p, const scene::RenderOptions& o, const OracleOptions& oo)
      : scene_(s), plan_(p), opt_(o), oracle_(oo) {}
  ReferenceOutput run();

 private:
  void addObjects();
  void computeFrame();
  void renderShadowMap(size_t light);
  void drawObject(Target& t, const OracleObject& o, const M4& viewProj);
  TriangleLighting triangleLighting(const OracleObject& o, uint32_t tri) const;
  ShadedQuad shadeQuad(const OracleObject& o, uint32_t tri, const TriangleLighting& t, const Quad& q) const;
  void nearThreshold(double value, double threshold, double margin) const;
  Surface surfaceOf(const OracleObject& o, const std::array<double, 4>& vc) const;
  double visibility(size_t light, V3 P) const;
  double rayVisibility(size_t light, V3 P) const;
  void collectCasters();
  Lit lightTerm(size_t light, V3 P, V3 N, const Surface& s) const;
  Lit lighting(V3 P, V3 N, const Surface& s, bool onlyUnshadowed = false) const;
  Lit cel(V3 P, V3 N, const Surface& s) const;
  V3 shadingNormal(const OracleObject& o, uint32_t tri, V3 P, V3 n) const;

  const scene::Scene& scene_;
  const scene::FramePlan& plan_;
  scene::RenderOptions opt_;
  OracleOptions oracle_;
  std::vector<OracleObject> objects_;
  std::vector<CasterGrid> casters_;  // per light (exactShadows)
  V3 eye_;
  M4 viewProj_;
  std::vector<ShadowMap> shadows_;
  bool anyShadows_ = false;
  // Set by the shading of one lane (or face) when a thresholded quantity
  // lies within its margin of the threshold; reset before each.
  mutable bool atThreshold_ = false;
};

namespace {

V3 interp(const std::array<double, 3>& l, V3 a, V3 b, V3 c) { return a * l[0] + b * l[1] + c * l[2]; }
double interp(const std::array<double, 3>& l, double a, double b, double c) { return a * l[0] + b * l[1] + c * l[2]; }

bool isLines(ShadingMode m) { return m == ShadingMode::Wireframe || m == ShadingMode::HiddenLine; }

}  // namespace

void Oracle::addObjects() {
  if (plan_.objects.size() != scene_.objects.size()) throw Failed("oracle: the plan does not match the scene's objects");
  for (size_t k = 0; k < scene_.objects.size(); ++k) {
    const scene::Object& so = scene_.objects[k];
    const scene::PlanObject& po = plan_.objects[k];
    OracleObject o;
    o.src = &so;
    o.mode = opt_.modeOverride.value_or(so.mode);
    if (isLines(o.mode)) throw Failed("oracle: object '" + so.name + "': wireframe and hidden-line modes (lines) are not covered");
    o.model = modelMatrix(so.transform);
    o.normal = normalMatrix(o.model);
    o.transparent = so.blend == scene::BlendMode::Alpha || (so.blend == scene::BlendMode::Auto && so.material.alpha < 1.0f);
    for (const scene::PlanVertex& pv : po.vertices) {
      const V3 p = toV3(pv.position);
      OracleVertex v;
      v.P = o.model.point(p);
      const V4 n = o.normal.apply(toV3(pv.normal), 0);
      v.N = normalizeOr({n.x, n.y, n.z}, {0, 0, 1});
      v.color = {pv.color[0], pv.color[1], pv.color[2], pv.color[3]};
      v.uv = {pv.uv[0], pv.uv[1]};
      o.vertices.push_back(v);
    }
    // World bounds: the mesh's object-space box, its corners transformed.
    if (!po.vertices.empty()) {
      V3 lo = toV3(po.vertices[0].position), hi = lo;
      for (const scene::PlanVertex& pv : po.vertices) {
        const V3 p = toV3(pv.position);
        lo = {std::min(lo.x, p.x), std::min(lo.y, p.y), std::min(lo.z, p.z)};
        hi = {std::max(hi.x, p.x), std::max(hi.y, p.y), std::max(hi.z, p.z)};
      }
      for (int c = 0; c < 8; ++c) {
        const V3 w = o.model.point({(c & 1) ? hi.x : lo.x, (c & 2) ? hi.y : lo.y, (c & 4) ? hi.z : lo.z});
        if (!o.hasBounds) o.worldLo = o.worldHi = w;
        o.worldLo = {std::min(o.worldLo.x, w.x), std::min(o.worldLo.y, w.y), std::min(o.worldLo.z, w.z)};
        o.worldHi = {std::max(o.worldHi.x, w.x), std::max(o.worldHi.y, w.y), std::max(o.worldHi.z, w.z)};
        o.hasBounds = true;
      }
    }
    if (po.indices.empty()) {
      for (uint32_t i = 0; i < po.vertices.size(); ++i) o.indices.push_back(i);
    } else {
      o.indices = po.indices;
    }
    for (size_t s = 0; s < so.material.stages.size() && s < 2; ++s) {
      if (po.textures[s] < 0) continue;
      o.textures.push_back(makeTexture(plan_.textures[size_t(po.textures[s])], so.material.stages[s]));
    }
    objects_.push_back(std::move(o));
  }
}

void Oracle::computeFrame() {
  V3 lo, hi;
  bool valid = false;
  for (const OracleObject& o : objects_) {
    if (!o.hasBounds) continue;
    if (!valid) lo = o.worldLo, hi = o.worldHi;
    lo = {std::min(lo.x, o.worldLo.x), std::min(lo.y, o.worldLo.y), std::min(lo.z, o.worldLo.z)};
    hi = {std::max(hi.x, o.worldHi.x), std::max(hi.y, o.worldHi.y), std::max(hi.z, o.worldHi.z)};
    valid = true;
  }
  const V3 centre = valid ? (lo + hi) * 0.5 : V3{};
  const double radius = valid ? 0.5 * length(hi - lo) : 1.0;
  const scene::Camera& c = scene_.camera;
  const double deg = std::numbers::pi / 180.0;
  eye_ = toV3(c.eye);
  V3 target = toV3(c.target);
  if (c.autoFit && valid) {  // shading.md §1
    eye_ = centre + normalizeOr(toV3(c.eye) - toV3(c.target), {0, 0, 1}) * (radius / std::sin(c.fovyDegrees * deg / 2));
    target = centre;
  }
  const double aspect = double(scene_.image.width) / double(scene_.image.height);
  viewProj_ = perspective(c.fovyDegrees * deg, aspect, c.nearPlane, c.farPlane) * lookAt(eye_, target, toV3(c.up));
  shadows_.resize(scene_.lights.size());
  for (size_t i = 0; i < scene_.lights.size(); ++i) {
    const scene::Light& l = scene_.lights[i];
    if (!l.shadows) continue;
    anyShadows_ = true;
    const V3 lp = toV3(l.position);
    const double delta = length(lp - centre);
    const double fovy = delta > radius ? 2 * std::asin(std::min(radius / delta, 1.0)) : 120 * deg;  // shading.md §5
    const V3 dir = normalizeOr(centre - lp, {0, -1, 0});
    const V3 up = std::fabs(dir.y) > 0.99 ? V3{1, 0, 0} : V3{0, 1, 0};
    shadows_[i].viewProj = perspective(fovy, 1.0, std::max(delta - radius, 0.01), delta + radius) * lookAt(lp, centre, up);
    shadows_[i].size = l.shadowMapSize;
  }
}

void Oracle::renderShadowMap(size_t light) {
  ShadowMap& m = shadows_[light];
  const scene::Light& l = scene_.lights[light];
  Target t;
  t.width = t.height = m.size;
  t.depth.assign(size_t{m.size} * m.size, 1.0);
  for (const OracleObject& o : objects_) {
    // Casters (shading.md §5): opaque, drawing surfaces, castsShadows.
    if (!o.src->castsShadows || o.transparent || o.mode == ShadingMode::Wireframe) continue;
    DrawState ds;
    ds.cull = o.src->cull;
    ds.bias = true;
    ds.biasConstant = l.biasConstant;
    ds.biasClamp = l.biasClamp;
    ds.biasSlope = l.biasSlope;
    Rasterizer r(t, ds);
    for (size_t k = 0; k + 2 < o.indices.size(); k += 3) {
      std::array<V4, 3> c;
      for (size_t j = 0; j < 3; ++j) c[j] = m.viewProj.apply(o.vertices[o.indices[k + j]].P, 1);
      r.triangle(c, {});
    }
  }
  m.depth.resize(t.depth.size());
  for (size_t i = 0; i < t.depth.size(); ++i) m.depth[i] = static_cast<float>(t.depth[i]);  // a D32 map
}

// shading.md §5: nearest, or 2×2 PCF; 1 outside the light's frustum.
double Oracle::visibility(size_t light, V3 P) const {
  if (oracle_.exactShadows) return rayVisibility(light, P);
  const ShadowMap& m = shadows_[light];
  if (m.size == 0) return 1;
  const V4 q = m.viewProj.apply(P, 1);
  if (!(q.w > 0)) return 1;
  const double z = q.z / q.w, u = (q.x / q.w) * 0.5 + 0.5, v = (q.y / q.w) * 0.5 + 0.5;
  if (!(u >= 0 && u <= 1 && v >= 0 && v <= 1)) return 1;
  const auto S = int64_t{m.size};
  const ThresholdMargins& tm = oracle_.margins;
  auto lit = [&](int64_t x, int64_t y) {
    x = std::clamp<int64_t>(x, 0, S - 1);
    y = std::clamp<int64_t>(y, 0, S - 1);
    const double stored = double(m.depth[size_t(y * S + x)]);
    nearThreshold(z, stored, tm.shadowDepth);
    return z <= stored ? 1.0 : 0.0;
  };
  for (double c : {u, v}) {
    nearThreshold(c, 0.0, tm.shadowTexels / double(S));
    nearThreshold(c, 1.0, tm.shadowTexels / double(S));
  }
  if (!scene_.pcf) {
    const double su = u * double(S), sv = v * double(S);
    const auto x = int64_t(std::floor(su)), y = int64_t(std::floor(sv));
    const double here = lit(x, y);
    // Next to a texel edge the lookup may take the neighbour across it.
    if (su - double(x) < tm.shadowTexels && lit(x - 1, y) != here) atThreshold_ = true;
    if (double(x + 1) - su < tm.shadowTexels && lit(x + 1, y) != here) atThreshold_ = true;
    if (sv - double(y) < tm.shadowTexels && lit(x, y - 1) != here) atThreshold_ = true;
    if (double(y + 1) - sv < tm.shadowTexels && lit(x, y + 1) != here) atThreshold_ = true;
    return here;
  }
  const double fu = std::floor(u * double(S) - 0.5), fv = std::floor(v * double(S) - 0.5);
  const double a = u * double(S) - 0.5 - fu, b = v * double(S) - 0.5 - fv;
  const auto i = int64_t(fu), j = int64_t(fv);
  return (1 - a) * (1 - b) * lit(i, j) + a * (1 - b) * lit(i + 1, j) + (1 - a) * b * lit(i, j + 1) + a * b * lit(i + 1, j + 1);
}

// exactShadows: the casters' triangles seen from each shadowing light, in a
// grid over its image plane. A ray from the light through P crosses the
// plane at P's projection, so only the triangles of that cell can hide P.
void Oracle::collectCasters() {
  std::vector<std::array<V3, 3>> tris;
  for (const OracleObject& o : objects_) {
    if (!o.src->castsShadows || o.transparent || o.mode == ShadingMode::Wireframe) continue;
    for (size_t k = 0; k + 2 < o.indices.size(); k += 3) {
      tris.push_back({o.vertices[o.indices[k]].P, o.vertices[o.indices[k + 1]].P, o.vertices[o.indices[k + 2]].P});
    }
  }
  casters_.resize(shadows_.size());
  for (size_t i = 0; i < shadows_.size(); ++i) {
    if (shadows_[i].size == 0) continue;
    CasterGrid& g = casters_[i];
    g.cells.assign(size_t{kCasterGrid} * kCasterGrid, {});
    for (const auto& t : tris) {
      CasterTriangle c{t, {}};
      double lo[2] = {1e300, 1e300}, hi[2] = {-1e300, -1e300};
      bool inFront = true;
      for (size_t k = 0; k < 3; ++k) {
        const V4 q = shadows_[i].viewProj.apply(t[k], 1);
        inFront = inFront && q.w > 0;
        c.ndc[k] = {q.x / q.w, q.y / q.w};
        for (int a = 0; a < 2; ++a) lo[a] = std::min(lo[a], c.ndc[k][size_t(a)]), hi[a] = std::max(hi[a], c.ndc[k][size_t(a)]);
      }
      if (!inFront) continue;  // the light's frustum holds the whole scene (shading.md §5)
      const auto index = uint32_t(g.triangles.size());
      g.triangles.push_back(c);
      const int64_t x0 = cellOf(lo[0]), x1 = cellOf(hi[0]), y0 = cellOf(lo[1]), y1 = cellOf(hi[1]);
      for (int64_t y = y0; y <= y1; ++y)
        for (int64_t x = x0; x <= x1; ++x) g.cells[size_t(y * kCasterGrid + x)].push_back(index);
    }
  }
}

// 1 unless a caster's triangle crosses the segment from P to the light
// (shading.md §5 with an exact, bias-free visibility); hits within 1e-5 of
// P are P's own surface.
double Oracle::rayVisibility(size_t light, V3 P) const {
  const CasterGrid& g = casters_[light];
  const V4 q = shadows_[light].viewProj.apply(P, 1);
  if (!(q.w > 0)) return 1;
  const double px = q.x / q.w, py = q.y / q.w;
  if (!(std::fabs(px) <= 1 && std::fabs(py) <= 1)) return 1;
  const V3 L = toV3(scene_.lights[light].position);
  const double toP = length(P - L);
  for (uint32_t index : g.cells[size_t(cellOf(py) * kCasterGrid + cellOf(px))]) {
    const CasterTriangle& c = g.triangles[index];
    auto side = [&](size_t a, size_t b) {
      return (c.ndc[b][0] - c.ndc[a][0]) * (py - c.ndc[a][1]) - (c.ndc[b][1] - c.ndc[a][1]) * (px - c.ndc[a][0]);
    };
    const double s0 = side(0, 1), s1 = side(1, 2), s2 = side(2, 0);
    if (!((s0 >= 0 && s1 >= 0 && s2 >= 0) || (s0 <= 0 && s1 <= 0 && s2 <= 0))) continue;
    const V3 n = cross(c.world[1] - c.world[0], c.world[2] - c.world[0]);
    const double den = dot(n, P - L);
    if (den == 0) continue;
    const double t = dot(n, c.world[0] - L) / den;  // along the ray from the light: 1 at P
    if (t > 0 && (1 - t) * toP > 1e-5) return 0;
  }
  return 1;
}

Surface Oracle::surfaceOf(const OracleObject& o, const std::array<double, 4>& vc) const {
  const scene::Material& m = o.src->material;
  Surface s{toV3(m.emission), toV3(m.ambient), toV3(m.diffuse), toV3(m.specular), m.alpha, m.shininess};
  if (m.vertexColors) {  // shading.md §2
    const V3 c{vc[0], vc[1], vc[2]};
    s.ambient = s.ambient * c;
    s.diffuse = s.diffuse * c;
    s.alpha *= vc[3];
  }
  return s;
}

// One light's att·Ci∘Cd·max(N·L, 0) and att·Ci∘Cs·max(R·V, 0)^ns (shading.md §2).
Lit Oracle::lightTerm(size_t light, V3 P, V3 N, const Surface& s) const {
  const scene::Light& l = scene_.lights[light];
  const V3 V = normalizeOr(eye_ - P, N);
  const V3 toLight = toV3(l.position) - P;
  const double d = length(toLight);
  const V3 L = normalizeOr(toLight, N);
  const double den = l.attenuation.x + l.attenuation.y * d + l.attenuation.z * d * d;
  const double att = den > 0 ? 1 / den : 0;
  const double nl = dot(N, L);
  const double rv = dot(N * (2 * nl) - L, V);
  const double spec = rv > 0 ? std::pow(rv, s.shininess) : 0;
  const V3 c = toV3(l.color) * att;
  return {c * s.diffuse * std::max(nl, 0.0), c * s.specular * spec};
}

// shading.md §2. onlyUnshadowed: the lights without shadows only (Gouraud's
// per-vertex part with shadowing lights).
Lit Oracle::lighting(V3 P, V3 N, const Surface& s, bool onlyUnshadowed) const {
  Lit r{s.emission + s.ambient * toV3(scene_.ambient), {}};
  for (size_t i = 0; i < scene_.lights.size(); ++i) {
    const bool shadows = scene_.lights[i].shadows;
    if (onlyUnshadowed && shadows) continue;
    const double vis = shadows ? visibility(i, P) : 1;
    const Lit t = lightTerm(i, P, N, s);
    r.base += t.base * vis;
    r.specular += t.specular * vis;
  }
  return r;
}

// shading.md §3's cel terms (before the edge factor).
Lit Oracle::cel(V3 P, V3 N, const Surface& s) const {
  const V3 V = normalizeOr(eye_ - P, N);
  Lit r;
  for (size_t i = 0; i < scene_.lights.size(); ++i) {
    const scene::Light& l = scene_.lights[i];
    const V3 L = normalizeOr(toV3(l.position) - P, N);
    const double dif = std::max(dot(N, L), 0.0);
    const double rv = dot(N * (2 * dot(N, L)) - L, V);
    const double spec = (dif <= 0 || rv <= 0) ? 0 : std::pow(rv, s.shininess);
    nearThreshold(dif, 0.5, oracle_.margins.cel);
    if (dif > 0 && rv > 0) nearThreshold(rv, std::pow(0.7, 1.0 / s.shininess), oracle_.margins.cel);  // spec < 0.7
    const double vis = l.shadows ? visibility(i, P) : 1;
    r.base += toV3(l.color) * s.diffuse * ((dif < 0.5 ? 0.3 : 0.7) * vis);
    r.specular += toV3(l.color) * s.specular * ((spec < 0.7 ? 0.0 : 1.0) * vis);
  }
  nearThreshold(std::max(dot(V, N), 0.0), 0.3, oracle_.margins.cel);
  const double edge = std::max(dot(V, N), 0.0) < 0.3 ? 0 : 1;
  return {r.base * edge, r.specular * edge};
}

// The interpolated normal, or the face normal turned towards the eye.
V3 Oracle::shadingNormal(const OracleObject& o, uint32_t tri, V3 P, V3 n) const {
  const V3 p0 = o.vertices[o.indices[tri]].P, p1 = o.vertices[o.indices[tri + 1]].P, p2 = o.vertices[o.indices[tri + 2]].P;
  V3 face = normalizeOr(cross(p1 - p0, p2 - p0), {0, 0, 1});
  if (dot(face, eye_ - P) < 0) face = -face;
  return normalizeOr(n, face);
}

namespace {

LaneColor split(const Lit& l, double alpha) { return {clamp01(l.base + l.specular), clamp01(l.base), alpha}; }

// shading.md §6, §4: the stages on B, alpha times each texel's alpha; an
// unlit object's first stage gives B = T.
std::array<Texel, 4> applyStages(const std::vector<Texture>& textures, bool unlit, const std::array<LaneColor, 4>& lanes,
                                 const std::array<std::array<double, 2>, 4>& st) {
  std::array<Texel, 4> out;
  std::array<V3, 4> B;
  std::array<double, 4> alpha;
  for (size_t l = 0; l < 4; ++l) B[l] = lanes[l].B, alpha[l] = lanes[l].alpha;
  bool first = unlit;
  bool any = false;
  for (const Texture& t : textures) {
    if (t.mode == 0) continue;
    const int mode = first ? 1 : t.mode;
    first = false;
    any = true;
    const std::array<Texel, 4> T = sampleQuad(t, st);
    for (size_t l = 0; l < 4; ++l) {
      const V3 trgb{T[l][0], T[l][1], T[l][2]};
      if (mode == 1) B[l] = trgb;
      else if (mode == 2) B[l] = B[l] * trgb;
      else if (mode == 3) B[l] = B[l] + trgb;
      else if (mode == 4) B[l] = B[l] + (trgb - B[l]) * T[l][3];
      alpha[l] *= T[l][3];
    }
  }
  for (size_t l = 0; l < 4; ++l) {
    const V3 c = any ? clamp01(B[l] + (lanes[l].C - lanes[l].B)) : lanes[l].C;
    out[l] = {c.x, c.y, c.z, clamp01(alpha[l])};
  }
  return out;
}

}  // namespace

// What flat and Gouraud light once per triangle, not per pixel: the face's
// C and B; each corner's C, B and alpha, and with shadowing lights its
// unshadowed part and each shadowing light's terms (shading.md §3).
TriangleLighting Oracle::triangleLighting(const OracleObject& o, uint32_t tri) const {
  const OracleVertex* v[3] = {&o.vertices[o.indices[tri]], &o.vertices[o.indices[tri + 1]], &o.vertices[o.indices[tri + 2]]};
  TriangleLighting t;
  if (o.mode == ShadingMode::Flat) {
    const V3 c = (v[0]->P + v[1]->P + v[2]->P) * (1.0 / 3.0);
    const V3 n = normalizeOr(cross(v[1]->P - v[0]->P, v[2]->P - v[0]->P), {0, 0, 1});
    const Surface s = surfaceOf(o, v[0]->color);
    atThreshold_ = false;
    t.face = split(lighting(c, n, s), s.alpha);
    t.atThreshold = atThreshold_;
  }
  if (o.mode != ShadingMode::Gouraud) return t;
  t.direct.resize(scene_.lights.size());
  for (size_t k = 0; k < 3; ++k) {
    const Surface s = surfaceOf(o, v[k]->color);
    if (!anyShadows_) t.vertex[k] = split(lighting(v[k]->P, v[k]->N, s), s.alpha);
    else t.unshadowed[k] = lighting(v[k]->P, v[k]->N, s, true);
    t.vertex[k].alpha = s.alpha;
    for (size_t i = 0; i < scene_.lights.size() && anyShadows_; ++i) {
      if (scene_.lights[i].shadows) t.direct[i][k] = lightTerm(i, v[k]->P, v[k]->N, s);
    }
  }
  return t;
}

void Oracle::nearThreshold(double value, double threshold, double margin) const {
  if (std::fabs(value - threshold) <= margin) atThreshold_ = true;
}

ShadedQuad Oracle::shadeQuad(const OracleObject& o, uint32_t tri, const TriangleLighting& t, const Quad& q) const {
  const OracleVertex* v[3] = {&o.vertices[o.indices[tri]], &o.vertices[o.indices[tri + 1]], &o.vertices[o.indices[tri + 2]]};
  std::array<LaneColor, 4> lanes;
  std::array<std::array<double, 2>, 4> st;
  std::array<bool, 4> atThreshold{};
  for (size_t l = 0; l < 4; ++l) {
    const auto& lam = q.lambda[l];
    atThreshold_ = t.atThreshold;
    st[l] = {interp(lam, v[0]->uv[0], v[1]->uv[0], v[2]->uv[0]), 1 - interp(lam, v[0]->uv[1], v[1]->uv[1], v[2]->uv[1])};
    const V3 P = interp(lam, v[0]->P, v[1]->P, v[2]->P);
    std::array<double, 4> vc;
    for (size_t c = 0; c < 4; ++c) vc[c] = interp(lam, v[0]->color[c], v[1]->color[c], v[2]->color[c]);
    switch (o.mode) {
      case ShadingMode::Constant: {
        const Surface s = surfaceOf(o, v[0]->color);  // the provoking vertex
        lanes[l] = split({s.diffuse, {}}, s.alpha);
        break;
      }
      case ShadingMode::Flat: lanes[l] = t.face; break;
      case ShadingMode::Gouraud: {
        LaneColor sum{{}, {}, 0.0};
        Lit shadowed{};
        for (size_t k = 0; k < 3; ++k) {
          if (!anyShadows_) {  // clamped at each vertex, then interpolated (shading.md §3)
            sum.C += t.vertex[k].C * lam[k];
            sum.B += t.vertex[k].B * lam[k];
          } else {
            shadowed.base += t.unshadowed[k].base * lam[k];
            shadowed.specular += t.unshadowed[k].specular * lam[k];
          }
          sum.alpha += t.vertex[k].alpha * lam[k];
        }
        if (anyShadows_) {
          // The shadowing lights' terms, interpolated from the vertices and weighted by vis at P.
          for (size_t i = 0; i < scene_.lights.size(); ++i) {
            if (!scene_.lights[i].shadows) continue;
            const double vis = visibility(i, P);
            for (size_t k = 0; k < 3; ++k) {
              shadowed.base += t.direct[i][k].base * (lam[k] * vis);
              shadowed.specular += t.direct[i][k].specular * (lam[k] * vis);
            }
          }
          sum = split(shadowed, sum.alpha);
        }
        lanes[l] = sum;
        break;
      }
      case ShadingMode::Phong:
      case ShadingMode::Cel: {
        const Surface s = surfaceOf(o, vc);
        const V3 N = shadingNormal(o, tri, P, interp(lam, v[0]->N, v[1]->N, v[2]->N));
        lanes[l] = split(o.mode == ShadingMode::Phong ? lighting(P, N, s) : cel(P, N, s), s.alpha);
        break;
      }
      default: throw Failed("oracle: unsupported mode");
    }
    atThreshold[l] = atThreshold_;
  }
  ShadedQuad out{applyStages(o.textures, o.mode == ShadingMode::Constant, lanes, st), atThreshold};
  return out;
}

void Oracle::drawObject(Target& t, const OracleObject& o, const M4& viewProj) {
  DrawState ds;
  ds.cull = o.src->cull;
  ds.blend = o.transparent;
  ds.depthTest = o.src->depthTest;
  ds.depthWrite = o.src->depthWrite && !o.transparent;
  Rasterizer r(t, ds);
  for (size_t k = 0; k + 2 < o.indices.size(); k += 3) {
    std::array<V4, 3> c;
    for (size_t j = 0; j < 3; ++j) c[j] = viewProj.apply(o.vertices[o.indices[k + j]].P, 1);
    const TriangleLighting lit = triangleLighting(o, uint32_t(k));
    r.triangle(c, [&](const Quad& q) { return shadeQuad(o, uint32_t(k), lit, q); });
  }
}

ReferenceOutput Oracle::run() {
  if (plan_.depthFormat != VK_FORMAT_D32_SFLOAT) throw Failed("oracle: only D32_SFLOAT main passes are covered");
  addObjects();
  computeFrame();
  if (oracle_.exactShadows) collectCasters();
  for (size_t i = 0; i < shadows_.size(); ++i) {
    if (shadows_[i].size && !oracle_.exactShadows) renderShadowMap(i);
  }
  Target t;
  t.width = scene_.image.width;
  t.height = scene_.image.height;
  t.format = plan_.image.format;
  const size_t n = size_t{t.width} * t.height;
  t.depth.assign(n, 1.0);
  t.covered.assign(n, 0);
  if (oracle_.thresholdPixels) t.atThreshold.assign(n, 0);
  t.color.resize(n * 4);
  const Vec4<float>& clear = scene_.image.clear;
  for (size_t i = 0; i < n; ++i) {
    for (size_t c = 0; c < 4; ++c) t.color[i * 4 + c] = rules::storedValue(t.format, clear[int(c)], c == 3);
  }
  // Opaque objects in scene order, then transparent ones back to front (shading.md §4).
  std::vector<size_t> transparent;
  for (size_t k = 0; k < objects_.size(); ++k) {
    if (objects_[k].transparent) transparent.push_back(k);
    else drawObject(t, objects_[k], viewProj_);
  }
  auto distance = [&](size_t k) { return length((objects_[k].worldLo + objects_[k].worldHi) * 0.5 - eye_); };
  std::stable_sort(transparent.begin(), transparent.end(), [&](size_t a, size_t b) { return distance(a) > distance(b); });
  for (size_t k : transparent) drawObject(t, objects_[k], viewProj_);
  ReferenceOutput out;
  out.ok = true;
  out.width = t.width;
  out.height = t.height;
  out.color = std::move(t.color);
  out.depth = std::move(t.depth);
  out.covered = std::move(t.covered);
  out.atThreshold = std::move(t.atThreshold);
  return out;
}

ReferenceOutput renderOracle(const scene::Scene& scene, const scene::FramePlan& plan, const scene::RenderOptions& options,
                             const OracleOptions& oracle) {
  try {
    return Oracle(scene, plan, options, oracle).run();
  } catch (const std::exception& e) {
    ReferenceOutput out;
    out.error = e.what();
    return out;
  }
}

std::vector<uint8_t> thresholdPixels(const scene::Scene& scene, const scene::FramePlan& plan, const scene::RenderOptions& options) {
  if (scene.objects.empty() || plan.passes.empty()) return {};
  OracleOptions o;
  o.thresholdPixels = true;
  ReferenceOutput r = renderOracle(scene, plan, options, o);
  return r.ok ? std::move(r.atThreshold) : std::vector<uint8_t>{};
}

}  // namespace softvk::conformance
