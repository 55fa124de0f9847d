// The PLY reader on every real-world file in ../shared/data, on the
// malformed set, and on synthetic files for each variant.
#include <gtest/gtest.h>

#include <chrono>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "softvk/scene/ply.hpp"

namespace softvk::scene {
namespace {

namespace fs = std::filesystem;

fs::path dataDir() {
  const fs::path p = SOFTVK_SHARED_DATA;
  if (!fs::is_directory(p)) {
    ADD_FAILURE() << "the shared test data is missing: " << p << " (set SOFTVK_SHARED_DATA when configuring)";
  }
  return p;
}

std::vector<fs::path> plyFiles(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

// Counts from the header text alone, by a scan independent of the reader.
struct HeaderCounts {
  int64_t vertices = -1, faces = -1;
};
HeaderCounts scanHeader(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string text(4096, '\0');
  in.read(text.data(), 4096);
  text.resize(static_cast<size_t>(in.gcount()));
  HeaderCounts c;
  size_t pos = 0;
  while (pos < text.size()) {
    size_t end = text.find_first_of("\r\n", pos);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(pos, end - pos);
    if (line.find("end_header") != std::string::npos) break;
    std::istringstream words(line);
    std::string keyword, name, count;
    if (words >> keyword >> name >> count && keyword == "element" && !count.empty() &&
        std::all_of(count.begin(), count.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) {
      if ((name == "vertex" || name == "point") && c.vertices < 0) c.vertices = std::stoll(count);
      if (name == "face" || name == "tristrips") c.faces = std::stoll(count);
    }
    pos = end + 1;
  }
  return c;
}

TEST(Ply, EveryRealWorldMeshLoadsWithItsDeclaredCounts) {
  const auto files = plyFiles(dataDir() / "meshes");
  ASSERT_GE(files.size(), 100u);
  for (const fs::path& p : files) {
    const PlyResult r = loadPly(p.string());
    ASSERT_TRUE(r.ok) << r.error;
    const HeaderCounts h = scanHeader(p);
    EXPECT_EQ(static_cast<int64_t>(r.info.declaredVertices), std::max<int64_t>(h.vertices, 0)) << p;
    EXPECT_EQ(static_cast<int64_t>(r.info.verticesRead), std::max<int64_t>(h.vertices, 0)) << p;
    if (h.faces >= 0) {
      EXPECT_EQ(static_cast<int64_t>(r.info.declaredFaces), h.faces) << p;
    }
    // Every triangle indexes real vertices.
    for (uint32_t i : r.mesh.indices) ASSERT_LT(i, r.mesh.vertexCount()) << p;
    if (!r.mesh.normals.empty()) {
      EXPECT_EQ(r.mesh.normals.size(), r.mesh.vertexCount()) << p;
    }
    if (!r.mesh.texcoords.empty()) {
      EXPECT_EQ(r.mesh.texcoords.size(), r.mesh.vertexCount()) << p;
    }
  }
}

TEST(Ply, StanfordBunnyLoadsFast) {
  const fs::path p = dataDir() / "meshes/stanford_bunny/bun_zipper.ply";
  const auto t0 = std::chrono::steady_clock::now();
  const PlyResult r = loadPly(p.string());
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  ASSERT_TRUE(r.ok) << r.error;
  EXPECT_EQ(r.mesh.vertexCount(), 35947u);
  EXPECT_EQ(r.mesh.triangleCount(), 69451u);
  RecordProperty("load_ms", std::to_string(ms));
  std::printf("bun_zipper.ply loaded in %.1f ms\n", ms);  // a figure, not an assertion
}

TEST(Ply, VariantsReadCorrectly) {
  const fs::path d = dataDir() / "meshes";
  {
    // The binary body starts with 0x0A: v0.x = 5.967534.
    const PlyResult r = loadPly((d / "assimp/cube_binary_starts_with_nl.ply").string());
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_FLOAT_EQ(r.mesh.positions[0].x, 5.967534f);
    EXPECT_EQ(r.mesh.triangleCount(), 12u);  // 6 quads
  }
  {
    // Face element before vertex; doubles; pentagons: 32 + 6·2 + 12·3 triangles.
    for (const char* f : {"happly/platonic_shelf.ply", "happly/platonic_shelf_ascii.ply", "happly/platonic_shelf_big_endian.ply"}) {
      const PlyResult r = loadPly((d / f).string());
      ASSERT_TRUE(r.ok) << r.error;
      EXPECT_EQ(r.mesh.triangleCount(), 32u + 12u + 36u) << f;
    }
    const PlyResult le = loadPly((d / "happly/platonic_shelf.ply").string());
    const PlyResult be = loadPly((d / "happly/platonic_shelf_big_endian.ply").string());
    ASSERT_EQ(le.mesh.vertexCount(), be.mesh.vertexCount());
    for (size_t i = 0; i < le.mesh.vertexCount(); ++i) EXPECT_EQ(le.mesh.positions[i].x, be.mesh.positions[i].x);
  }
  {
    // CR-only header, uchar colours, an extra `material` element.
    const PlyResult r = loadPly((d / "draco/Box.ply").string());
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.mesh.triangleCount(), 4u + 8u);
    ASSERT_FALSE(r.mesh.colors.empty());
    for (const auto& c : r.mesh.colors) EXPECT_LE(c.x, 1.0f);
  }
  {
    const PlyResult r = loadPly((d / "assimp/float-color.ply").string());
    ASSERT_TRUE(r.ok) << r.error;
    ASSERT_EQ(r.mesh.colors.size(), 3u);
    EXPECT_LE(r.mesh.colors[0].w, 1.0f);
  }
  {
    const PlyResult r = loadPly((d / "assimp/points.ply").string());
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.mesh.triangleCount(), 0u);
    EXPECT_EQ(r.mesh.normals.size(), 4u);
  }
  {
    // inf literals load; bounds ignore them.
    const PlyResult r = loadPly((d / "draco/float_inf_point_cloud.ply").string());
    ASSERT_TRUE(r.ok) << r.error;
    bool sawInf = false;
    for (const auto& p : r.mesh.positions) sawInf = sawInf || std::isinf(p.x) || std::isinf(p.y) || std::isinf(p.z);
    EXPECT_TRUE(sawInf);
    const Bounds b = r.mesh.bounds();
    EXPECT_TRUE(!b.valid || std::isfinite(b.largestSide()));
  }
  {
    // Per-vertex s/t and per-corner texcoord lists, TextureFile comments.
    const PlyResult uv = loadPly((d / "assimp/cube_uv.ply").string());
    ASSERT_TRUE(uv.ok) << uv.error;
    EXPECT_EQ(uv.mesh.texcoords.size(), uv.mesh.vertexCount());
    const PlyResult wedge = loadPly((d / "meshlab/TextureDouble.ply").string());
    ASSERT_TRUE(wedge.ok) << wedge.error;
    EXPECT_EQ(wedge.mesh.texcoords.size(), wedge.mesh.vertexCount());
    ASSERT_EQ(wedge.mesh.textureFiles.size(), 2u);
    EXPECT_EQ(wedge.mesh.textureFiles[0], "TextureDouble_A.png");  // <this> replaced
  }
  {
    // A header line without a keyword is skipped with a warning.
    const PlyResult r = loadPly((d / "assimp/Wuson.ply").string());
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_FALSE(r.info.warnings.empty());
  }
}

// Each malformed file: rejected with a message naming the problem, or loaded
// as a documented tolerance.
TEST(Ply, MalformedFilesAreRejectedOrToleratedAsDocumented) {
  struct Expect {
    const char* file;
    bool loads;
    const char* message;  // part of the error (or of a warning, when it loads)
  };
  const Expect table[] = {
      {"assimp-nonbsd/ant-half.ply", false, "the file ends"},                  // truncated ASCII
      {"assimp/crash-30d6d0f7c529b3b66b4131700b7a4580cd7082df.ply", false, ""},  // fuzzer bytes in the header
      {"assimp/empty.ply", false, "empty"},
      {"assimp/issue623.ply", false, "expected an integer"},           // a list the data does not have
      {"assimp/malformed_face_texcoord_oob.ply", true, "fewer than 3 corners"},  // tolerated: the face is dropped
      {"assimp/payload_JVN42386607", false, "got 'format ascii'"},      // `format ascii` without 1.0
      {"kdtree-raytracer/bun_zipper_res4.ply", false, "expected"},     // comments in the body
      {"ply-rs/single_elements_err_ascii.ply", false, "declares 2 items"},  // caught by the count check
      {"pytinybvh/sneks.ply", false, "Git LFS"},
      {"sgl-opengl-pipeline/beethoven.ply", false, "end_header"},
      {"stan_bun/box.ply", false, "format"},                           // `{ ... }` notes in the header
      {"trimesh/fuze_ascii.ply", false, ""},                           // undeclared columns desync the tokens
  };
  const fs::path d = dataDir() / "malformed";
  size_t seen = 0;
  for (const Expect& e : table) {
    const PlyResult r = loadPly((d / e.file).string());
    ++seen;
    EXPECT_EQ(r.ok, e.loads) << e.file << ": " << r.error;
    if (!e.loads) {
      EXPECT_NE(r.error.find(e.file), std::string::npos) << "the error names the file: " << r.error;
      EXPECT_NE(r.error.find(e.message), std::string::npos) << e.file << ": " << r.error;
      EXPECT_GT(r.error.size(), std::strlen(e.file) + 10) << r.error;
    } else {
      bool warned = false;
      for (const auto& w : r.info.warnings) warned = warned || w.find(e.message) != std::string::npos;
      EXPECT_TRUE(warned) << e.file;
    }
  }
  EXPECT_EQ(seen, plyFiles(d).size()) << "every malformed file has an expectation";
}

PlyResult parse(const std::string& text) { return parsePly(std::as_bytes(std::span(text.data(), text.size())), "test.ply"); }

TEST(Ply, CountsAreCheckedBeforeAllocating) {
  // A binary file that claims 2^40 vertices is rejected at once.
  std::string t = "ply\nformat binary_little_endian 1.0\nelement vertex 1099511627776\nproperty float x\nend_header\n";
  t += std::string(16, '\0');
  const PlyResult r = parse(t);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("more than the 16 bytes left"), std::string::npos) << r.error;
  // A list count far beyond the data.
  std::string u = "ply\nformat binary_little_endian 1.0\nelement face 1\nproperty list uint int vertex_indices\nend_header\n";
  const uint32_t huge = 4000000000u;
  u.append(reinterpret_cast<const char*>(&huge), 4);
  const PlyResult q = parse(u);
  EXPECT_FALSE(q.ok);
  EXPECT_NE(q.error.find("impossible"), std::string::npos) << q.error;
  EXPECT_NE(q.error.find("byte"), std::string::npos) << q.error;
  // Items without properties take no bytes: a vertex element of 6.9e18 of
  // them is an error, not an allocation (found by the PLY fuzzer).
  const PlyResult e = parse("ply\nformat ascii 1.0\nelement vertex 6904088597503148032\nend_header\n");
  EXPECT_FALSE(e.ok);
  EXPECT_NE(e.error.find("declares 6904088597503148032 items but no properties"), std::string::npos) << e.error;
  // Other elements without properties are read as nothing.
  const PlyResult o = parse("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                            "element note 1000000000000\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_TRUE(o.ok) << o.error;
}

TEST(Ply, AsciiErrorsNameTheLine) {
  const PlyResult r = parse("ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty uchar red\nend_header\n1 2\n3 300\n");
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("line 8"), std::string::npos) << r.error;
  EXPECT_NE(r.error.find("300"), std::string::npos) << r.error;
  const PlyResult i = parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n1\n3 0 0 7\n");
  EXPECT_FALSE(i.ok);
  EXPECT_NE(i.error.find("vertex index 7 is out of range"), std::string::npos) << i.error;
  const PlyResult u = parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty quad x\nend_header\n1\n");
  EXPECT_FALSE(u.ok);
  EXPECT_NE(u.error.find("line 4: unknown type 'quad'"), std::string::npos) << u.error;
}

TEST(Ply, LineEndingsAndSpecialNumbers) {
  for (const char* eol : {"\n", "\r\n", "\r"}) {
    std::string t = "ply";
    for (const char* l : {"format ascii 1.0", "element vertex 3", "property float x", "property float y", "property float z",
                          "element face 1", "property list uchar int vertex_indices", "end_header", "+1.5 -2e-1 inf",
                          "0001 2 3", "4 5 6", "3 0 1 2"}) {
      t += eol;
      t += l;
    }
    const PlyResult r = parse(t);
    ASSERT_TRUE(r.ok) << r.error;
    EXPECT_EQ(r.mesh.positions[0].x, 1.5f);
    EXPECT_FLOAT_EQ(r.mesh.positions[0].y, -0.2f);
    EXPECT_TRUE(std::isinf(r.mesh.positions[0].z));
    EXPECT_EQ(r.mesh.positions[1].x, 1.0f);
    EXPECT_EQ(r.mesh.triangleCount(), 1u);
  }
}

TEST(Ply, ProceduralAndComputedNormals) {
  Mesh sphere = makeSphere(1.0f, 32, 16);
  EXPECT_GT(sphere.triangleCount(), 900u);
  // Outward winding: each face normal points away from the centre.
  for (size_t t = 0; t < sphere.indices.size(); t += 3) {
    const auto& a = sphere.positions[sphere.indices[t]];
    const auto& b = sphere.positions[sphere.indices[t + 1]];
    const auto& c = sphere.positions[sphere.indices[t + 2]];
    const Vec3<float> n = cross(b - a, c - a), centre = a + b + c;
    ASSERT_GT(dot(n, centre), -1e-5f * length(n) * length(centre)) << "triangle " << t / 3;
  }
  for (Mesh m : {makeTorus(1.0f, 0.3f, 24, 12), makeCube(2.0f), makeCylinder(0.5f, 2.0f, 20)}) {
    for (size_t t = 0; t < m.indices.size(); t += 3) {
      const auto& a = m.positions[m.indices[t]];
      const auto& b = m.positions[m.indices[t + 1]];
      const auto& c = m.positions[m.indices[t + 2]];
      const Vec3<float> n = cross(b - a, c - a);
      const Vec3<float> stored = m.normals[m.indices[t]] + m.normals[m.indices[t + 1]] + m.normals[m.indices[t + 2]];
      ASSERT_GT(dot(n, stored), 0.0f) << "winding disagrees with the normals at triangle " << t / 3;
    }
  }
  Mesh plane = makePlane(2.0f, 2.0f, 4);
  plane.normals.clear();
  computeNormals(plane);
  for (const auto& n : plane.normals) EXPECT_NEAR(n.y, 1.0f, 1e-6f);
  Mesh lonely;
  lonely.positions = {{0, 0, 0}};
  computeNormals(lonely);
  EXPECT_EQ(lonely.normals[0].z, 1.0f);  // no face: the fallback normal
  unitFit(sphere);
  const Bounds b = sphere.bounds();
  EXPECT_NEAR(b.largestSide(), 1.0f, 1e-6f);
  EXPECT_NEAR(b.center().x, 0.0f, 1e-6f);
}

// Extreme extents: one spanning ±3.4e38 (a float width overflows), one
// 1e-45 wide (a float reciprocal overflows); both fit the unit cube.
TEST(Ply, UnitFitTakesExtremeExtents) {
  for (float scale : {3.4e38f, 1e-45f, 1e-30f}) {
    SCOPED_TRACE(scale);
    Mesh m;
    m.positions = {{-scale, 0, 0}, {scale, 0, 0}, {0, scale, 0}};
    unitFit(m);
    const Bounds b = m.bounds();
    ASSERT_TRUE(b.valid);
    EXPECT_FLOAT_EQ(b.largestSide(), 1.0f);
    EXPECT_FLOAT_EQ(m.positions[0].x, -0.5f);
    EXPECT_FLOAT_EQ(m.positions[1].x, 0.5f);
    EXPECT_FLOAT_EQ(m.positions[2].y, 0.25f);  // y spans [0, scale] of the width 2·scale
  }
}

TEST(Ply, VerticesWithoutPositionsAreAnError) {
  const PlyResult r = parse("ply\nformat ascii 1.0\nelement vertex 3\nproperty float a\nproperty float b\nproperty float c\n"
                            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "test.ply: line 3: element 'vertex' has no x, y or z property: the vertices have no positions");
  // Some axes only (a flat point cloud): the others are 0, with a warning.
  const PlyResult flat = parse("ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n1 2\n");
  ASSERT_TRUE(flat.ok) << flat.error;
  ASSERT_EQ(flat.info.warnings.size(), 1u);
  EXPECT_EQ(flat.info.warnings[0], "line 3: element 'vertex' has no z (taken as 0)");
}

TEST(Ply, NonFinitePositionsAreAWarning) {
  const PlyResult r = parse("ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 1\nproperty list uchar int vertex_indices\nend_header\nnan 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n");
  ASSERT_TRUE(r.ok) << r.error;
  ASSERT_EQ(r.info.warnings.size(), 1u);
  EXPECT_EQ(r.info.warnings[0], "2 vertices with NaN or infinite positions (their triangles draw nothing)");
}

// Each element's name is checked against the others once (it was quadratic:
// 99,000 elements took 7.4 s).
TEST(Ply, ManyElementsParse) {
  std::string text = "ply\nformat ascii 1.0\n";
  for (int i = 0; i < 90000; ++i) text += "element e" + std::to_string(i) + " 0\n";
  text += "element vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement e7 0\nend_header\n";
  const PlyResult r = parse(text);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "test.ply: line 90007: element 'e7' is declared twice (first on line 10)");
}

