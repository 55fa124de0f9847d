// Triangle meshes: what the PLY reader and the procedural generators
// produce and what scenes draw. Positions in object space; optional
// per-vertex normals, colours (RGBA in [0,1]) and texture coordinates (PLY
// convention: origin at the bottom-left of the image); triangles as index
// triples, counter-clockwise seen from outside.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "softvk/pipeline/math.hpp"

namespace softvk::scene {

struct Bounds {
  Vec3<float> lo{0, 0, 0}, hi{0, 0, 0};
  bool valid = false;  // false when there are no finite positions
  Vec3<float> center() const { return (lo + hi) * 0.5f; }
  float largestSide() const;
};

struct Mesh {
  std::vector<Vec3<float>> positions;
  std::vector<Vec3<float>> normals;    // empty or one per position
  std::vector<Vec4<float>> colors;     // empty or one per position
  std::vector<Vec2<float>> texcoords;  // empty or one per position
  std::vector<uint32_t> indices;       // 3 per triangle
  std::vector<Vec4<float>> faceColors; // empty or one per triangle
  std::vector<std::string> textureFiles;  // from `comment TextureFile`, in order

  size_t vertexCount() const { return positions.size(); }
  size_t triangleCount() const { return indices.size() / 3; }
  // Bounds over the finite positions referenced or not.
  Bounds bounds() const;
};

// Area-weighted vertex normals: each triangle adds its unnormalized face
// normal (twice its area) to its corners; zero-length results fall back to
// (0,0,1), as shading.md §2 says for a degenerate face normal.
void computeNormals(Mesh& mesh);

enum class TexGen { None, Planar, Spherical, Cylindrical };

// Texture coordinates generated per vertex in object space relative to the
// bounding box (shading.md §6): planar (projection along `axis`, 0 x 1 y 2 z,
// the box mapped to [0,1]), spherical (u = 0.5 + atan2(z,x)/2π, v = 0.5 +
// asin(y/|p|)/π), cylindrical (u as spherical, v = (y - lo.y)/(hi.y - lo.y)).
void generateTexcoords(Mesh& mesh, TexGen gen, int axis = 1);

// shading.md §1 unit fit: P' = (P - centre)/largest side.
void unitFit(Mesh& mesh);

// Procedural meshes, centred at the origin, outward counter-clockwise
// winding, with normals and texture coordinates. `stop`, if given, is asked
// once per row of the grid (and every 64k triangles after it): when it
// returns true, generation ends and the mesh returned is empty.
using StopRequested = std::function<bool()>;
Mesh makeSphere(float radius, uint32_t slices, uint32_t stacks, const StopRequested& stop = {});
Mesh makeTorus(float majorRadius, float minorRadius, uint32_t majorSegments, uint32_t minorSegments, const StopRequested& stop = {});
Mesh makeCube(float size);
Mesh makePlane(float width, float depth, uint32_t divisions, const StopRequested& stop = {});  // in y = 0, facing +y
Mesh makeCylinder(float radius, float height, uint32_t slices, const StopRequested& stop = {});

}  // namespace softvk::scene
