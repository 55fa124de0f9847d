// The window: SDL2 events turned into requests for the render thread, and
// its frames shown through a streaming texture.
#include "softvk/viewer/view.hpp"

#include <SDL.h>
#include <backends/imgui_impl_sdl.h>
#include <imgui.h>

#include <algorithm>
#include <cstdio>
#include <deque>
#include <fstream>
#include <sstream>

#include "imgui_backend.hpp"
#include "render_thread.hpp"
#include "softvk/scene/image_file.hpp"
#include "softvk/viewer/orbit_camera.hpp"

namespace softvk::viewer {
namespace {

struct ModeKey {
  SDL_Keycode key;
  std::optional<scene::ShadingMode> mode;
  const char* name;
};
const ModeKey kModeKeys[] = {
    {SDLK_0, std::nullopt, "each object's own"},        {SDLK_1, scene::ShadingMode::Wireframe, "wireframe"},
    {SDLK_2, scene::ShadingMode::HiddenLine, "hidden-line"}, {SDLK_3, scene::ShadingMode::Constant, "constant"},
    {SDLK_4, scene::ShadingMode::Flat, "flat"},           {SDLK_5, scene::ShadingMode::Gouraud, "gouraud"},
    {SDLK_6, scene::ShadingMode::Phong, "phong"},         {SDLK_7, scene::ShadingMode::Cel, "cel"},
};

// The window, its renderer and the texture frames are copied into.
struct Window {
  SDL_Window* window = nullptr;
  SDL_Renderer* renderer = nullptr;
  SDL_Texture* texture = nullptr;
  uint32_t textureWidth = 0, textureHeight = 0;
  ~Window() {
    if (texture) SDL_DestroyTexture(texture);
    if (renderer) SDL_DestroyRenderer(renderer);
    if (window) SDL_DestroyWindow(window);
  }
};

class Viewer {
 public:
  Viewer(const scene::Scene& scene, const ViewOptions& options)
      : options_(options), frameEvent_(SDL_RegisterEvents(1)), thread_(scene, [this] { wake(); }) {
    camera_ = OrbitCamera(thread_.initialCamera());
    request_.camera = camera_.camera();
    request_.threads = options.threads;
    request_.pcf = thread_.scenePcf();
    request_.width = options.width;
    request_.height = options.height;
  }

  int run();

 private:
  void wake() const {
    SDL_Event e{};
    e.type = frameEvent_;
    SDL_PushEvent(&e);
  }
  void changed() {
    ++request_.serial;
    request_.camera = camera_.camera();
    thread_.request(request_);
  }
  bool open();
  void handle(const SDL_Event& e, bool& quit);
  void input(const SDL_Event& e, bool& quit);
  void present();
  void drawHud();
  void key(SDL_Keycode k, bool& quit);
  void show(Frame f);
  void saveScreenshot(const std::string& path, uint32_t fromRow = 0);
  void saveDepth(const std::string& path);
  void saveWindowPixels(const std::string& path, uint32_t fromRow = 0);
  bool scriptStep(bool& quit);

