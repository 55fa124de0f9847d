// PLY reader. See ply.hpp for what it accepts and how it treats bad input.
#include "softvk/scene/files.hpp"
#include "softvk/scene/ply.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <limits>
#include <optional>
#include <unordered_map>
#include <variant>

namespace softvk::scene {
namespace {

enum class Format { Ascii, BinaryLittle, BinaryBig };
enum class Type : uint8_t { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

constexpr std::array<std::pair<std::string_view, Type>, 16> kTypeNames = {{
    {"char", Type::Int8},     {"int8", Type::Int8},       {"uchar", Type::UInt8},    {"uint8", Type::UInt8},
    {"short", Type::Int16},   {"int16", Type::Int16},     {"ushort", Type::UInt16},  {"uint16", Type::UInt16},
    {"int", Type::Int32},     {"int32", Type::Int32},     {"uint", Type::UInt32},    {"uint32", Type::UInt32},
    {"float", Type::Float32}, {"float32", Type::Float32}, {"double", Type::Float64}, {"float64", Type::Float64},
}};

size_t typeSize(Type t) {
  switch (t) {
    case Type::Int8: case Type::UInt8: return 1;
    case Type::Int16: case Type::UInt16: return 2;
    case Type::Int32: case Type::UInt32: case Type::Float32: return 4;
    case Type::Float64: return 8;
  }
  return 1;
}
bool isInteger(Type t) { return t != Type::Float32 && t != Type::Float64; }
std::pair<double, double> typeRange(Type t) {
  switch (t) {
    case Type::Int8: return {-128, 127};
    case Type::UInt8: return {0, 255};
    case Type::Int16: return {-32768, 32767};
    case Type::UInt16: return {0, 65535};
    case Type::Int32: return {-2147483648.0, 2147483647.0};
    case Type::UInt32: return {0, 4294967295.0};
    default: return {-std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity()};
  }
}

// What a property means to the mesh.
enum class Role : uint8_t {
  Ignore, X, Y, Z, NX, NY, NZ, R, G, B, A, DcR, DcG, DcB, U, V,
  FaceIndices, FaceTexcoords, FaceR, FaceG, FaceB, FaceA,
};

struct Property {
  std::string name;
  bool list = false;
  Type countType = Type::UInt8;
  Type type = Type::Float32;
  Role role = Role::Ignore;
  size_t line = 0;
};

enum class ElementKind : uint8_t { Other, Vertex, Face, TriStrips };

struct Element {
  std::string name;
  uint64_t count = 0;
  std::vector<Property> properties;
  ElementKind kind = ElementKind::Other;
  size_t line = 0;
};

struct Header {
  Format format = Format::Ascii;
  std::vector<Element> elements;
  std::vector<std::string> textureFiles;
  size_t bodyOffset = 0;
  size_t bodyLine = 0;  // line number of the first body line (ASCII)
};

struct Failure {
  std::string message;
};

std::vector<std::string_view> splitWords(std::string_view line) {
  std::vector<std::string_view> words;
  size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && (line[i] == ' ' || line[i] == '\t')) ++i;
    const size_t start = i;
    while (i < line.size() && line[i] != ' ' && line[i] != '\t') ++i;
    if (i > start) words.push_back(line.substr(start, i - start));
  }
  return words;
}

std::optional<Type> parseType(std::string_view w) {
  for (const auto& [name, type] : kTypeNames) {
    if (name == w) return type;
  }
  return std::nullopt;
}

std::string quoted(std::string_view s) {
  std::string out = "'";
  for (char c : s.substr(0, 40)) out += (static_cast<unsigned char>(c) < 32 || static_cast<unsigned char>(c) > 126) ? '?' : c;
  if (s.size() > 40) out += "...";
  return out + "'";
}

std::string lineAt(size_t line) { return "line " + std::to_string(line) + ": "; }

Role vertexRole(std::string_view n, bool list) {
  if (list) return Role::Ignore;
  static constexpr std::pair<std::string_view, Role> kNames[] = {
      {"x", Role::X},         {"y", Role::Y},           {"z", Role::Z},          {"nx", Role::NX},
      {"ny", Role::NY},       {"nz", Role::NZ},         {"red", Role::R},        {"green", Role::G},
      {"blue", Role::B},      {"alpha", Role::A},       {"r", Role::R},          {"g", Role::G},
      {"b", Role::B},         {"a", Role::A},           {"diffuse_red", Role::R}, {"diffuse_green", Role::G},
      {"diffuse_blue", Role::B}, {"diffuse_alpha", Role::A}, {"color_0", Role::R}, {"color_1", Role::G},
      {"color_2", Role::B},   {"f_dc_0", Role::DcR},    {"f_dc_1", Role::DcG},   {"f_dc_2", Role::DcB},
      {"s", Role::U},         {"t", Role::V},           {"u", Role::U},          {"v", Role::V},
      {"texture_u", Role::U}, {"texture_v", Role::V},   {"texture_s", Role::U},  {"texture_t", Role::V},
      {"tx", Role::U},        {"ty", Role::V},
  };
  for (const auto& [name, role] : kNames) {
    if (name == n) return role;
  }
  return Role::Ignore;
}

Role faceRole(std::string_view n, bool list) {
  if (list) {
    if (n == "vertex_indices" || n == "vertex_index") return Role::FaceIndices;
    if (n == "texcoord") return Role::FaceTexcoords;
    return Role::Ignore;
  }
  if (n == "red" || n == "r") return Role::FaceR;
  if (n == "green" || n == "g") return Role::FaceG;
  if (n == "blue" || n == "b") return Role::FaceB;
  if (n == "alpha" || n == "a") return Role::FaceA;
  return Role::Ignore;
}

// ----------------------------------------------------------------- header --

std::variant<Header, Failure> parseHeader(std::span<const std::byte> data, const std::string& name, PlyInfo& info) {
  const char* text = reinterpret_cast<const char*>(data.data());
  const size_t size = data.size();
  if (size == 0) return Failure{"the file is empty"};
  if (size >= 7 && std::string_view(text, 7) == "version" && std::string_view(text, std::min<size_t>(size, 64)).find("git-lfs") != std::string_view::npos) {
    return Failure{"not a PLY file: this is a Git LFS pointer (fetch the real file with 'git lfs pull')"};
  }
  Header h;
  std::unordered_map<std::string, size_t> elementLines;  // name: the line declaring it
  size_t pos = 0, line = 0;
  bool haveFormat = false, sawMagic = false;
  // Reads one line, ending at LF, CR LF or CR; returns false at the end of data.
  auto nextLine = [&](std::string_view& out) {
    if (pos >= size) return false;
    const size_t start = pos;
    while (pos < size && text[pos] != '\n' && text[pos] != '\r') ++pos;
    out = std::string_view(text + start, pos - start);
    if (pos < size && text[pos] == '\r') {
      ++pos;
      if (pos < size && text[pos] == '\n') ++pos;  // CR LF
    } else if (pos < size && text[pos] == '\n') {
      ++pos;
    }
    ++line;
    return true;
  };
  constexpr size_t kMaxHeaderLines = 100000;
  std::string_view l;
  while (nextLine(l)) {
    if (line > kMaxHeaderLines) return Failure{"the header has no end_header within " + std::to_string(kMaxHeaderLines) + " lines"};
    const std::vector<std::string_view> w = splitWords(l);
    if (!sawMagic) {
      if (w.size() != 1 || w[0] != "ply") return Failure{"not a PLY file: it does not begin with a 'ply' line"};  // nothing quoted: it may be any file
      sawMagic = true;
      continue;
    }
    if (w.empty()) continue;
    const std::string_view key = w[0];
    if (key == "comment" || key == "obj_info") {
      if (key == "comment" && w.size() >= 2 && w[1] == "TextureFile") {
        const size_t at = l.find("TextureFile") + std::strlen("TextureFile");
        std::string_view file = l.substr(at);
        while (!file.empty() && (file.front() == ' ' || file.front() == '\t')) file.remove_prefix(1);
        while (!file.empty() && (file.back() == ' ' || file.back() == '\t')) file.remove_suffix(1);
        std::string f(file);
        if (const size_t t = f.find("<this>"); t != std::string::npos) {
          std::string base = name.substr(name.find_last_of('/') + 1);
          base = base.substr(0, base.find_last_of('.'));
          f.replace(t, 6, base);
        }
        if (!f.empty()) h.textureFiles.push_back(f);
      }
      continue;
    }
    if (key == "format") {
      if (haveFormat) return Failure{lineAt(line) + "a second 'format' line"};
      if (w.size() != 3) return Failure{lineAt(line) + "expected 'format <ascii|binary_little_endian|binary_big_endian> 1.0', got " + quoted(l)};
      if (w[1] == "ascii") h.format = Format::Ascii;
      else if (w[1] == "binary_little_endian") h.format = Format::BinaryLittle;
      else if (w[1] == "binary_big_endian") h.format = Format::BinaryBig;
      else return Failure{lineAt(line) + "unknown format " + quoted(w[1])};
      if (w[2] != "1.0") return Failure{lineAt(line) + "unsupported format version " + quoted(w[2]) + " (only 1.0)"};
      info.format = std::string(w[1]);
      haveFormat = true;
      continue;
    }
    if (key == "element") {
      if (w.size() != 3) return Failure{lineAt(line) + "expected 'element <name> <count>', got " + quoted(l)};
      Element e;
      e.name = std::string(w[1]);
      e.line = line;
      const auto [p, ec] = std::from_chars(w[2].data(), w[2].data() + w[2].size(), e.count);
      if (ec != std::errc() || p != w[2].data() + w[2].size()) {
        return Failure{lineAt(line) + "element count " + quoted(w[2]) + " is not a non-negative integer"};
      }
      if (const auto [at, added] = elementLines.emplace(e.name, line); !added) {
        return Failure{lineAt(line) + "element '" + e.name + "' is declared twice (first on line " + std::to_string(at->second) + ")"};
      }
      if (e.name == "vertex" || e.name == "point") e.kind = ElementKind::Vertex;
      else if (e.name == "face") e.kind = ElementKind::Face;
      else if (e.name == "tristrips") e.kind = ElementKind::TriStrips;
      h.elements.push_back(std::move(e));
      continue;
    }
    if (key == "property") {
      if (h.elements.empty()) return Failure{lineAt(line) + "'property' before any 'element'"};
      Element& e = h.elements.back();
      Property p;
      p.line = line;
      if (w.size() >= 2 && w[1] == "list") {
        if (w.size() != 5) return Failure{lineAt(line) + "expected 'property list <count type> <item type> <name>', got " + quoted(l)};
        const auto ct = parseType(w[2]), it = parseType(w[3]);
        if (!ct || !isInteger(*ct)) return Failure{lineAt(line) + "list count type " + quoted(w[2]) + " is not an integer type"};
        if (!it) return Failure{lineAt(line) + "unknown type " + quoted(w[3])};
        p.list = true;
        p.countType = *ct;
        p.type = *it;
        p.name = std::string(w[4]);
      } else {
        if (w.size() != 3) return Failure{lineAt(line) + "expected 'property <type> <name>', got " + quoted(l)};
        const auto t = parseType(w[1]);
        if (!t) return Failure{lineAt(line) + "unknown type " + quoted(w[1])};
        p.type = *t;
        p.name = std::string(w[2]);
      }
      for (const Property& other : e.properties) {
        if (other.name == p.name) return Failure{lineAt(line) + "property '" + p.name + "' appears twice in element '" + e.name + "'"};
      }
      if (e.kind == ElementKind::Vertex) p.role = vertexRole(p.name, p.list);
      else if (e.kind == ElementKind::Face) p.role = faceRole(p.name, p.list);
      else if (e.kind == ElementKind::TriStrips && p.list && (p.name == "vertex_indices" || p.name == "vertex_index")) p.role = Role::FaceIndices;
      if (p.role == Role::FaceIndices && !isInteger(p.type)) return Failure{lineAt(line) + "face indices must have an integer type"};
      e.properties.push_back(std::move(p));
      continue;
    }
    if (key == "end_header") {
      if (w.size() != 1) return Failure{lineAt(line) + "unexpected text after end_header: " + quoted(l)};
      if (!haveFormat) return Failure{lineAt(line) + "the header has no 'format' line"};
      h.bodyOffset = pos;
      h.bodyLine = line + 1;
      return h;
    }
    if (info.warnings.size() < 20) info.warnings.push_back(lineAt(line) + "unknown header line " + quoted(l) + " skipped");
  }
  if (!sawMagic) return Failure{"not a PLY file: no 'ply' line"};
  return Failure{"the header has no end_header (the file ends at line " + std::to_string(line) + ")"};
}

// ------------------------------------------------------------------ body --

// Reads values from the body, ASCII tokens or binary, with positions for errors.
class Cursor {
 public:
  Cursor(std::span<const std::byte> data, const Header& h)
      : text_(reinterpret_cast<const char*>(data.data())), size_(data.size()), pos_(h.bodyOffset), line_(h.bodyLine),
        format_(h.format) {}

