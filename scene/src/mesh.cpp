// Mesh utilities and procedural meshes.
#include "softvk/scene/mesh.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace softvk::scene {

float Bounds::largestSide() const {
  const Vec3<float> e = hi - lo;
  return std::max({e.x, e.y, e.z});
}

Bounds Mesh::bounds() const {
  Bounds b;
  for (const Vec3<float>& p : positions) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    if (!b.valid) {
      b.lo = b.hi = p;
      b.valid = true;
      continue;
    }
    b.lo = min(b.lo, p);
    b.hi = max(b.hi, p);
  }
  return b;
}

void computeNormals(Mesh& m) {
  std::vector<Vec3<double>> acc(m.positions.size(), Vec3<double>(0.0));
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    const uint32_t a = m.indices[t], b = m.indices[t + 1], c = m.indices[t + 2];
    const Vec3<double> pa(m.positions[a]), pb(m.positions[b]), pc(m.positions[c]);
    const Vec3<double> n = cross(pb - pa, pc - pa);  // length = twice the area
    if (!std::isfinite(n.x) || !std::isfinite(n.y) || !std::isfinite(n.z)) continue;
    acc[a] += n;
    acc[b] += n;
    acc[c] += n;
  }
  m.normals.resize(m.positions.size());
  for (size_t i = 0; i < acc.size(); ++i) {
    m.normals[i] = Vec3<float>(normalize_or(acc[i], Vec3<double>(0.0, 0.0, 1.0)));
  }
}

void generateTexcoords(Mesh& m, TexGen gen, int axis) {
  const Bounds b = m.bounds();
  const Vec3<float> c = b.valid ? b.center() : Vec3<float>(0.0f);
  const Vec3<float> ext = b.valid ? b.hi - b.lo : Vec3<float>(1.0f);
  m.texcoords.resize(m.positions.size());
  constexpr float kTwoPi = 2.0f * std::numbers::pi_v<float>;
  for (size_t i = 0; i < m.positions.size(); ++i) {
    const Vec3<float> p = m.positions[i] - c;
    Vec2<float> uv{0, 0};
    if (gen == TexGen::Planar) {
      const float comps[3] = {p.x, p.y, p.z}, sizes[3] = {ext.x, ext.y, ext.z};
      const int a = (axis + 1) % 3, bb = (axis + 2) % 3;
      const int ua = axis == 1 ? 0 : a, va = axis == 1 ? 2 : bb;
      uv = {sizes[ua] > 0 ? comps[ua] / sizes[ua] + 0.5f : 0.5f, sizes[va] > 0 ? comps[va] / sizes[va] + 0.5f : 0.5f};
    } else {
      const float len = length(p);
      uv.x = 0.5f + std::atan2(p.z, p.x) / kTwoPi;
      if (gen == TexGen::Spherical) {
        uv.y = len > 0 ? 0.5f + std::asin(std::clamp(p.y / len, -1.0f, 1.0f)) / std::numbers::pi_v<float> : 0.5f;
      } else {
        uv.y = ext.y > 0 ? (m.positions[i].y - b.lo.y) / ext.y : 0.5f;
      }
    }
    m.texcoords[i] = uv;
  }
}

void unitFit(Mesh& m) {
  const Bounds b = m.bounds();
  if (!b.valid) return;
  // In double: a mesh spanning ±3.4e38 overflows a float's width, and one
  // 1e-45 wide a float's reciprocal.
  auto axis = [](const Vec3<float>& v, int k) { return double(k == 0 ? v.x : k == 1 ? v.y : v.z); };
  double c[3], e = 0;
  for (int k = 0; k < 3; ++k) {
    c[k] = 0.5 * axis(b.lo, k) + 0.5 * axis(b.hi, k);
    e = std::max(e, axis(b.hi, k) - axis(b.lo, k));
  }
  const double inv = e > 0 ? 1.0 / e : 1.0;
  for (Vec3<float>& p : m.positions) {
    p = {static_cast<float>((double(p.x) - c[0]) * inv), static_cast<float>((double(p.y) - c[1]) * inv),
         static_cast<float>((double(p.z) - c[2]) * inv)};
  }
}

namespace {
constexpr float kPi = std::numbers::pi_v<float>;

// A (u, v) grid of (rows+1)·(cols+1) vertices from f(u, v) -> (position, normal),
// triangulated counter-clockwise when f's u×v tangent points outward.
template <class F>
Mesh grid(uint32_t cols, uint32_t rows, F f, const StopRequested& stop) {
  Mesh m;
  const size_t vertices = (size_t{rows} + 1) * (size_t{cols} + 1);
  m.positions.reserve(vertices);
  m.normals.reserve(vertices);
  m.texcoords.reserve(vertices);
  m.indices.reserve(size_t{rows} * cols * 6);
  for (uint32_t j = 0; j <= rows; ++j) {
    if (stop && stop()) return {};
    for (uint32_t i = 0; i <= cols; ++i) {
      const float u = static_cast<float>(i) / static_cast<float>(cols), v = static_cast<float>(j) / static_cast<float>(rows);
      const auto [p, n] = f(u, v);
      m.positions.push_back(p);
      m.normals.push_back(n);
      m.texcoords.push_back({u, v});
    }
  }
  for (uint32_t j = 0; j < rows; ++j) {
    if (stop && stop()) return {};
    for (uint32_t i = 0; i < cols; ++i) {
      const uint32_t a = j * (cols + 1) + i, b = a + 1, c = a + cols + 1, d = c + 1;
      m.indices.insert(m.indices.end(), {a, b, d, a, d, c});
    }
  }
  return m;
}

// Drops triangles with a repeated vertex position (sphere poles).
void dropDegenerate(Mesh& m, const StopRequested& stop) {
  std::vector<uint32_t> kept;
  kept.reserve(m.indices.size());
  for (size_t t = 0; t + 2 < m.indices.size(); t += 3) {
    if ((t & 0x3ffff) == 0 && stop && stop()) {
      m = {};
      return;
    }
    const Vec3<float>& a = m.positions[m.indices[t]];
    const Vec3<float>& b = m.positions[m.indices[t + 1]];
    const Vec3<float>& c = m.positions[m.indices[t + 2]];
    const Vec3<float> n = cross(b - a, c - a);
    if (dot(n, n) > 0.0f) kept.insert(kept.end(), {m.indices[t], m.indices[t + 1], m.indices[t + 2]});
  }
  m.indices = std::move(kept);
}
}  // namespace

