// Shows one finished image in a Window until it is closed.
#include "drivers/display/image_window.h"

#include "drivers/display/window.h"

#include <SDL.h>

#include <cstdlib>

namespace vista {

bool display_available() {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) return false;
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0) return false;
  SDL_QuitSubSystem(SDL_INIT_VIDEO);
  if (SDL_WasInit(SDL_INIT_EVERYTHING) == 0) SDL_Quit();  // and its D-Bus connection
  return true;
}

void show_image(const RgbImage& image, const std::string& title, double timeout_s) {
  Window window(title, image.width, image.height);
  const Uint64 start = SDL_GetTicks64();
  for (;;) {
    if (window.poll().quit) return;
    window.present(image);
    if (timeout_s > 0.0 && double(SDL_GetTicks64() - start) / 1000.0 >= timeout_s) return;
    SDL_Delay(16);
  }
}

}  // namespace vista