  bool ascii() const { return format_ == Format::Ascii; }
  size_t remaining() const { return size_ - pos_; }
  std::string where() const {
    return ascii() ? lineAt(line_) : "byte " + std::to_string(pos_) + ": ";
  }

  // Reads one value of `type`; integers are checked against the type's range.
  // On failure, fail() describes the problem and its position.
  bool read(Type type, double& out) {
    if (ascii()) return readToken(type, out);
    const size_t n = typeSize(type);
    if (n > remaining()) return setError("the file ends");
    std::array<uint8_t, 8> b{};
    std::memcpy(b.data(), text_ + pos_, n);
    if (format_ == Format::BinaryBig) std::reverse(b.begin(), b.begin() + static_cast<ptrdiff_t>(n));
    pos_ += n;
    switch (type) {
      case Type::Int8: out = static_cast<int8_t>(b[0]); break;
      case Type::UInt8: out = b[0]; break;
      case Type::Int16: { int16_t v; std::memcpy(&v, b.data(), 2); out = v; break; }
      case Type::UInt16: { uint16_t v; std::memcpy(&v, b.data(), 2); out = v; break; }
      case Type::Int32: { int32_t v; std::memcpy(&v, b.data(), 4); out = v; break; }
      case Type::UInt32: { uint32_t v; std::memcpy(&v, b.data(), 4); out = v; break; }
      case Type::Float32: { float v; std::memcpy(&v, b.data(), 4); out = v; break; }
      case Type::Float64: { double v; std::memcpy(&v, b.data(), 8); out = v; break; }
    }
    return true;
  }

