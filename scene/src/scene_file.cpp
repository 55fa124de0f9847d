// Scene file parser (docs/scene-format.md): JSON to Scene, with errors that
// name the field path.
#include "softvk/scene/files.hpp"
#include "softvk/scene/scene_file.hpp"
#include "softvk/pipeline/format.hpp"
#include "softvk/scene/shader_pairs.hpp"

#include <cfloat>
#include <cmath>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace softvk::scene {
namespace {

using nlohmann::json;

struct ParseError {
  std::string message;
};

std::string describe(const json& j) {
  std::string s = j.dump();
  return s.size() > 40 ? s.substr(0, 40) + "..." : s;
}

[[noreturn]] void fail(const std::string& path, const std::string& what) { throw ParseError{path + ": " + what}; }

std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }

// An object whose keys must all be among `allowed`.
void checkObject(const json& j, const std::string& path, std::initializer_list<const char*> allowed) {
  if (!j.is_object()) fail(path.empty() ? "(top level)" : path, "expected an object, got " + describe(j));
  for (const auto& [key, value] : j.items()) {
    bool known = false;
    for (const char* a : allowed) known = known || key == a;
    if (!known) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      fail(join(path, key), "unknown field (expected one of: " + list + ")");
    }
  }
}

float number(const json& j, const std::string& path, float lo = -INFINITY, float hi = INFINITY) {
  if (!j.is_number()) fail(path, "expected a number, got " + describe(j));
  const double v = j.get<double>();
  if (std::isfinite(v) && std::fabs(v) > double(FLT_MAX)) {
    fail(path, describe(j) + " is beyond the range of a 32-bit float (about 3.4e38)");
  }
  if (!std::isfinite(v) || v < lo || v > hi) {
    std::ostringstream range;
    range << "expected a number in [" << lo << ", " << hi << "], got " << describe(j);
    fail(path, range.str());
  }
  return static_cast<float>(v);
}

uint32_t integer(const json& j, const std::string& path, uint32_t lo, uint32_t hi) {
  if (!j.is_number_integer() || j.get<int64_t>() < lo || j.get<int64_t>() > hi) {
    fail(path, "expected an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "], got " + describe(j));
  }
  return static_cast<uint32_t>(j.get<int64_t>());
}

bool boolean(const json& j, const std::string& path) {
  if (!j.is_boolean()) fail(path, "expected true or false, got " + describe(j));
  return j.get<bool>();
}

std::string string(const json& j, const std::string& path) {
  if (!j.is_string()) fail(path, "expected a string, got " + describe(j));
  return j.get<std::string>();
}

Vec3<float> vec3(const json& j, const std::string& path, float lo = -INFINITY, float hi = INFINITY) {
  if (!j.is_array() || j.size() != 3) fail(path, "expected an array of 3 numbers, got " + describe(j));
  return {number(j[0], path + "[0]", lo, hi), number(j[1], path + "[1]", lo, hi), number(j[2], path + "[2]", lo, hi)};
}

Vec4<float> vec4(const json& j, const std::string& path, float lo, float hi) {
  if (!j.is_array() || j.size() != 4) fail(path, "expected an array of 4 numbers, got " + describe(j));
  return {number(j[0], path + "[0]", lo, hi), number(j[1], path + "[1]", lo, hi), number(j[2], path + "[2]", lo, hi),
          number(j[3], path + "[3]", lo, hi)};
}

template <class E>
E choice(const json& j, const std::string& path, std::initializer_list<std::pair<const char*, E>> options) {
  const std::string s = string(j, path);
  std::string list;
  for (const auto& [name, value] : options) {
    if (s == name) return value;
    list += std::string(list.empty() ? "" : ", ") + name;
  }
  fail(path, "unknown value \"" + s + "\" (expected one of: " + list + ")");
}

