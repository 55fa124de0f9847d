// Dear ImGui's draw lists rendered by softvk: a client of the softvk API
// written as any Vulkan backend of ImGui is. Textured triangles with vertex
// colours (ImDrawVert: position, uv, RGBA8), 16-bit indices with vertex
// offsets, scissor rectangles, alpha blending and the font atlas as a
// texture; drawn over an RGBA8 frame.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "softvk/device.hpp"

struct ImDrawData;

namespace softvk::viewer {

class ImGuiRenderer {
 public:
  // Uploads the current ImGui context's font atlas; `error` says why not when it returns null.
  static std::unique_ptr<ImGuiRenderer> create(uint32_t threads, std::string& error);
  ~ImGuiRenderer();
  ImGuiRenderer(const ImGuiRenderer&) = delete;
  ImGuiRenderer& operator=(const ImGuiRenderer&) = delete;

  // An RGBA8 image (top row first) for ImGui::Image: `slot` 1..7 (each
  // call replaces that slot's image; the font is slot 0).
  void* setImage(uint32_t slot, const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, std::string& error);

  // Draws `data` over `rgba` (width·height·4 bytes, top row first) in place.
  // Empty, or what went wrong.
  std::string render(const ImDrawData& data, std::vector<uint8_t>& rgba, uint32_t width, uint32_t height);

 private:
  struct Impl;
  explicit ImGuiRenderer(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace softvk::viewer