  Failure fail(const std::string& what) const { return Failure{error_ + " (while reading " + what + ")"}; }

  // Bytes left after the last element (ASCII: non-space characters).
  bool trailingData() {
    if (!ascii()) return pos_ < size_;
    skipSpace();
    return pos_ < size_;
  }

 private:
  void skipSpace() {
    while (pos_ < size_) {
      const char c = text_[pos_];
      if (c == '\n') ++line_;
      else if (c == '\r') {
        if (pos_ + 1 >= size_ || text_[pos_ + 1] != '\n') ++line_;
      } else if (c != ' ' && c != '\t') break;
      ++pos_;
    }
  }

  bool setError(const std::string& reason) {
    error_ = where() + reason;
    return false;
  }

  bool readToken(Type type, double& out) {
    skipSpace();
    if (pos_ >= size_) return setError("the file ends");
    const size_t start = pos_;
    while (pos_ < size_ && text_[pos_] != ' ' && text_[pos_] != '\t' && text_[pos_] != '\r' && text_[pos_] != '\n') ++pos_;
    std::string_view tok(text_ + start, pos_ - start);
    if (tok.size() > 64) return setError("a " + std::to_string(tok.size()) + "-character token where a number belongs");
    if (isInteger(type)) {
      if (!tok.empty() && tok[0] == '+') tok.remove_prefix(1);
      int64_t v = 0;
      const auto [p, ec] = std::from_chars(tok.data(), tok.data() + tok.size(), v);
      if (ec != std::errc() || p != tok.data() + tok.size()) {
        return setError("expected an integer, got " + quoted(std::string_view(text_ + start, pos_ - start)));
      }
      const auto [lo, hi] = typeRange(type);
      if (static_cast<double>(v) < lo || static_cast<double>(v) > hi) {
        return setError("the value " + std::to_string(v) + " does not fit its declared type");
      }
      out = static_cast<double>(v);
      return true;
    }
    // strtod in the C locale accepts exponents, a leading '+', inf and nan.
    char buf[72];
    std::memcpy(buf, tok.data(), tok.size());
    buf[tok.size()] = '\0';
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(buf, &end);
    if (end != buf + tok.size()) return setError("expected a number, got " + quoted(tok));
    out = type == Type::Float32 ? static_cast<double>(static_cast<float>(v)) : v;
    return true;
  }