// An image format: a four-component colour format softvk renders to.
VkFormat imageFormat(const json& j, const std::string& path) {
  const std::string s = string(j, path);
  std::string list;
  for (const FormatInfo& f : supportedFormats()) {
    if (f.klass != FormatClass::Color || f.components != 4 || !f.renderable) continue;
    if (s == f.name) return f.format;
    list += (list.empty() ? "" : ", ") + std::string(f.name);
  }
  fail(path, "unknown value \"" + s + "\" (expected one of: " + list + ")");
}

// Calls f(value, path) when `key` is present.
template <class F>
void field(const json& obj, const std::string& path, const char* key, F f) {
  if (auto it = obj.find(key); it != obj.end()) f(*it, join(path, key));
}

VkSamplerAddressMode addressMode(const json& j, const std::string& p) {
  return choice<VkSamplerAddressMode>(j, p, {{"repeat", VK_SAMPLER_ADDRESS_MODE_REPEAT},
                                             {"mirrored-repeat", VK_SAMPLER_ADDRESS_MODE_MIRRORED_REPEAT},
                                             {"clamp-to-edge", VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_EDGE},
                                             {"clamp-to-border", VK_SAMPLER_ADDRESS_MODE_CLAMP_TO_BORDER}});
}
VkFilter filter(const json& j, const std::string& p) {
  return choice<VkFilter>(j, p, {{"nearest", VK_FILTER_NEAREST}, {"linear", VK_FILTER_LINEAR}});
}

TextureStage parseTexture(const json& j, const std::string& path) {
  checkObject(j, path, {"file", "procedural", "colors", "checkerSize", "tiles", "mode", "filter", "magFilter", "minFilter",
                        "mipmap", "address", "addressU", "addressV", "srgb"});
  TextureStage t;
  field(j, path, "file", [&](const json& v, const std::string& p) { t.file = string(v, p); });
  field(j, path, "procedural", [&](const json& v, const std::string& p) {
    t.procedural = choice<std::string>(v, p, {{"checker", "checker"}});
  });
  if (t.file.empty() == t.procedural.empty()) fail(path, "give exactly one of \"file\" and \"procedural\"");
  field(j, path, "colors", [&](const json& v, const std::string& p) {
    if (!v.is_array() || v.size() != 2) fail(p, "expected two colours [[r,g,b],[r,g,b]], got " + describe(v));
    t.colorA = vec3(v[0], p + "[0]", 0, 1);
    t.colorB = vec3(v[1], p + "[1]", 0, 1);
  });
  field(j, path, "checkerSize", [&](const json& v, const std::string& p) { t.checkerSize = integer(v, p, 1, 1024); });
  field(j, path, "tiles", [&](const json& v, const std::string& p) { t.checkerTiles = integer(v, p, 1, 256); });
  if (t.checkerSize * t.checkerTiles > 16384) fail(path, "checkerSize × tiles must be at most 16384 texels");
  field(j, path, "mode", [&](const json& v, const std::string& p) {
    t.mode = choice<int>(v, p, {{"replace", 1}, {"modulate", 2}, {"add", 3}, {"decal", 4}});
  });
  field(j, path, "filter", [&](const json& v, const std::string& p) { t.magFilter = t.minFilter = filter(v, p); });
  field(j, path, "magFilter", [&](const json& v, const std::string& p) { t.magFilter = filter(v, p); });
  field(j, path, "minFilter", [&](const json& v, const std::string& p) { t.minFilter = filter(v, p); });
  field(j, path, "mipmap", [&](const json& v, const std::string& p) {
    const int m = choice<int>(v, p, {{"none", 0}, {"nearest", 1}, {"linear", 2}});
    t.mipmaps = m != 0;
    t.mipmapMode = m == 2 ? VK_SAMPLER_MIPMAP_MODE_LINEAR : VK_SAMPLER_MIPMAP_MODE_NEAREST;
  });
  field(j, path, "address", [&](const json& v, const std::string& p) { t.addressU = t.addressV = addressMode(v, p); });
  field(j, path, "addressU", [&](const json& v, const std::string& p) { t.addressU = addressMode(v, p); });
  field(j, path, "addressV", [&](const json& v, const std::string& p) { t.addressV = addressMode(v, p); });
  field(j, path, "srgb", [&](const json& v, const std::string& p) { t.srgb = boolean(v, p); });
  return t;
}

