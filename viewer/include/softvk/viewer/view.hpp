// softvk view: a window onto the renderer (SDL2). Each frame is rendered by
// softvk on a thread of its own and shown through a streaming texture; the
// window handles input meanwhile, and redraws only when something changed.
#pragma once

#include <cstdint>
#include <string>

#include "softvk/scene/scene.hpp"

namespace softvk::viewer {

struct ViewOptions {
  uint32_t width = 1024, height = 768;  // the window's and the render target's size at the start
  uint32_t threads = 2;
  // Scripted input, one command per line (tests; see docs/viewer.md): the
  // commands become the window's events. Empty: interactive.
  std::string script;
  std::string screenshotPrefix = "softvk-view";  // S writes <prefix>-N.png, D <prefix>-N-depth.pfm
};

// The controls, one per line, as the window's help lists them.
std::string controlsText();

// Runs the viewer on `scene` until the window closes: 0, or 1 with a
// message on stderr when the scene cannot be rendered or the window
// cannot be opened.
int runViewer(const scene::Scene& scene, const ViewOptions& options);

}  // namespace softvk::viewer
