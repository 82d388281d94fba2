// An 8-bit RGB image: what the renderer hands to files and windows.
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace vista {

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, top row first
  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(size_t(w) * h * 3, 0) {}
  uint8_t* at(int x, int y) { return &rgb[(size_t(y) * width + x) * 3]; }
  const uint8_t* at(int x, int y) const { return &rgb[(size_t(y) * width + x) * 3]; }
  void blend(int x, int y, const glm::vec3& c, float a);
};

// A full-resolution frame of premultiplied colour and opacity, before the background.
struct ColorImage {
  int width = 0, height = 0;
  std::vector<glm::vec4> rgba;
  void resize(int w, int h) {  // allocates only when the size grows
    width = w;
    height = h;
    if (rgba.size() < size_t(w) * h) rgba.resize(size_t(w) * h);
  }
  glm::vec4& at(int x, int y) { return rgba[size_t(y) * width + x]; }
  const glm::vec4& at(int x, int y) const { return rgba[size_t(y) * width + x]; }
};

// Composites the premultiplied frame over the background and quantises it.
RgbImage resolve(const ColorImage& frame, const glm::vec3& background);
// The same for rows [y0, y1) into an image of the frame's size, for workers sharing a frame.
void resolve_rows(const ColorImage& frame, const glm::vec3& background, int y0, int y1,
                  RgbImage& out);
// Over an image of the frame's size instead of a colour (video see-through).
void resolve_rows(const ColorImage& frame, const RgbImage& background, int y0, int y1,
                  RgbImage& out);

}  // namespace vista