Mesh makeSphere(float r, uint32_t slices, uint32_t stacks, const StopRequested& stop) {
  slices = std::max(slices, 3u);
  stacks = std::max(stacks, 2u);
  // u runs around (longitude), v from the north pole to the south pole.
  Mesh m = grid(slices, stacks, [&](float u, float v) {
    const float theta = u * 2.0f * kPi, phi = v * kPi;
    // Exact poles: float sin(pi) is not 0, which would make a tiny inverted ring.
    const float sp = (v <= 0.0f || v >= 1.0f) ? 0.0f : std::sin(phi), cp = v <= 0.0f ? 1.0f : v >= 1.0f ? -1.0f : std::cos(phi);
    const Vec3<float> n{sp * std::cos(theta), cp, sp * std::sin(theta)};
    return std::pair{n * r, n};
  }, stop);
  dropDegenerate(m, stop);
  return m;
}

Mesh makeTorus(float R, float r, uint32_t majorSegments, uint32_t minorSegments, const StopRequested& stop) {
  majorSegments = std::max(majorSegments, 3u);
  minorSegments = std::max(minorSegments, 3u);
  return grid(majorSegments, minorSegments, [&](float u, float v) {
    const float a = u * 2.0f * kPi, b = v * 2.0f * kPi;
    const Vec3<float> ring{std::cos(a), 0.0f, -std::sin(a)};
    const Vec3<float> n = ring * std::cos(b) + Vec3<float>(0.0f, std::sin(b), 0.0f);
    return std::pair{ring * R + n * r, n};
  }, stop);
}

Mesh makePlane(float width, float depth, uint32_t divisions, const StopRequested& stop) {
  divisions = std::max(divisions, 1u);
  return grid(divisions, divisions, [&](float u, float v) {
    return std::pair{Vec3<float>{(u - 0.5f) * width, 0.0f, (0.5f - v) * depth}, Vec3<float>{0.0f, 1.0f, 0.0f}};
  }, stop);
}

Mesh makeCube(float size) {
  Mesh m;
  const float h = size * 0.5f;
  // Per face: normal and two axes (u, v) with u×v = normal.
  const Vec3<float> faces[6][3] = {{{1, 0, 0}, {0, 0, -1}, {0, 1, 0}},  {{-1, 0, 0}, {0, 0, 1}, {0, 1, 0}},
                                   {{0, 1, 0}, {1, 0, 0}, {0, 0, -1}},  {{0, -1, 0}, {1, 0, 0}, {0, 0, 1}},
                                   {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},   {{0, 0, -1}, {-1, 0, 0}, {0, 1, 0}}};
  for (const auto& f : faces) {
    const auto base = static_cast<uint32_t>(m.positions.size());
    for (int k = 0; k < 4; ++k) {
      const float su = (k == 1 || k == 2) ? 1.0f : -1.0f, sv = (k >= 2) ? 1.0f : -1.0f;
      m.positions.push_back((f[0] + f[1] * su + f[2] * sv) * h);
      m.normals.push_back(f[0]);
      m.texcoords.push_back({(su + 1) * 0.5f, (sv + 1) * 0.5f});
    }
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
  }
  return m;
}

Mesh makeCylinder(float r, float height, uint32_t slices, const StopRequested& stop) {
  slices = std::max(slices, 3u);
  Mesh m = grid(slices, 1, [&](float u, float v) {
    const float a = u * 2.0f * kPi;
    const Vec3<float> n{std::cos(a), 0.0f, -std::sin(a)};
    return std::pair{n * r + Vec3<float>(0.0f, (v - 0.5f) * height, 0.0f), n};
  }, stop);
  if (m.positions.empty()) return m;
  for (int cap = 0; cap < 2; ++cap) {  // top (+y) and bottom (-y)
    const float y = cap == 0 ? height * 0.5f : -height * 0.5f;
    const Vec3<float> n{0.0f, cap == 0 ? 1.0f : -1.0f, 0.0f};
    const auto centre = static_cast<uint32_t>(m.positions.size());
    m.positions.push_back({0.0f, y, 0.0f});
    m.normals.push_back(n);
    m.texcoords.push_back({0.5f, 0.5f});
    for (uint32_t i = 0; i <= slices; ++i) {
      const float a = static_cast<float>(i) / static_cast<float>(slices) * 2.0f * kPi;
      m.positions.push_back({r * std::cos(a), y, -r * std::sin(a)});
      m.normals.push_back(n);
      m.texcoords.push_back({0.5f + 0.5f * std::cos(a), 0.5f + 0.5f * std::sin(a)});
    }
    for (uint32_t i = 0; i < slices; ++i) {
      const uint32_t a = centre + 1 + i, b = a + 1;
      if (cap == 0) m.indices.insert(m.indices.end(), {centre, a, b});
      else m.indices.insert(m.indices.end(), {centre, b, a});
    }
  }
  return m;
}

}  // namespace softvk::scene