Material parseMaterial(const json& j, const std::string& path) {
  checkObject(j, path, {"emission", "ambient", "diffuse", "specular", "shininess", "alpha", "vertexColors", "textures",
                        "texgen", "texgenAxis", "texgenForce"});
  Material m;
  field(j, path, "emission", [&](const json& v, const std::string& p) { m.emission = vec3(v, p, 0, 1e6f); });
  field(j, path, "ambient", [&](const json& v, const std::string& p) { m.ambient = vec3(v, p, 0, 1e6f); });
  field(j, path, "diffuse", [&](const json& v, const std::string& p) { m.diffuse = vec3(v, p, 0, 1e6f); });
  field(j, path, "specular", [&](const json& v, const std::string& p) { m.specular = vec3(v, p, 0, 1e6f); });
  field(j, path, "shininess", [&](const json& v, const std::string& p) { m.shininess = number(v, p, 0, 1e6f); });
  field(j, path, "alpha", [&](const json& v, const std::string& p) { m.alpha = number(v, p, 0, 1); });
  field(j, path, "vertexColors", [&](const json& v, const std::string& p) { m.vertexColors = boolean(v, p); });
  field(j, path, "textures", [&](const json& v, const std::string& p) {
    if (!v.is_array() || v.size() > 2) fail(p, "expected an array of at most 2 texture stages, got " + describe(v));
    for (size_t i = 0; i < v.size(); ++i) m.stages.push_back(parseTexture(v[i], p + "[" + std::to_string(i) + "]"));
  });
  field(j, path, "texgen", [&](const json& v, const std::string& p) {
    m.texgen = choice<TexGen>(v, p, {{"none", TexGen::None}, {"planar", TexGen::Planar}, {"spherical", TexGen::Spherical},
                                     {"cylindrical", TexGen::Cylindrical}});
  });
  field(j, path, "texgenAxis", [&](const json& v, const std::string& p) { m.texgenAxis = choice<int>(v, p, {{"x", 0}, {"y", 1}, {"z", 2}}); });
  field(j, path, "texgenForce", [&](const json& v, const std::string& p) { m.texgenForce = boolean(v, p); });
  return m;
}

MeshSource parseMesh(const json& j, const std::string& path) {
  checkObject(j, path, {"file", "generator", "radius", "minorRadius", "size", "height", "segments", "rings", "unitFit"});
  MeshSource m;
  field(j, path, "file", [&](const json& v, const std::string& p) { m.file = string(v, p); });
  field(j, path, "generator", [&](const json& v, const std::string& p) {
    m.generator = choice<std::string>(v, p, {{"sphere", "sphere"}, {"torus", "torus"}, {"cube", "cube"}, {"plane", "plane"},
                                             {"cylinder", "cylinder"}});
  });
  if (m.file.empty() == m.generator.empty()) fail(path, "give exactly one of \"file\" and \"generator\"");
  field(j, path, "radius", [&](const json& v, const std::string& p) { m.radius = number(v, p, 1e-6f, 1e6f); });
  field(j, path, "minorRadius", [&](const json& v, const std::string& p) { m.minorRadius = number(v, p, 1e-6f, 1e6f); });
  field(j, path, "size", [&](const json& v, const std::string& p) { m.size = number(v, p, 1e-6f, 1e6f); });
  field(j, path, "height", [&](const json& v, const std::string& p) { m.height = number(v, p, 1e-6f, 1e6f); });
  field(j, path, "segments", [&](const json& v, const std::string& p) { m.segments = integer(v, p, 3, 4096); });
  field(j, path, "rings", [&](const json& v, const std::string& p) { m.rings = integer(v, p, 2, 4096); });
  field(j, path, "unitFit", [&](const json& v, const std::string& p) { m.unitFit = boolean(v, p); });
  return m;
}