  const char* text_;
  size_t size_;
  size_t pos_;
  size_t line_;
  Format format_;
  std::string error_;
};

// Minimal bytes one item of `e` occupies (to check counts before allocating).
size_t minimumItemBytes(const Element& e, bool ascii) {
  size_t n = 0;
  for (const Property& p : e.properties) n += ascii ? 2 : typeSize(p.list ? p.countType : p.type);
  return n;
}


struct Building {
  Mesh mesh;
  // Per vertex, gathered as read.
  std::vector<float> scalars;  // per vertex: x y z nx ny nz r g b a u v (12)
  bool hasNormal = false, hasColor = false, hasAlpha = false, hasUv = false, dcColor = false;
  bool colorIsFloat = true;
  double colorScale = 1.0, alphaScale = 1.0;
  // Faces: corner indices, per-corner texcoords, per-face colours.
  std::vector<uint32_t> polygonStart;  // offsets into corners
  std::vector<int64_t> corners;
  std::vector<float> cornerUv;          // 2 per corner when present for a face, else NaN
  bool anyCornerUv = false;
  std::vector<Vec4<float>> faceColor;
  bool hasFaceColor = false;
  uint64_t vertexCount = 0;
  bool haveVertices = false;
  uint64_t limit = UINT64_MAX;  // bytes the reader may hold (parsePly's memoryLimit)

