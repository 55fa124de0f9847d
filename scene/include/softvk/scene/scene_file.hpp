// Scene files (JSON, docs/scene-format.md) to Scene. Unknown fields, wrong
// types and out-of-range values are errors naming the field's path, e.g.
// "objects[2].material.shininess: expected a number >= 0, got \"high\"".
#pragma once

#include <cstddef>
#include <string>

#include "softvk/scene/scene.hpp"

namespace softvk::scene {

struct SceneFileResult {
  bool ok = false;
  std::string error;
  Scene scene;
};

// Objects and arrays nest at most this deep (scene files need 5); a key may
// appear once per object; numbers must fit a 32-bit float.
inline constexpr size_t kMaxSceneNesting = 64;

SceneFileResult parseSceneJson(const std::string& text, const std::string& name, const std::string& baseDir);
SceneFileResult loadSceneFile(const std::string& path);
// A scene named on a command line: "demo" (the built-in scene), a PLY file
// (lit Phong, shading.md §1 framing), or a scene file.
SceneFileResult loadSceneArgument(const std::string& arg);

}  // namespace softvk::scene