void parseImage(const json& v, const std::string& p, ImageSettings& image) {
  checkObject(v, p, {"width", "height", "format", "clear"});
  field(v, p, "width", [&](const json& x, const std::string& q) { image.width = integer(x, q, 1, 16384); });
  field(v, p, "height", [&](const json& x, const std::string& q) { image.height = integer(x, q, 1, 16384); });
  field(v, p, "format", [&](const json& x, const std::string& q) { image.format = imageFormat(x, q); });
  field(v, p, "clear", [&](const json& x, const std::string& q) { image.clear = vec4(x, q, 0, 1); });
}

CompareTolerance parseCompare(const json& v, const std::string& p) {
  CompareTolerance t;
  checkObject(v, p, {"minWithinOneLsb", "maxCoverageMismatch", "reason"});
  field(v, p, "minWithinOneLsb", [&](const json& x, const std::string& q) { t.minWithinOneLsb = (number(x, q, 0, 1), x.get<double>()); });
  field(v, p, "maxCoverageMismatch", [&](const json& x, const std::string& q) { t.maxCoverageMismatch = (number(x, q, 0, 1), x.get<double>()); });
  field(v, p, "reason", [&](const json& x, const std::string& q) { t.reason = string(x, q); });
  if (t.reason.empty()) fail(p, "a scene's own tolerance needs a \"reason\"");
  return t;
}

