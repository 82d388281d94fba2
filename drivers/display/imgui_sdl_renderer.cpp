// ImGui vertices map one to one onto SDL_RenderGeometryRaw's strided arrays.
#include "drivers/display/imgui_sdl_renderer.h"

#include <SDL.h>
#include <imgui.h>

#include <algorithm>

namespace vista {

SDL_Texture* create_imgui_font_texture(SDL_Renderer* renderer) {
  ImGuiIO& io = ImGui::GetIO();
  unsigned char* pixels = nullptr;
  int w = 0, h = 0;
  io.Fonts->GetTexDataAsRGBA32(&pixels, &w, &h);
  SDL_Texture* t =
      SDL_CreateTexture(renderer, SDL_PIXELFORMAT_ABGR8888, SDL_TEXTUREACCESS_STATIC, w, h);
  if (!t) return nullptr;
  SDL_UpdateTexture(t, nullptr, pixels, 4 * w);
  SDL_SetTextureBlendMode(t, SDL_BLENDMODE_BLEND);
  io.Fonts->SetTexID(reinterpret_cast<ImTextureID>(t));
  return t;
}

void render_imgui(SDL_Renderer* renderer, ImDrawData* data) {
  if (!data || data->CmdListsCount == 0) return;
  SDL_Rect old_clip;
  const SDL_bool had_clip = SDL_RenderIsClipEnabled(renderer);
  SDL_RenderGetClipRect(renderer, &old_clip);
  const ImVec2 off = data->DisplayPos;
  for (int n = 0; n < data->CmdListsCount; ++n) {
    const ImDrawList* list = data->CmdLists[n];
    const ImDrawVert* v = list->VtxBuffer.Data;
    const ImDrawIdx* idx = list->IdxBuffer.Data;
    for (const ImDrawCmd& cmd : list->CmdBuffer) {
      if (cmd.UserCallback) {
        cmd.UserCallback(list, &cmd);
        continue;
      }
      const SDL_Rect clip{int(cmd.ClipRect.x - off.x), int(cmd.ClipRect.y - off.y),
                          int(cmd.ClipRect.z - cmd.ClipRect.x),
                          int(cmd.ClipRect.w - cmd.ClipRect.y)};
      if (clip.w <= 0 || clip.h <= 0) continue;
      SDL_RenderSetClipRect(renderer, &clip);
      const ImDrawVert* base = v + cmd.VtxOffset;
      SDL_RenderGeometryRaw(renderer, static_cast<SDL_Texture*>(cmd.GetTexID()), &base->pos.x,
                            int(sizeof(ImDrawVert)), reinterpret_cast<const SDL_Color*>(&base->col),
                            int(sizeof(ImDrawVert)), &base->uv.x, int(sizeof(ImDrawVert)),
                            list->VtxBuffer.Size - int(cmd.VtxOffset), idx + cmd.IdxOffset,
                            int(cmd.ElemCount), int(sizeof(ImDrawIdx)));
    }
  }
  SDL_RenderSetClipRect(renderer, had_clip ? &old_clip : nullptr);
}

}  // namespace vista