  ViewOptions options_;
  Uint32 frameEvent_;
  RenderThread thread_;
  Window w_;
  OrbitCamera camera_;
  Request request_;
  std::optional<Frame> shown_;  // the frame on screen
  bool dragging_[3] = {false, false, false};  // left, middle, right
  int shots_ = 0;
  bool wantDepthShot_ = false;
  std::string depthPath_;  // where the depth shot goes (empty: the next numbered name)
  std::deque<std::string> script_;
  std::unique_ptr<ImGuiRenderer> hud_;
  bool hudOn_ = true;
  std::vector<uint8_t> composed_;          // the frame with the display over it
  std::deque<std::pair<double, double>> times_;  // (when, ms) of the frames of the last second
  std::optional<Comparison> comparison_;  // the last compare, shown until the view changes
  void* comparisonImages_[3] = {nullptr, nullptr, nullptr};  // softvk, lavapipe, heatmap
  bool comparisonOnHud_ = false;  // the comparison window was in the last display frame
  void drawComparison();
  void compare();
  int benchLeft_ = 0, benchFrames_ = 0;  // the script's bench: frames still to come, and in all
  Uint64 benchStart_ = 0;
};

bool Viewer::open() {
  w_.window = SDL_CreateWindow("softvk view", SDL_WINDOWPOS_UNDEFINED, SDL_WINDOWPOS_UNDEFINED, static_cast<int>(options_.width),
                               static_cast<int>(options_.height), SDL_WINDOW_RESIZABLE);
  if (!w_.window) return false;
  // No GPU API: SDL's software renderer copies the frame to the window.
  w_.renderer = SDL_CreateRenderer(w_.window, -1, SDL_RENDERER_SOFTWARE);
  if (!w_.renderer) return false;
  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini beside the user's files
  ImGui::StyleColorsDark();
  ImGui_ImplSDL2_InitForSDLRenderer(w_.window);
  std::string error;
  hud_ = ImGuiRenderer::create(1, error);
  if (!hud_) std::fprintf(stderr, "softvk view: no display: %s\n", error.c_str());
  return true;
}

void Viewer::show(Frame f) {
  if (!f.error.empty()) {
    std::fprintf(stderr, "softvk view: %s\n", f.error.c_str());
    SDL_SetWindowTitle(w_.window, ("softvk view: " + f.error).c_str());
    shown_ = std::move(f);
    return;
  }
  const double now = static_cast<double>(SDL_GetTicks64()) / 1000.0;
  times_.emplace_back(now, f.renderMs);
  while (!times_.empty() && times_.front().first < now - 1.0) times_.pop_front();
  char title[160];
  std::snprintf(title, sizeof title, "softvk view: %.2f ms, %llu triangles, %u thread(s), %ux%u (H: help)", f.renderMs,
                static_cast<unsigned long long>(f.triangles), request_.threads, f.width, f.height);
  SDL_SetWindowTitle(w_.window, title);
  if (f.comparison) {
    comparison_ = std::move(f.comparison);
    f.comparison.reset();
    request_.compare = false;
    std::string error;
    if (hud_ && comparison_->error.empty()) {
      comparisonImages_[0] = hud_->setImage(1, f.rgba, f.width, f.height, error);
      comparisonImages_[1] = hud_->setImage(2, comparison_->lavapipe, f.width, f.height, error);
      comparisonImages_[2] = hud_->setImage(3, comparison_->heatmap, f.width, f.height, error);
    }
    if (!comparison_->error.empty()) {
      std::fprintf(stderr, "softvk view: lavapipe: %s\n", comparison_->error.c_str());
    } else {
      std::printf("softvk view: compared with lavapipe: coverage mismatches %llu, within 1 LSB %.3f%%, max %.0f LSB\n",
                  static_cast<unsigned long long>(comparison_->coverageMismatches), comparison_->withinOneLsb * 100,
                  comparison_->maxDifference);
      std::fflush(stdout);
    }
  } else if (comparison_ && shown_ && f.serial != shown_->serial) {
    comparison_.reset();  // the view changed
  }
  shown_ = std::move(f);
  if (benchLeft_ > 0 && shown_->serial == request_.serial && --benchLeft_ > 0) {
    camera_.orbit(1.0f, 0.0f);
    changed();
  }
  present();
  if (benchFrames_ > 0 && benchLeft_ == 0) {
    const double seconds = double(SDL_GetPerformanceCounter() - benchStart_) / double(SDL_GetPerformanceFrequency());
    std::printf("softvk view: %d frames in %.3f s: %.1f fps (%ux%u, %u thread(s), display %s)\n", benchFrames_, seconds,
                benchFrames_ / seconds, request_.width, request_.height, request_.threads, hud_ && hudOn_ ? "on" : "off");
    std::fflush(stdout);
    benchFrames_ = 0;
  }
  if (wantDepthShot_ && !shown_->depth.empty()) {
    wantDepthShot_ = false;
    saveDepth(depthPath_.empty() ? options_.screenshotPrefix + "-" + std::to_string(shots_++) + "-depth.pfm" : depthPath_);
    depthPath_.clear();
    request_.wantDepth = false;
  }
}

// The frame on screen with the display drawn over it by softvk.
void Viewer::present() {
  if (!shown_ || shown_->rgba.empty()) return;
  const Frame& f = *shown_;
  if (!w_.texture || w_.textureWidth != f.width || w_.textureHeight != f.height) {
    if (w_.texture) SDL_DestroyTexture(w_.texture);
    w_.texture = SDL_CreateTexture(w_.renderer, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STREAMING, static_cast<int>(f.width),
                                   static_cast<int>(f.height));
    w_.textureWidth = f.width;
    w_.textureHeight = f.height;
  }
  composed_ = f.rgba;
  if (hud_ && hudOn_) {
    // An auto-sized window is measured in its first frame and drawn from
    // the second: when one may just have appeared (the first frame, the
    // comparison window), two ImGui frames, so that it is drawn at once.
    const bool appearing = ImGui::GetFrameCount() < 2 || comparison_.has_value() != comparisonOnHud_;
    comparisonOnHud_ = comparison_.has_value();
    for (int pass = appearing ? 0 : 1; pass < 2; ++pass) {
      ImGui_ImplSDL2_NewFrame();
      ImGui::GetIO().DisplaySize = ImVec2(float(f.width), float(f.height));
      ImGui::NewFrame();
      drawHud();
      ImGui::Render();
    }
    if (std::string e = hud_->render(*ImGui::GetDrawData(), composed_, f.width, f.height); !e.empty()) {
      std::fprintf(stderr, "softvk view: display: %s\n", e.c_str());
      hudOn_ = false;
    }
  }
  SDL_UpdateTexture(w_.texture, nullptr, composed_.data(), static_cast<int>(f.width * 4));
  SDL_RenderClear(w_.renderer);
  SDL_RenderCopy(w_.renderer, w_.texture, nullptr, nullptr);
  SDL_RenderPresent(w_.renderer);
}

void Viewer::drawHud() {
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_Always);
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("softvk", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove);
  std::vector<double> ms;
  for (const auto& t : times_) ms.push_back(t.second);
  std::sort(ms.begin(), ms.end());
  const double median = ms.empty() ? 0.0 : ms[ms.size() / 2];
  ImGui::Text("%.2f ms per frame (median of the last second), %zu fps", median, ms.size());
  const SubmissionStatistics& st = shown_->statistics;
  ImGui::Text("front end %.2f ms, back end %.2f ms, of %.2f; %u thread(s), %ux%u", st.frontEndMs, st.backEndMs, st.totalMs,
              request_.threads, shown_->width, shown_->height);
  ImGui::Text("%llu triangles; all passes: %llu drawn, %llu set up, %llu quads shaded",
              static_cast<unsigned long long>(shown_->triangles), static_cast<unsigned long long>(st.primitivesAssembled),
              static_cast<unsigned long long>(st.primitivesSetUp), static_cast<unsigned long long>(st.quadsShaded));
  const scene::Camera c = request_.camera;
  ImGui::Text("eye %.2f %.2f %.2f  target %.2f %.2f %.2f", double(c.eye.x), double(c.eye.y), double(c.eye.z), double(c.target.x),
              double(c.target.y), double(c.target.z));
  int mode = 0;
  for (size_t i = 0; i < std::size(kModeKeys); ++i) {
    if (kModeKeys[i].mode == request_.mode) mode = int(i);
  }
  bool again = false;
  for (size_t i = 0; i < std::size(kModeKeys); ++i) {
    if (i % 4 != 0) ImGui::SameLine();
    again |= ImGui::RadioButton(kModeKeys[i].name, &mode, int(i));
  }
  request_.mode = kModeKeys[size_t(mode)].mode;
  again |= ImGui::Checkbox("shadows (L)", &request_.shadows);
  ImGui::SameLine();
  again |= ImGui::Checkbox("PCF (P)", &request_.pcf);
  ImGui::TextUnformatted("drag: orbit, right drag: pan, wheel: zoom, F frame, R reset, S/D save, F1 display");
  const bool compareNow = ImGui::Button("Compare with lavapipe (C)");
  ImGui::End();
  if (comparison_) drawComparison();
  if (compareNow) compare();
  if (again) changed();
}

void Viewer::compare() {
  request_.compare = true;
  changed();
}

// softvk's frame, lavapipe's and the difference side by side, with softvk compare's figures.
void Viewer::drawComparison() {
  const Comparison& c = *comparison_;
  ImGui::SetNextWindowPos(ImVec2(8, float(shown_->height) - 8), ImGuiCond_Always, ImVec2(0, 1));
  ImGui::SetNextWindowBgAlpha(0.85f);
  ImGui::Begin("compared with lavapipe", nullptr, ImGuiWindowFlags_AlwaysAutoResize | ImGuiWindowFlags_NoMove);
  if (!c.error.empty()) {
    ImGui::Text("lavapipe: %s", c.error.c_str());
  } else {
    ImGui::Text("%s", c.device.c_str());
    ImGui::Text("coverage mismatches %llu, within 1 LSB %.3f%% of covered, max %.0f LSB", static_cast<unsigned long long>(c.coverageMismatches),
                c.withinOneLsb * 100, c.maxDifference);
    const float w = float(shown_->width) / 4, h = float(shown_->height) / 4;
    const char* names[3] = {"softvk", "lavapipe", "difference"};
    for (int i = 0; i < 3; ++i) {
      if (i > 0) ImGui::SameLine();
      ImGui::BeginGroup();
      ImGui::TextUnformatted(names[i]);
      if (comparisonImages_[i] != nullptr) ImGui::Image(comparisonImages_[i], ImVec2(w, h));
      ImGui::EndGroup();
    }
  }
  ImGui::End();
}

// Rows fromRow.. of an RGBA8 image (all of it for 0).
std::span<const uint8_t> rowsFrom(const std::vector<uint8_t>& rgba, uint32_t width, uint32_t height, uint32_t& fromRow) {
  fromRow = std::min(fromRow, height);
  return std::span(rgba).subspan(size_t(fromRow) * width * 4);
}

void Viewer::saveScreenshot(const std::string& path, uint32_t fromRow) {
  std::string error;
  if (!shown_ || shown_->rgba.empty() ||
      !scene::writePng(path, shown_->width, shown_->height - std::min(fromRow, shown_->height),
                       rowsFrom(shown_->rgba, shown_->width, shown_->height, fromRow), &error)) {
    std::fprintf(stderr, "softvk view: screenshot %s: %s\n", path.c_str(), shown_ ? error.c_str() : "no frame yet");
    return;
  }
  const scene::Camera c = request_.camera;
  std::printf("softvk view: wrote %s (%ux%u) eye %.9g %.9g %.9g target %.9g %.9g %.9g\n", path.c_str(), shown_->width, shown_->height,
              double(c.eye.x), double(c.eye.y), double(c.eye.z), double(c.target.x), double(c.target.y), double(c.target.z));
  std::fflush(stdout);
}

void Viewer::saveDepth(const std::string& path) {
  std::string error;
  if (!scene::writePfm(path, shown_->width, shown_->height, shown_->depth, &error)) {
    std::fprintf(stderr, "softvk view: depth %s: %s\n", path.c_str(), error.c_str());
    return;
  }
  std::printf("softvk view: wrote %s\n", path.c_str());
  std::fflush(stdout);
}

void Viewer::saveWindowPixels(const std::string& path, uint32_t fromRow) {
  int ww = 0, wh = 0;
  SDL_GetRendererOutputSize(w_.renderer, &ww, &wh);
  std::vector<uint8_t> rgba(size_t(ww) * size_t(wh) * 4);
  if (SDL_RenderReadPixels(w_.renderer, nullptr, SDL_PIXELFORMAT_ABGR8888, rgba.data(), ww * 4) != 0 ||
      !scene::writePng(path, uint32_t(ww), uint32_t(wh) - std::min(fromRow, uint32_t(wh)), rowsFrom(rgba, uint32_t(ww), uint32_t(wh), fromRow))) {
    std::fprintf(stderr, "softvk view: window pixels %s: %s\n", path.c_str(), SDL_GetError());
    return;
  }
  std::printf("softvk view: wrote %s (%dx%d, the window)\n", path.c_str(), ww, wh);
  std::fflush(stdout);
}

void Viewer::key(SDL_Keycode k, bool& quit) {
  for (const ModeKey& m : kModeKeys) {
    if (k == m.key) {
      request_.mode = m.mode;
      return changed();
    }
  }
  switch (k) {
    case SDLK_ESCAPE:
    case SDLK_q: quit = true; return;
    case SDLK_f: camera_.frame(thread_.boundsCentre(), thread_.boundsRadius()); return changed();
    case SDLK_r: camera_ = OrbitCamera(thread_.initialCamera()); return changed();
    case SDLK_F1: hudOn_ = !hudOn_; return present();
    case SDLK_h: std::printf("%s", controlsText().c_str()); std::fflush(stdout); return;
    case SDLK_l: request_.shadows = !request_.shadows; return changed();
    case SDLK_p: request_.pcf = !request_.pcf; return changed();
    case SDLK_t: request_.filter = request_.filter == 2 ? -1 : request_.filter + 1; return changed();
    case SDLK_o: request_.lod = request_.lod == LodPrecision::Exact ? LodPrecision::FastLog2 : LodPrecision::Exact; return changed();
    case SDLK_n: {
      const uint32_t n = std::max(1u, std::thread::hardware_concurrency());
      request_.threads = request_.threads == 1 ? std::min(2u, n) : request_.threads == 2 && n > 2 ? n : 1;
      return changed();
    }
    case SDLK_c: return compare();
    case SDLK_s: return saveScreenshot(options_.screenshotPrefix + "-" + std::to_string(shots_++) + ".png");
    case SDLK_d:
      wantDepthShot_ = true;
      request_.wantDepth = true;
      return changed();
    default: return;
  }
}

void Viewer::handle(const SDL_Event& e, bool& quit) {
  if (e.type == frameEvent_) {
    if (std::optional<Frame> f = thread_.take()) show(std::move(*f));
    return;
  }
  if (hud_ && hudOn_) {
    ImGui_ImplSDL2_ProcessEvent(&e);
    const ImGuiIO& io = ImGui::GetIO();
    const bool mouse = e.type == SDL_MOUSEMOTION || e.type == SDL_MOUSEBUTTONDOWN || e.type == SDL_MOUSEWHEEL;
    const bool keys = e.type == SDL_KEYDOWN;
    if ((mouse && io.WantCaptureMouse && !dragging_[0] && !dragging_[1] && !dragging_[2]) || (keys && io.WantCaptureKeyboard)) {
      present();  // the display reacts (hover, clicks)
      return;
    }
  }
  input(e, quit);
  if (e.type == SDL_MOUSEMOTION || e.type == SDL_MOUSEBUTTONDOWN || e.type == SDL_MOUSEBUTTONUP) present();
}

void Viewer::input(const SDL_Event& e, bool& quit) {
  switch (e.type) {
    case SDL_QUIT: quit = true; return;
    case SDL_KEYDOWN: return key(e.key.keysym.sym, quit);
    case SDL_MOUSEBUTTONDOWN:
    case SDL_MOUSEBUTTONUP:
      if (e.button.button >= 1 && e.button.button <= 3) dragging_[e.button.button - 1] = e.type == SDL_MOUSEBUTTONDOWN;
      return;
    case SDL_MOUSEMOTION:
      if (dragging_[0]) {
        camera_.orbit(float(e.motion.xrel), float(e.motion.yrel));
        changed();
      } else if (dragging_[1] || dragging_[2]) {
        camera_.pan(float(e.motion.xrel), float(e.motion.yrel), float(request_.height));
        changed();
      }
      return;
    case SDL_MOUSEWHEEL: camera_.zoom(float(e.wheel.y)); return changed();
    case SDL_WINDOWEVENT:
      if (e.window.event == SDL_WINDOWEVENT_SIZE_CHANGED && e.window.data1 > 0 && e.window.data2 > 0) {
        request_.width = uint32_t(e.window.data1);
        request_.height = uint32_t(e.window.data2);
        changed();
      } else if (e.window.event == SDL_WINDOWEVENT_EXPOSED && shown_) {
        SDL_RenderPresent(w_.renderer);
      }
      return;
    default: return;
  }
}

// One scripted command, turned into the events a user's input makes and
// handled as those are (or, for the files, what the keys do); false on a
// command it does not know.
bool Viewer::scriptStep(bool& quit) {
  std::istringstream line(script_.front());
  script_.pop_front();
  std::string cmd, arg;
  line >> cmd;
  SDL_Event e{};
  if (cmd == "drag") {
    float dx = 0, dy = 0;
    line >> arg >> dx >> dy;
    const Uint8 button = arg == "right" ? SDL_BUTTON_RIGHT : arg == "middle" ? SDL_BUTTON_MIDDLE : SDL_BUTTON_LEFT;
    e.type = SDL_MOUSEBUTTONDOWN;
    e.button.button = button;
    handle(e, quit);
    e = {};
    e.type = SDL_MOUSEMOTION;
    e.motion.xrel = int(dx);
    e.motion.yrel = int(dy);
    e.motion.state = SDL_BUTTON(button);
    handle(e, quit);
    e = {};
    e.type = SDL_MOUSEBUTTONUP;
    e.button.button = button;
    handle(e, quit);
  } else if (cmd == "wheel") {
    e.type = SDL_MOUSEWHEEL;
    line >> e.wheel.y;
    handle(e, quit);
  } else if (cmd == "key") {
    line >> arg;
    e.type = SDL_KEYDOWN;
    e.key.keysym.sym = SDL_GetKeyFromName(arg.c_str());
    if (e.key.keysym.sym == SDLK_UNKNOWN) return std::fprintf(stderr, "softvk view: script: unknown key '%s'\n", arg.c_str()), false;
    handle(e, quit);
  } else if (cmd == "resize") {
    int width = 0, height = 0;
    line >> width >> height;
    SDL_SetWindowSize(w_.window, width, height);
    e.type = SDL_WINDOWEVENT;
    e.window.event = SDL_WINDOWEVENT_SIZE_CHANGED;
    e.window.data1 = width;
    e.window.data2 = height;
    handle(e, quit);
  } else if (cmd == "screenshot" && line >> arg) {
    uint32_t fromRow = 0;
    line >> fromRow;
    saveScreenshot(arg, fromRow);
  } else if (cmd == "depth" && line >> arg) {
    depthPath_ = arg;
    wantDepthShot_ = request_.wantDepth = true;
    changed();
  } else if (cmd == "window" && line >> arg) {
    uint32_t fromRow = 0;
    line >> fromRow;
    saveWindowPixels(arg, fromRow);
  } else if (cmd == "bench") {
    // N frames while the camera orbits a pixel per frame, the next frame
    // requested as soon as one arrives (the render thread renders it while
    // the window shows the last), then the frame rate.
    line >> benchLeft_;
    benchLeft_ = std::clamp(benchLeft_, 1, 100000);
    benchFrames_ = benchLeft_;
    benchStart_ = SDL_GetPerformanceCounter();
    camera_.orbit(1.0f, 0.0f);
    changed();
  } else if (cmd == "quit") {
    e.type = SDL_QUIT;
    handle(e, quit);
  } else {
    std::fprintf(stderr, "softvk view: script: cannot read '%s'\n", line.str().c_str());
    return false;
  }
  return true;
}

int Viewer::run() {
  if (!thread_.startError().empty()) {
    std::fprintf(stderr, "softvk view: %s\n", thread_.startError().c_str());
    return 1;
  }
  if (!open()) {
    std::fprintf(stderr, "softvk view: cannot open a window: %s\n", SDL_GetError());
    return 1;
  }
  if (!options_.script.empty()) {
    std::ifstream in(options_.script);
    if (!in) {
      std::fprintf(stderr, "softvk view: cannot read the script %s\n", options_.script.c_str());
      return 1;
    }
    for (std::string line; std::getline(in, line);) {
      if (!line.empty() && line[0] != '#') script_.push_back(line);
    }
  }
  changed();
  bool quit = false;
  while (!quit) {
    SDL_Event e;
    // Idle until something happens; a script goes on when the last request's frame is shown.
    if (!script_.empty() && shown_ && shown_->serial == request_.serial && benchLeft_ == 0) {
      if (!scriptStep(quit)) return 1;
      while (!quit && SDL_PollEvent(&e)) handle(e, quit);
      continue;
    }
    if (SDL_WaitEvent(&e)) handle(e, quit);
  }
  return 0;
}

}  // namespace