  uint64_t held() const {
    return scalars.capacity() * 4 + polygonStart.capacity() * 4 + corners.capacity() * 8 + cornerUv.capacity() * 4 +
           faceColor.capacity() * 16;
  }
  // Failure unless `more` bytes fit under the limit, besides what is held.
  std::optional<Failure> fits(uint64_t more, const std::string& what) const {
    const uint64_t h = held();
    if (more <= limit && h <= limit - more) return std::nullopt;
    return Failure{what + " needs " + mebibytes(more) + " MiB, more than the " + mebibytes(limit > h ? limit - h : 0) +
                   " MiB left of the memory limit"};
  }
  // Room for `extra` more corners (an index and a texcoord pair each),
  // growing the arrays no further than the limit allows.
  bool growCorners(size_t extra) {
    const size_t need = corners.size() + extra;
    if (need <= corners.capacity()) return true;
    const uint64_t others = held() - corners.capacity() * 8 - cornerUv.capacity() * 4;
    if (others > limit || uint64_t(need) > (limit - others) / 16) return false;
    const uint64_t cap = std::min<uint64_t>(std::max<uint64_t>(need, 2 * corners.capacity()), (limit - others) / 16);
    corners.reserve(static_cast<size_t>(cap));
    cornerUv.reserve(static_cast<size_t>(2 * cap));
    return true;
  }
};

constexpr int kSlots = 12;
int slotOf(Role r) {
  switch (r) {
    case Role::X: return 0; case Role::Y: return 1; case Role::Z: return 2;
    case Role::NX: return 3; case Role::NY: return 4; case Role::NZ: return 5;
    case Role::R: case Role::DcR: return 6; case Role::G: case Role::DcG: return 7; case Role::B: case Role::DcB: return 8;
    case Role::A: return 9; case Role::U: return 10; case Role::V: return 11;
    default: return -1;
  }
}

double colorScaleOf(Type t) {
  switch (t) {
    case Type::Int8: return 1.0 / 127.0;
    case Type::UInt8: return 1.0 / 255.0;
    case Type::Int16: return 1.0 / 32767.0;
    case Type::UInt16: return 1.0 / 65535.0;
    case Type::Int32: return 1.0 / 2147483647.0;
    case Type::UInt32: return 1.0 / 4294967295.0;
    default: return 1.0;
  }
}

// The vertex element: positions, normals, colours and texture coordinates
// into b.scalars; `axes` has bit k set when the element has x, y, z's k-th.
std::optional<Failure> readVertices(Cursor& c, const Element& e, int axes, Building& b, PlyInfo& info) {
  if (axes == 0 && e.count > 0) {
    return Failure{lineAt(e.line) + "element '" + e.name + "' has no x, y or z property: the vertices have no positions"};
  }
  if (axes != 7 && e.count > 0) {
    std::string missing;
    for (int k = 0; k < 3; ++k) missing += (axes >> k & 1) ? "" : std::string(missing.empty() ? "" : ", ") + "xyz"[k];
    info.warnings.push_back(lineAt(e.line) + "element '" + e.name + "' has no " + missing + " (taken as 0)");
  }
  // 48 bytes a vertex while read, 48 more in the mesh.
  if (auto f = b.fits(e.count * 96, lineAt(e.line) + "element '" + e.name + "' of " + std::to_string(e.count) + " vertices")) return f;
  b.haveVertices = true;
  b.vertexCount = e.count;
  b.scalars.assign(e.count * kSlots, 0.0f);
  for (const Property& p : e.properties) {
    if (p.role == Role::NX) b.hasNormal = true;
    if (p.role == Role::R || p.role == Role::DcR) {
      b.hasColor = true;
      b.dcColor = p.role == Role::DcR;
      b.colorScale = colorScaleOf(p.type);
    }
    if (p.role == Role::A) {
      b.hasAlpha = true;
      b.alphaScale = colorScaleOf(p.type);
    }
    if (p.role == Role::U) b.hasUv = true;
  }
  for (uint64_t i = 0; i < e.count; ++i) {
    float* s = b.scalars.data() + i * kSlots;
    s[9] = 1.0f;
    for (const Property& p : e.properties) {
      double v;
      if (p.list) {
        if (!c.read(p.countType, v)) return c.fail("the count of list '" + p.name + "' of " + e.name + " " + std::to_string(i));
        if (v < 0 || v > static_cast<double>(c.remaining())) return Failure{c.where() + "list '" + p.name + "' has an impossible count " + std::to_string(v)};
        for (int64_t k = 0; k < static_cast<int64_t>(v); ++k) {
          double ignored;
          if (!c.read(p.type, ignored)) return c.fail("an item of list '" + p.name + "'");
        }
        continue;
      }
      if (!c.read(p.type, v)) return c.fail("property '" + p.name + "' of " + e.name + " " + std::to_string(i));
      const int slot = slotOf(p.role);
      if (slot >= 0) s[slot] = static_cast<float>(v);
    }
  }
  return std::nullopt;
}

std::optional<Failure> readElement(Cursor& c, const Element& e, Building& b, PlyInfo& info) {
  int axes = 0;
  for (const Property& p : e.properties) axes |= p.list ? 0 : p.role == Role::X ? 1 : p.role == Role::Y ? 2 : p.role == Role::Z ? 4 : 0;
  // A 'point' element without coordinates is some other data; a 'vertex' one is an error below.
  const bool vertex = e.kind == ElementKind::Vertex && !b.haveVertices && (axes != 0 || e.name == "vertex");
  const bool face = e.kind == ElementKind::Face || e.kind == ElementKind::TriStrips;
  if (e.properties.empty()) {
    // Items without properties take no bytes, so the file's size does not
    // bound their count: nothing to read, and vertices or faces without
    // properties are an error (else a huge declared count of such items
    // would be allocated without bound).
    if (e.count > 0 && (vertex || face)) {
      return Failure{c.where() + "element '" + e.name + "' declares " + std::to_string(e.count) + " items but no properties"};
    }
    return std::nullopt;
  }
  const size_t minBytes = minimumItemBytes(e, c.ascii());
  if (minBytes > 0 && e.count > c.remaining() / minBytes) {
    return Failure{c.where() + "element '" + e.name + "' declares " + std::to_string(e.count) + " items, more than the " +
                   std::to_string(c.remaining()) + " bytes left can hold"};
  }
  if (vertex) return readVertices(c, e, axes, b, info);
  if (face) {
    for (const Property& p : e.properties) {
      if (p.role >= Role::FaceR && p.role <= Role::FaceA) b.hasFaceColor = true;
    }
    if (auto f = b.fits(e.count * 20, lineAt(e.line) + "element '" + e.name + "' of " + std::to_string(e.count) + " faces")) return f;
    b.polygonStart.reserve(b.polygonStart.size() + e.count);
    if (e.kind == ElementKind::Face) b.faceColor.reserve(b.faceColor.size() + e.count);
  }
  auto cornersFit = [&](size_t extra) -> std::optional<Failure> {
    if (b.growCorners(extra)) return std::nullopt;
    return Failure{c.where() + "the faces' corners need more than the " + mebibytes(b.limit) + " MiB memory limit allows"};
  };
  for (uint64_t i = 0; i < e.count; ++i) {
    Vec4<float> fc{1, 1, 1, 1};
    size_t cornerCount = 0;
    for (const Property& p : e.properties) {
      auto what = [&] { return "property '" + p.name + "' of " + e.name + " " + std::to_string(i); };
      double v;
      if (!p.list) {
        if (!c.read(p.type, v)) return c.fail(what());
        if (face && p.role >= Role::FaceR && p.role <= Role::FaceA) {
          fc[static_cast<int>(p.role) - static_cast<int>(Role::FaceR)] = static_cast<float>(v * colorScaleOf(p.type));
        }
        continue;
      }
      if (!c.read(p.countType, v)) return c.fail("the count of " + what());
      const size_t itemBytes = c.ascii() ? 2 : typeSize(p.type);
      if (v < 0 || v > static_cast<double>(c.remaining() / itemBytes)) {
        return Failure{c.where() + "the count " + std::to_string(static_cast<long long>(v)) + " of " + what() + " is impossible (" +
                       std::to_string(c.remaining()) + " bytes left)"};
      }
      const auto n = static_cast<size_t>(v);
      if (face && p.role == Role::FaceIndices) {
        if (e.kind == ElementKind::TriStrips) {
          int64_t a = -1, bb = -1;
          size_t inStrip = 0;
          for (size_t k = 0; k < n; ++k) {
            double idx;
            if (!c.read(p.type, idx)) return c.fail("a strip index of " + what());
            if (idx < 0) {
              inStrip = 0;
              continue;
            }
            const auto cur = static_cast<int64_t>(idx);
            if (inStrip >= 2) {
              if (auto f = cornersFit(3)) return f;
              b.polygonStart.push_back(static_cast<uint32_t>(b.corners.size()));
              if (inStrip % 2 == 0) b.corners.insert(b.corners.end(), {a, bb, cur});
              else b.corners.insert(b.corners.end(), {bb, a, cur});
              b.cornerUv.insert(b.cornerUv.end(), 6, std::nanf(""));
              b.faceColor.push_back(fc);
            }
            a = bb;
            bb = cur;
            ++inStrip;
          }
          continue;
        }
        if (auto f = cornersFit(n)) return f;
        b.polygonStart.push_back(static_cast<uint32_t>(b.corners.size()));
        for (size_t k = 0; k < n; ++k) {
          double idx;
          if (!c.read(p.type, idx)) return c.fail("vertex index " + std::to_string(k) + " of " + what());
          b.corners.push_back(static_cast<int64_t>(idx));
        }
        b.cornerUv.insert(b.cornerUv.end(), 2 * n, std::nanf(""));
        cornerCount = n;
        continue;
      }
      if (face && p.role == Role::FaceTexcoords) {
        std::vector<float> uv(n);
        for (size_t k = 0; k < n; ++k) {
          double t;
          if (!c.read(p.type, t)) return c.fail("texcoord " + std::to_string(k) + " of " + what());
          uv[k] = static_cast<float>(t);
        }
        if (cornerCount > 0 && n == 2 * cornerCount) {
          std::copy(uv.begin(), uv.end(), b.cornerUv.end() - static_cast<ptrdiff_t>(2 * cornerCount));
          b.anyCornerUv = true;
        } else if (info.warnings.size() < 20) {
          info.warnings.push_back(c.where() + e.name + " " + std::to_string(i) + " has " + std::to_string(n) +
                                  " texcoord values for " + std::to_string(cornerCount) + " corners; ignored");
        }
        continue;
      }
      for (size_t k = 0; k < n; ++k) {
        double ignored;
        if (!c.read(p.type, ignored)) return c.fail("an item of " + what());
      }
    }
    if (face && e.kind == ElementKind::Face) b.faceColor.push_back(fc);
  }
  return std::nullopt;
}

// Turns the gathered data into the mesh: checks indices, triangulates, expands
// per-corner texture coordinates into their own vertices.
std::optional<Failure> finish(Building& b, PlyInfo& info) {
  Mesh& m = b.mesh;
  const uint64_t nv = b.vertexCount;
  // Up to 3 indices a corner, and a vertex of its own for a corner with texcoords.
  const uint64_t perCorner = 12 + (b.anyCornerUv ? 48 : 0);
  if (auto f = b.fits(uint64_t(b.corners.size()) * perCorner, "the triangles of " + std::to_string(b.corners.size()) + " corners")) return f;
  m.positions.resize(nv);
  if (b.hasNormal) m.normals.resize(nv);
  if (b.hasColor) m.colors.resize(nv);
  if (b.hasUv) m.texcoords.resize(nv);
  for (uint64_t i = 0; i < nv; ++i) {
    const float* s = b.scalars.data() + i * kSlots;
    m.positions[i] = {s[0], s[1], s[2]};
    if (b.hasNormal) m.normals[i] = {s[3], s[4], s[5]};
    if (b.hasColor) {
      auto channel = [&](float v) {
        return b.dcColor ? static_cast<float>(0.5 + 0.2820948 * v) : static_cast<float>(v * b.colorScale);
      };
      m.colors[i] = {channel(s[6]), channel(s[7]), channel(s[8]), b.hasAlpha ? static_cast<float>(s[9] * b.alphaScale) : 1.0f};
    }
    if (b.hasUv) m.texcoords[i] = {s[10], s[11]};
  }
  b.scalars = {};
  const auto nonFinite = std::count_if(m.positions.begin(), m.positions.end(), [](const Vec3<float>& p) {
    return !std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z);
  });
  if (nonFinite > 0) {
    info.warnings.push_back(std::to_string(nonFinite) + " vertices with NaN or infinite positions (their triangles draw nothing)");
  }
  const size_t faces = b.polygonStart.size();
  size_t dropped = 0;
  for (size_t f = 0; f < faces; ++f) {
    const size_t begin = b.polygonStart[f];
    const size_t end = f + 1 < faces ? b.polygonStart[f + 1] : b.corners.size();
    for (size_t k = begin; k < end; ++k) {
      if (b.corners[k] < 0 || static_cast<uint64_t>(b.corners[k]) >= nv) {
        return Failure{"face " + std::to_string(f) + ": vertex index " + std::to_string(b.corners[k]) +
                       " is out of range (the file has " + std::to_string(nv) + " vertices)"};
      }
    }
    if (end - begin < 3) {
      ++dropped;
      continue;
    }
    const bool wedge = b.anyCornerUv && !std::isnan(b.cornerUv[2 * begin]);
    for (size_t k = begin + 1; k + 1 < end; ++k) {  // fan from the first corner
      for (size_t corner : {begin, k, k + 1}) {
        if (wedge) {
          // Each corner with its own texture coordinates becomes its own vertex.
          const auto src = static_cast<uint32_t>(b.corners[corner]);
          m.positions.push_back(m.positions[src]);
          if (!m.normals.empty()) m.normals.push_back(m.normals[src]);
          if (!m.colors.empty()) m.colors.push_back(m.colors[src]);
          if (m.texcoords.empty()) m.texcoords.assign(nv, {0.0f, 0.0f});
          m.texcoords.push_back({b.cornerUv[2 * corner], b.cornerUv[2 * corner + 1]});
          m.indices.push_back(static_cast<uint32_t>(m.positions.size() - 1));
        } else {
          m.indices.push_back(static_cast<uint32_t>(b.corners[corner]));
        }
      }
      if (b.hasFaceColor) m.faceColors.push_back(b.faceColor[f]);
    }
  }
  if (!m.texcoords.empty() && m.texcoords.size() < m.positions.size()) m.texcoords.resize(m.positions.size(), {0.0f, 0.0f});
  if (dropped > 0) info.warnings.push_back(std::to_string(dropped) + " faces with fewer than 3 corners dropped");
  return std::nullopt;
}

}  // namespace

