// An SDL2 window that shows RGB frames and reports the mouse and keys since the last poll.
#pragma once

#include <functional>
#include <memory>
#include <string>

#include "core/image.h"

namespace vista {

// What the user did since the previous poll.
struct WindowInput {
  bool quit = false;              // window closed, Escape or Q
  double drag_x = 0, drag_y = 0;  // pixels dragged with the left button held
  double wheel = 0;               // scroll steps, positive away from the user
  char key = 0;                   // the last letter or digit pressed, lower case
};

class Window {
 public:
  // Throws std::runtime_error with SDL's message when no window can be made. Any SDL
  // renderer will do, the software one included, so displays without GL (Xvfb) work.
  Window(const std::string& title, int width, int height);
  ~Window();
  Window(const Window&) = delete;
  Window& operator=(const Window&) = delete;

  void present(const RgbImage& image);  // the image must have the window's size
  // With an on-screen panel: `panel` issues Dear ImGui calls between NewFrame and Render,
  // drawn over the image. The first call sets ImGui up for this window.
  void present(const RgbImage& image, const std::function<void()>& panel);
  // Mouse and keys the panel takes (ImGui wants them) are not reported here.
  WindowInput poll();

 private:
  struct Sdl;
  std::unique_ptr<Sdl> sdl_;
  int width_, height_;
};

}  // namespace vista
