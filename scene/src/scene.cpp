// Scene helpers: matrices, mode names, the demo scene and the bare-mesh scene.
#include <cmath>
#include <numbers>

#include "softvk/scene/scene.hpp"
#include "softvk/scene/shader_pairs.hpp"

namespace softvk::scene {

namespace {
float radians(float deg) { return deg * std::numbers::pi_v<float> / 180.0f; }
}  // namespace

const char* shadingModeName(ShadingMode m) {
  for (const ShadingModeInfo& i : kShadingModes) {
    if (i.mode == m) return i.name;
  }
  return "?";
}

std::optional<ShadingMode> parseShadingMode(const std::string& name) {
  for (const ShadingModeInfo& i : kShadingModes) {
    if (name == i.name) return i.mode;
  }
  return std::nullopt;
}

Mat4<float> Transform::matrix() const {
  const float rx = radians(rotateDegrees.x), ry = radians(rotateDegrees.y), rz = radians(rotateDegrees.z);
  Mat4<float> S = Mat4<float>::identity(), X = S, Y = S, Z = S, T = S;
  S.set(0, 0, scale.x);
  S.set(1, 1, scale.y);
  S.set(2, 2, scale.z);
  X.set(1, 1, std::cos(rx)); X.set(1, 2, -std::sin(rx)); X.set(2, 1, std::sin(rx)); X.set(2, 2, std::cos(rx));
  Y.set(0, 0, std::cos(ry)); Y.set(0, 2, std::sin(ry)); Y.set(2, 0, -std::sin(ry)); Y.set(2, 2, std::cos(ry));
  Z.set(0, 0, std::cos(rz)); Z.set(0, 1, -std::sin(rz)); Z.set(1, 0, std::sin(rz)); Z.set(1, 1, std::cos(rz));
  T.set(0, 3, translate.x);
  T.set(1, 3, translate.y);
  T.set(2, 3, translate.z);
  return T * (Z * (Y * (X * S)));
}

Mat4<float> lookAt(const Vec3<float>& eye, const Vec3<float>& target, const Vec3<float>& up) {
  const Vec3<float> f = normalize(target - eye);
  const Vec3<float> s = normalize(cross(f, up));
  const Vec3<float> u = cross(s, f);
  Mat4<float> m = Mat4<float>::identity();
  const Vec3<float> rows[3] = {s, u, -f};
  for (int r = 0; r < 3; ++r) {
    m.set(r, 0, rows[r].x);
    m.set(r, 1, rows[r].y);
    m.set(r, 2, rows[r].z);
  }
  m.set(0, 3, -dot(s, eye));
  m.set(1, 3, -dot(u, eye));
  m.set(2, 3, dot(f, eye));
  return m;
}

Mat4<float> perspective(float fovy, float aspect, float n, float F) {
  const float g = 1.0f / std::tan(fovy / 2.0f);
  Mat4<float> m;
  m.set(0, 0, g / aspect);
  m.set(1, 1, -g);
  m.set(2, 2, F / (n - F));
  m.set(2, 3, n * F / (n - F));
  m.set(3, 2, -1.0f);
  return m;
}

Mat4<float> normalMatrix(const Mat4<float>& model) {
  double a[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) a[r][c] = model.at(r, c);
  }
  // Cofactors: inverse-transpose = cofactor matrix / determinant.
  double cof[3][3];
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) {
      const int r1 = (r + 1) % 3, r2 = (r + 2) % 3, c1 = (c + 1) % 3, c2 = (c + 2) % 3;
      cof[r][c] = a[r1][c1] * a[r2][c2] - a[r1][c2] * a[r2][c1];
    }
  }
  const double det = a[0][0] * cof[0][0] + a[0][1] * cof[0][1] + a[0][2] * cof[0][2];
  Mat4<float> m = Mat4<float>::identity();
  const double inv = det != 0.0 ? 1.0 / det : 0.0;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) m.set(r, c, static_cast<float>(cof[r][c] * inv));
  }
  return m;
}