PlyResult parsePly(std::span<const std::byte> data, const std::string& name, uint64_t memoryLimit) {
  PlyResult r;
  auto header = parseHeader(data, name, r.info);
  if (auto* f = std::get_if<Failure>(&header)) {
    r.error = name + ": " + f->message;
    return r;
  }
  const Header& h = std::get<Header>(header);
  Building b;
  b.limit = memoryLimit;
  b.mesh.textureFiles = h.textureFiles;
  Cursor c(data, h);
  for (const Element& e : h.elements) {
    if (e.kind == ElementKind::Vertex && r.info.declaredVertices == 0) r.info.declaredVertices = e.count;
    if (e.kind == ElementKind::Face || e.kind == ElementKind::TriStrips) r.info.declaredFaces = e.count;
    if (auto f = readElement(c, e, b, r.info)) {
      r.error = name + ": " + f->message;
      return r;
    }
    if (e.kind == ElementKind::Vertex && r.info.verticesRead == 0) r.info.verticesRead = e.count;
    if (e.kind == ElementKind::Face) r.info.facesRead = e.count;
  }
  if (c.trailingData()) r.info.warnings.push_back(c.where() + "data after the last declared element ignored");
  if (auto f = finish(b, r.info)) {
    r.error = name + ": " + f->message;
    return r;
  }
  r.mesh = std::move(b.mesh);
  r.ok = true;
  return r;
}

PlyResult loadPly(const std::string& path, uint64_t memoryLimit) {
  PlyResult r;
  std::vector<std::byte> data;
  r.error = readFile(path, std::min(kMaxPlyFileBytes, memoryLimit), data);
  return r.error.empty() ? parsePly(data, path, memoryLimit - data.size()) : r;
}

}  // namespace softvk::scene
