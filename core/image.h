// 8-bit RGB images (what the renderer hands to files and windows) and premultiplied frames.
#pragma once

#include <algorithm>
#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

namespace vista {

// Rounds half up after clamping to [0, 1]: the same as lround there, without the libm call
// (this runs for every channel of every displayed frame).
inline uint8_t quantise_unit(float v) {
  return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
}

struct RgbImage {
  int width = 0, height = 0;
  std::vector<uint8_t> rgb;  // row-major, top row first
  RgbImage() = default;
  RgbImage(int w, int h) : width(w), height(h), rgb(size_t(w) * h * 3, 0) {}
  uint8_t* at(int x, int y) { return &rgb[(size_t(y) * width + x) * 3]; }
  const uint8_t* at(int x, int y) const { return &rgb[(size_t(y) * width + x) * 3]; }
  // Colour c over the pixel with opacity a (pixels outside are left alone).
  void blend(int x, int y, const glm::vec3& c, float a) {
    if (x < 0 || y < 0 || x >= width || y >= height || !(a > 0.0f)) return;
    uint8_t* p = at(x, y);
    a = std::min(a, 1.0f);
    for (int i = 0; i < 3; ++i) p[i] = quantise_unit(p[i] / 255.0f * (1.0f - a) + c[i] * a);
  }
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

}  // namespace vista
