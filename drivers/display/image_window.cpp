// SDL2 window with a streaming texture holding one RGB image.
#include "drivers/display/image_window.h"

#include <SDL.h>

#include <cstdlib>
#include <stdexcept>

namespace vista {

bool display_available() {
  if (!std::getenv("DISPLAY") && !std::getenv("WAYLAND_DISPLAY")) return false;
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0) return false;
  SDL_QuitSubSystem(SDL_INIT_VIDEO);
  return true;
}

void show_image(const RgbImage& image, const std::string& title, double timeout_s) {
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0)
    throw std::runtime_error(std::string("SDL video: ") + SDL_GetError());
  struct Quit {
    ~Quit() { SDL_QuitSubSystem(SDL_INIT_VIDEO); }
  } quit;
  SDL_Window* win = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                                     image.width, image.height, 0);
  if (!win) throw std::runtime_error(std::string("SDL window: ") + SDL_GetError());
  SDL_ClearError();
  // Any renderer will do, software included: displays without GL (Xvfb, remote X) work too.
  SDL_Renderer* ren = SDL_CreateRenderer(win, -1, 0);
  if (!ren) ren = SDL_CreateRenderer(win, -1, SDL_RENDERER_SOFTWARE);
  SDL_Texture* tex = ren ? SDL_CreateTexture(ren, SDL_PIXELFORMAT_RGB24, SDL_TEXTUREACCESS_STATIC,
                                             image.width, image.height)
                         : nullptr;
  if (!tex) {
    const std::string err = SDL_GetError();
    if (ren) SDL_DestroyRenderer(ren);
    SDL_DestroyWindow(win);
    throw std::runtime_error("SDL renderer: " + err);
  }
  SDL_UpdateTexture(tex, nullptr, image.rgb.data(), image.width * 3);
  const Uint64 start = SDL_GetTicks64();
  bool running = true;
  while (running) {
    SDL_Event e;
    while (SDL_PollEvent(&e)) {
      if (e.type == SDL_QUIT) running = false;
      if (e.type == SDL_KEYDOWN && (e.key.keysym.sym == SDLK_ESCAPE || e.key.keysym.sym == SDLK_q))
        running = false;
    }
    SDL_RenderClear(ren);
    SDL_RenderCopy(ren, tex, nullptr, nullptr);
    SDL_RenderPresent(ren);
    if (timeout_s > 0.0 && double(SDL_GetTicks64() - start) / 1000.0 >= timeout_s) running = false;
    SDL_Delay(16);
  }
  SDL_DestroyTexture(tex);
  SDL_DestroyRenderer(ren);
  SDL_DestroyWindow(win);
}

}  // namespace vista
