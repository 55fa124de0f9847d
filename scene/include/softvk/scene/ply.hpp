// PLY reader (Turk's format as real files use it; the variants and traps are
// catalogued in ../shared/data/README.md).
//
// Handles ASCII, binary little and big endian; the 16 type names; any element
// order; extra elements and properties (skipped); lists of any count and index
// type; polygons (fan-triangulated) and tristrips; LF, CR LF and CR line ends;
// a binary body that starts with a newline byte; normals; colours (integer or
// float, `red`/`r`/`diffuse_red`/`color_0`, 3DGS `f_dc_*`); texture
// coordinates (s/t, u/v, texture_u/texture_v, texture_s/texture_t, tx/ty, and
// per-corner `texcoord` lists); `comment TextureFile`.
//
// Untrusted input: every count is checked against the bytes left in the file
// before anything is allocated; numbers are range-checked against their
// declared type; every index is checked against the vertex count. Errors name
// the line (ASCII and header) or byte offset (binary) and what was expected.
// Tolerated oddities (unknown header lines, faces with fewer than 3 corners,
// texcoord lists of the wrong length, data after the last element) load with
// a warning.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "softvk/scene/mesh.hpp"

namespace softvk::scene {

struct PlyInfo {
  std::string format;                 // "ascii", "binary_little_endian", "binary_big_endian"
  uint64_t declaredVertices = 0;      // count of the `vertex` (or `point`) element
  uint64_t declaredFaces = 0;         // count of the `face` (or `tristrips`) element
  uint64_t verticesRead = 0;          // vertex items read (before per-corner UVs split vertices)
  uint64_t facesRead = 0;             // face items read (polygons, any corner count)
  std::vector<std::string> warnings;  // tolerated problems, each naming its line or offset
};

struct PlyResult {
  bool ok = false;
  std::string error;  // when !ok: "<file>: line 12: ..." or "<file>: byte 345: ..."
  Mesh mesh;
  PlyInfo info;
};

// `name` is used in messages and for the `<this>` TextureFile placeholder.
// memoryLimit: the bytes the reader may allocate (loadPly: the file's
// included); going over it is an error naming the element, before the
// allocation.
PlyResult parsePly(std::span<const std::byte> data, const std::string& name, uint64_t memoryLimit = UINT64_MAX);
PlyResult loadPly(const std::string& path, uint64_t memoryLimit = UINT64_MAX);

}  // namespace softvk::scene
