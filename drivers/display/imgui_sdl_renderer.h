// Dear ImGui drawn through an SDL_Renderer. Our own backend: Debian 12's libimgui-dev (1.86)
// ships imgui_impl_sdlrenderer.h without compiling its source into libimgui.a.
#pragma once

struct SDL_Renderer;
struct SDL_Texture;
struct ImDrawData;

namespace vista {

// Uploads ImGui's font atlas as a texture owned by the caller (SDL_DestroyTexture).
SDL_Texture* create_imgui_font_texture(SDL_Renderer* renderer);
// Draws a frame's ImGui draw lists with SDL_RenderGeometryRaw, clipped per command.
void render_imgui(SDL_Renderer* renderer, ImDrawData* data);

}  // namespace vista
