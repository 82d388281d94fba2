// SDL2 window, renderer and streaming texture; events folded into one WindowInput per poll.
#include "drivers/display/window.h"

#include "drivers/display/imgui_sdl_renderer.h"

#include <SDL.h>
#include <backends/imgui_impl_sdl.h>
#include <imgui.h>

#include <stdexcept>

namespace vista {

struct Window::Sdl {
  SDL_Window* window = nullptr;
  SDL_Renderer* renderer = nullptr;
  SDL_Texture* texture = nullptr;
  bool dragging = false;
  ImGuiContext* ui = nullptr;
  SDL_Texture* font = nullptr;
  ~Sdl() {
    if (ui) {
      ImGui_ImplSDL2_Shutdown();
      ImGui::DestroyContext(ui);
    }
    if (font) SDL_DestroyTexture(font);
    if (texture) SDL_DestroyTexture(texture);
    if (renderer) SDL_DestroyRenderer(renderer);
    if (window) SDL_DestroyWindow(window);
    SDL_QuitSubSystem(SDL_INIT_VIDEO);
    // The last SDL user out shuts SDL down, its D-Bus connection included (else leaked).
    if (SDL_WasInit(SDL_INIT_EVERYTHING) == 0) SDL_Quit();
  }
};

Window::Window(const std::string& title, int width, int height) : width_(width), height_(height) {
  if (SDL_InitSubSystem(SDL_INIT_VIDEO) != 0)
    throw std::runtime_error(std::string("SDL video: ") + SDL_GetError());
  sdl_ = std::make_unique<Sdl>();
  sdl_->window = SDL_CreateWindow(title.c_str(), SDL_WINDOWPOS_CENTERED, SDL_WINDOWPOS_CENTERED,
                                  width, height, 0);
  if (!sdl_->window) throw std::runtime_error(std::string("SDL window: ") + SDL_GetError());
  SDL_ClearError();
  sdl_->renderer = SDL_CreateRenderer(sdl_->window, -1, 0);
  if (!sdl_->renderer) sdl_->renderer = SDL_CreateRenderer(sdl_->window, -1, SDL_RENDERER_SOFTWARE);
  if (sdl_->renderer)
    sdl_->texture = SDL_CreateTexture(sdl_->renderer, SDL_PIXELFORMAT_RGB24,
                                      SDL_TEXTUREACCESS_STREAMING, width, height);
  if (!sdl_->texture) throw std::runtime_error(std::string("SDL renderer: ") + SDL_GetError());
}

Window::~Window() = default;

void Window::present(const RgbImage& image) {
  present(image, {});
}

void Window::present(const RgbImage& image, const std::function<void()>& panel) {
  if (image.width != width_ || image.height != height_)
    throw std::runtime_error("window: image size differs from the window's");
  SDL_UpdateTexture(sdl_->texture, nullptr, image.rgb.data(), image.width * 3);
  SDL_RenderClear(sdl_->renderer);
  SDL_RenderCopy(sdl_->renderer, sdl_->texture, nullptr, nullptr);
  if (panel) {
    if (!sdl_->ui) {
      IMGUI_CHECKVERSION();
      sdl_->ui = ImGui::CreateContext();
      ImGui::GetIO().IniFilename = nullptr;  // no imgui.ini left in the user's folder
      ImGui::StyleColorsDark();
      ImGui_ImplSDL2_InitForSDLRenderer(sdl_->window);
      sdl_->font = create_imgui_font_texture(sdl_->renderer);
    }
    ImGui_ImplSDL2_NewFrame();
    ImGui::NewFrame();
    panel();
    ImGui::Render();
    render_imgui(sdl_->renderer, ImGui::GetDrawData());
  }
  SDL_RenderPresent(sdl_->renderer);
}

WindowInput Window::poll() {
  WindowInput in;
  SDL_Event e;
  while (SDL_PollEvent(&e)) {
    if (sdl_->ui) {
      ImGui_ImplSDL2_ProcessEvent(&e);
      const ImGuiIO& io = ImGui::GetIO();
      const bool mouse = e.type == SDL_MOUSEBUTTONDOWN || e.type == SDL_MOUSEBUTTONUP ||
                         e.type == SDL_MOUSEMOTION || e.type == SDL_MOUSEWHEEL;
      const bool key = e.type == SDL_KEYDOWN || e.type == SDL_KEYUP || e.type == SDL_TEXTINPUT;
      if ((mouse && io.WantCaptureMouse && !sdl_->dragging) || (key && io.WantCaptureKeyboard))
        continue;
    }
    switch (e.type) {
      case SDL_QUIT:
        in.quit = true;
        break;
      case SDL_KEYDOWN: {
        const SDL_Keycode k = e.key.keysym.sym;
        if (k == SDLK_ESCAPE || k == SDLK_q) in.quit = true;
        if ((k >= SDLK_a && k <= SDLK_z) || (k >= SDLK_0 && k <= SDLK_9)) in.key = char(k);
        break;
      }
      case SDL_MOUSEBUTTONDOWN:
        if (e.button.button == SDL_BUTTON_LEFT) sdl_->dragging = true;
        break;
      case SDL_MOUSEBUTTONUP:
        if (e.button.button == SDL_BUTTON_LEFT) sdl_->dragging = false;
        break;
      case SDL_MOUSEMOTION:
        if (sdl_->dragging) {
          in.drag_x += e.motion.xrel;
          in.drag_y += e.motion.yrel;
        }
        break;
      case SDL_MOUSEWHEEL:
        in.wheel += e.wheel.y;
        break;
      default:
        break;
    }
  }
  return in;
}

}  // namespace vista