// 1 byte a vertex in the file, 96 while read: the limit is checked before.
TEST(Ply, TheMemoryLimitIsCheckedBeforeAllocating) {
  std::string text = "ply\nformat binary_little_endian 1.0\nelement vertex 100000\nproperty uchar x\nend_header\n";
  text += std::string(100000, '\1');
  PlyResult r = parsePly(std::as_bytes(std::span(text.data(), text.size())), "x.ply", 4u << 20);
  EXPECT_FALSE(r.ok);
  EXPECT_EQ(r.error, "x.ply: line 3: element 'vertex' of 100000 vertices needs 9.2 MiB, more than the 4.0 MiB left of the memory limit");
  r = parsePly(std::as_bytes(std::span(text.data(), text.size())), "x.ply", 16u << 20);
  EXPECT_TRUE(r.ok) << r.error;
  // Faces grow their arrays no further than the limit allows.
  std::string faces = "ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                      "element face 200000\nproperty list uchar uchar vertex_indices\nend_header\n";
  faces += std::string(36, '\0');
  for (int f = 0; f < 200000; ++f) faces += std::string("\x03\x00\x01\x02", 4);
  r = parsePly(std::as_bytes(std::span(faces.data(), faces.size())), "f.ply", 8u << 20);
  EXPECT_FALSE(r.ok);
  EXPECT_NE(r.error.find("the faces' corners need more than the 8.0 MiB memory limit allows"), std::string::npos) << r.error;
  r = parsePly(std::as_bytes(std::span(faces.data(), faces.size())), "f.ply", 64u << 20);
  EXPECT_TRUE(r.ok) << r.error;
}

}  // namespace
}  // namespace softvk::scene