Scene parseScene(const json& j, const std::string& baseDir) {
  checkObject(j, "", {"image", "camera", "ambient", "pcf", "lights", "materials", "objects", "compare"});
  Scene s;
  s.baseDir = baseDir;
  s.lights.clear();
  field(j, "", "image", [&](const json& v, const std::string& p) { parseImage(v, p, s.image); });
  field(j, "", "compare", [&](const json& v, const std::string& p) { s.compare = parseCompare(v, p); });
  field(j, "", "camera", [&](const json& v, const std::string& p) {
    checkObject(v, p, {"eye", "target", "up", "fovy", "near", "far", "autoFit"});
    field(v, p, "eye", [&](const json& x, const std::string& q) { s.camera.eye = vec3(x, q); });
    field(v, p, "target", [&](const json& x, const std::string& q) { s.camera.target = vec3(x, q); });
    field(v, p, "up", [&](const json& x, const std::string& q) { s.camera.up = vec3(x, q); });
    field(v, p, "fovy", [&](const json& x, const std::string& q) { s.camera.fovyDegrees = number(x, q, 1, 179); });
    field(v, p, "near", [&](const json& x, const std::string& q) { s.camera.nearPlane = number(x, q, 1e-6f, 1e9f); });
    field(v, p, "far", [&](const json& x, const std::string& q) { s.camera.farPlane = number(x, q, 1e-6f, 1e9f); });
    field(v, p, "autoFit", [&](const json& x, const std::string& q) { s.camera.autoFit = boolean(x, q); });
    if (s.camera.farPlane <= s.camera.nearPlane) fail(p, "far must be greater than near");
    const Vec3<float> f = s.camera.target - s.camera.eye;
    if (dot(f, f) == 0.0f) fail(p, "eye and target must differ");
    const Vec3<float> side = cross(f, s.camera.up);
    if (dot(side, side) == 0.0f) fail(join(p, "up"), "must not be parallel to the viewing direction");
  });
  field(j, "", "ambient", [&](const json& v, const std::string& p) { s.ambient = vec3(v, p, 0, 1e6f); });
  field(j, "", "pcf", [&](const json& v, const std::string& p) { s.pcf = boolean(v, p); });
  field(j, "", "lights", [&](const json& v, const std::string& p) {
    if (!v.is_array() || v.size() > 8) fail(p, "expected an array of at most 8 lights, got " + describe(v));
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string q = p + "[" + std::to_string(i) + "]";
      checkObject(v[i], q, {"position", "color", "attenuation", "shadows", "shadowMapSize", "bias"});
      Light l;
      field(v[i], q, "position", [&](const json& x, const std::string& r) { l.position = vec3(x, r); });
      field(v[i], q, "color", [&](const json& x, const std::string& r) { l.color = vec3(x, r, 0, 1e6f); });
      field(v[i], q, "attenuation", [&](const json& x, const std::string& r) { l.attenuation = vec3(x, r, 0, 1e6f); });
      field(v[i], q, "shadows", [&](const json& x, const std::string& r) { l.shadows = boolean(x, r); });
      field(v[i], q, "shadowMapSize", [&](const json& x, const std::string& r) { l.shadowMapSize = integer(x, r, 16, 8192); });
      field(v[i], q, "bias", [&](const json& x, const std::string& r) {
        checkObject(x, r, {"constant", "slope", "clamp"});
        field(x, r, "constant", [&](const json& y, const std::string& t) { l.biasConstant = number(y, t, -1e6f, 1e6f); });
        field(x, r, "slope", [&](const json& y, const std::string& t) { l.biasSlope = number(y, t, -1e6f, 1e6f); });
        field(x, r, "clamp", [&](const json& y, const std::string& t) { l.biasClamp = number(y, t, -1.0f, 1.0f); });
      });
      s.lights.push_back(l);
    }
  });
  std::map<std::string, Material> materials;
  field(j, "", "materials", [&](const json& v, const std::string& p) {
    if (!v.is_object()) fail(p, "expected an object of named materials, got " + describe(v));
    for (const auto& [name, m] : v.items()) materials[name] = parseMaterial(m, join(p, name));
  });
  field(j, "", "objects", [&](const json& v, const std::string& p) {
    if (!v.is_array()) fail(p, "expected an array of objects, got " + describe(v));
    for (size_t i = 0; i < v.size(); ++i) {
      const std::string q = p + "[" + std::to_string(i) + "]";
      checkObject(v[i], q, {"name", "mesh", "transform", "material", "mode", "cull", "blend", "depthTest", "depthWrite",
                            "castsShadows"});
      Object o;
      o.name = "object " + std::to_string(i);
      field(v[i], q, "name", [&](const json& x, const std::string& r) { o.name = string(x, r); });
      if (!v[i].contains("mesh")) fail(q, "missing field \"mesh\"");
      field(v[i], q, "mesh", [&](const json& x, const std::string& r) { o.mesh = parseMesh(x, r); });
      field(v[i], q, "transform", [&](const json& x, const std::string& r) {
        checkObject(x, r, {"scale", "rotate", "translate"});
        field(x, r, "scale", [&](const json& y, const std::string& t) {
          o.transform.scale = y.is_number() ? Vec3<float>(number(y, t, 1e-9f, 1e9f)) : vec3(y, t, 1e-9f, 1e9f);
        });
        field(x, r, "rotate", [&](const json& y, const std::string& t) { o.transform.rotateDegrees = vec3(y, t, -1e6f, 1e6f); });
        field(x, r, "translate", [&](const json& y, const std::string& t) { o.transform.translate = vec3(y, t); });
      });
      field(v[i], q, "material", [&](const json& x, const std::string& r) {
        if (x.is_string()) {
          auto it = materials.find(x.get<std::string>());
          if (it == materials.end()) fail(r, "no material named \"" + x.get<std::string>() + "\" in \"materials\"");
          o.material = it->second;
        } else {
          o.material = parseMaterial(x, r);
        }
      });
      field(v[i], q, "mode", [&](const json& x, const std::string& r) {
        const auto m = parseShadingMode(string(x, r));
        if (!m) fail(r, "unknown mode " + describe(x) + " (expected one of " + shadingModeList() + ")");
        o.mode = *m;
      });
      field(v[i], q, "cull", [&](const json& x, const std::string& r) { o.cull = boolean(x, r); });
      field(v[i], q, "blend", [&](const json& x, const std::string& r) {
        o.blend = choice<BlendMode>(x, r, {{"auto", BlendMode::Auto}, {"opaque", BlendMode::Opaque}, {"alpha", BlendMode::Alpha}});
      });
      field(v[i], q, "depthTest", [&](const json& x, const std::string& r) { o.depthTest = boolean(x, r); });
      field(v[i], q, "depthWrite", [&](const json& x, const std::string& r) { o.depthWrite = boolean(x, r); });
      field(v[i], q, "castsShadows", [&](const json& x, const std::string& r) { o.castsShadows = boolean(x, r); });
      s.objects.push_back(o);
    }
  });
  return s;
}