Scene demoScene() {
  Scene s;
  s.image = {1024, 768, VK_FORMAT_R8G8B8A8_UNORM, {0.55f, 0.7f, 0.85f, 1.0f}};
  s.camera.eye = {0.0f, 2.6f, 6.2f};
  s.camera.target = {0.0f, 0.6f, 0.0f};
  s.ambient = {0.25f, 0.25f, 0.3f};
  s.pcf = true;
  Light key;
  key.position = {3.5f, 6.5f, 3.0f};
  key.color = {0.9f, 0.85f, 0.8f};
  key.shadows = true;
  Light fill;
  fill.position = {-5.0f, 3.0f, 2.0f};
  fill.color = {0.25f, 0.3f, 0.4f};
  s.lights = {key, fill};

  Object floor;
  floor.name = "floor";
  floor.mesh.generator = "plane";
  floor.mesh.size = 10.0f;
  floor.material.diffuse = {0.9f, 0.9f, 0.9f};
  TextureStage checker;
  checker.procedural = "checker";
  checker.colorA = {0.85f, 0.85f, 0.8f};
  checker.colorB = {0.25f, 0.3f, 0.35f};
  checker.checkerSize = 32;
  checker.checkerTiles = 8;
  checker.mode = 2;
  floor.material.stages = {checker};
  floor.mode = ShadingMode::Phong;
  floor.castsShadows = false;

  Object sphere;
  sphere.name = "sphere";
  sphere.mesh.generator = "sphere";
  sphere.mesh.radius = 0.8f;
  sphere.transform.translate = {-1.3f, 0.8f, 0.2f};
  sphere.material.diffuse = {0.8f, 0.15f, 0.1f};
  sphere.material.specular = {0.9f, 0.9f, 0.9f};
  sphere.material.shininess = 60.0f;

  Object torus;
  torus.name = "torus";
  torus.mesh.generator = "torus";
  torus.mesh.radius = 0.6f;
  torus.mesh.minorRadius = 0.25f;
  torus.transform.translate = {1.3f, 0.85f, 0.6f};
  torus.transform.rotateDegrees = {60.0f, 20.0f, 0.0f};
  torus.material.diffuse = {0.2f, 0.75f, 0.3f};
  torus.material.specular = {1.0f, 1.0f, 1.0f};
  torus.material.shininess = 20.0f;
  torus.mode = ShadingMode::Cel;

  Object cylinder;
  cylinder.name = "cylinder";
  cylinder.mesh.generator = "cylinder";
  cylinder.mesh.radius = 0.35f;
  cylinder.mesh.height = 1.6f;
  cylinder.transform.translate = {0.1f, 0.8f, -1.6f};
  cylinder.material.diffuse = {0.85f, 0.7f, 0.2f};
  cylinder.material.specular = {0.5f, 0.5f, 0.5f};
  cylinder.mode = ShadingMode::Gouraud;

  Object glass;
  glass.name = "glass cube";
  glass.mesh.generator = "cube";
  glass.mesh.size = 1.0f;
  glass.transform.translate = {0.2f, 0.5f, 1.6f};
  glass.transform.rotateDegrees = {0.0f, 35.0f, 0.0f};
  glass.material.diffuse = {0.3f, 0.5f, 1.0f};
  glass.material.specular = {0.6f, 0.6f, 0.6f};
  glass.material.alpha = 0.45f;
  glass.castsShadows = false;

  s.objects = {floor, sphere, torus, cylinder, glass};
  return s;
}

Scene meshScene(const std::string& plyPath, ShadingMode mode) {
  Scene s;
  s.image = {800, 800, VK_FORMAT_R8G8B8A8_UNORM, {0.1f, 0.1f, 0.12f, 1.0f}};
  s.camera.eye = {0.0f, 0.0f, 1.6f};
  s.camera.target = {0.0f, 0.0f, 0.0f};
  s.camera.nearPlane = 0.05f;
  s.camera.farPlane = 10.0f;
  Light light;
  light.position = {1.5f, 2.0f, 2.5f};
  s.lights = {light};
  Object o;
  o.name = plyPath;
  o.mesh.file = plyPath;
  o.mesh.unitFit = true;
  o.mode = mode;
  o.material.specular = {0.4f, 0.4f, 0.4f};
  o.material.diffuse = {0.8f, 0.75f, 0.7f};
  o.material.ambient = {0.2f, 0.2f, 0.2f};
  s.objects = {o};
  return s;
}

}  // namespace softvk::scene