std::string controlsText() {
  return "softvk view controls:\n"
         "  left drag          orbit around the target\n"
         "  right/middle drag  pan\n"
         "  wheel              zoom\n"
         "  F / R              frame the scene / reset the camera\n"
         "  0                  every object its own mode\n"
         "  1..7               wireframe, hidden-line, constant, flat, gouraud, phong, cel for every object\n"
         "  L / P              shadows on/off, PCF on/off\n"
         "  T                  texture filter: the scene's, nearest, bilinear, trilinear\n"
         "  O                  LOD precision: exact / fast (lavapipe's)\n"
         "  N                  threads: 1, 2, all\n"
         "  S / D              screenshot (PNG) / depth buffer (PFM)\n"
         "  C                  compare the view with lavapipe (figures and images on the display)\n"
         "  F1                 the display (heads-up, drawn by softvk) on/off\n"
         "  H                  print these controls\n"
         "  Q, Esc             quit\n";
}

int runViewer(const scene::Scene& scene, const ViewOptions& options) {
  if (SDL_Init(SDL_INIT_VIDEO) != 0) {
    std::fprintf(stderr, "softvk view: cannot start SDL video: %s\n", SDL_GetError());
    return 1;
  }
  int status;
  {
    Viewer v(scene, options);
    status = v.run();
  }
  if (ImGui::GetCurrentContext() != nullptr) {
    ImGui_ImplSDL2_Shutdown();
    ImGui::DestroyContext();
  }
  SDL_Quit();
  return status;
}

}  // namespace softvk::viewer