// A first pass over the text, before any tree is built: JSON syntax, at
// most kMaxSceneNesting levels (the tree's printing and destruction
// recurse), and no key twice in an object (JSON would keep the last).
class StructureCheck : public nlohmann::json_sax<json> {
 public:
  std::string error;

  bool null() override { return value(); }
  bool boolean(bool) override { return value(); }
  bool number_integer(number_integer_t) override { return value(); }
  bool number_unsigned(number_unsigned_t) override { return value(); }
  bool number_float(number_float_t, const string_t&) override { return value(); }
  bool string(string_t&) override { return value(); }
  bool binary(binary_t&) override { return value(); }
  bool start_object(std::size_t) override { return open(false); }
  bool start_array(std::size_t) override { return open(true); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Level& l = levels_.back();
    l.key = k;
    if (!l.keys.insert(k).second) return failAt("appears twice in the object (JSON would silently keep the last)");
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::detail::exception& e) override {
    // Without the text read ("; last read: '...'"): the file may be any file.
    std::string what = e.what();
    if (const size_t cut = what.find("; last read:"); cut != std::string::npos) what.erase(cut);
    error = "not valid JSON: " + what;
    return false;
  }

 private:
  struct Level {
    bool array = false;
    size_t index = 0;
    std::string key;
    std::set<std::string> keys;
  };
  std::vector<Level> levels_;

  std::string path() const {
    std::string p;
    for (const Level& l : levels_) p = l.array ? p + "[" + std::to_string(l.index) + "]" : join(p, l.key);
    if (p.size() > 60) p = p.substr(0, 60) + "...";
    return p.empty() ? "(top level)" : p;
  }
  bool failAt(const std::string& what) {
    error = path() + ": " + what;
    return false;
  }
  bool value() {
    if (!levels_.empty() && levels_.back().array) ++levels_.back().index;
    return true;
  }
  bool open(bool array) {
    if (levels_.size() >= kMaxSceneNesting) {
      return failAt("objects and arrays nested deeper than " + std::to_string(kMaxSceneNesting) + " levels");
    }
    levels_.push_back({array, 0, {}, {}});
    return true;
  }
  bool close() {
    levels_.pop_back();
    return value();
  }
};

}  // namespace

SceneFileResult parseSceneJson(const std::string& text, const std::string& name, const std::string& baseDir) {
  SceneFileResult r;
  StructureCheck check;
  if (!json::sax_parse(text, &check) || !check.error.empty()) {
    r.error = name + ": " + check.error;
    return r;
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {  // parse_error, and out_of_range for numbers beyond double (found by fuzzing)
    r.error = name + ": not valid JSON: " + e.what();
    return r;
  }
  try {
    r.scene = parseScene(j, baseDir);
    r.ok = true;
  } catch (const ParseError& e) {
    r.error = name + ": " + e.message;
  } catch (const json::exception& e) {
    r.error = name + ": " + e.what();
  }
  return r;
}

SceneFileResult loadSceneFile(const std::string& path) {
  std::string text;
  SceneFileResult r;
  r.error = readTextFile(path, kMaxSceneFileBytes, text);
  if (!r.error.empty()) return r;
  const size_t slash = path.find_last_of('/');
  return parseSceneJson(text, path, slash == std::string::npos ? "." : path.substr(0, slash));
}

SceneFileResult loadSceneArgument(const std::string& arg) {
  auto endsWith = [&](const char* suffix) {
    const std::string x(suffix);
    return arg.size() >= x.size() && arg.compare(arg.size() - x.size(), x.size(), x) == 0;
  };
  if (arg == "demo") return {true, "", demoScene()};
  if (endsWith(".ply") || endsWith(".PLY")) return {true, "", meshScene(arg, ShadingMode::Phong)};
  return loadSceneFile(arg);
}

}  // namespace softvk::scene
