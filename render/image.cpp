// Frame resolve to 8-bit RGB and simple pixel blending for overlays.
#include "render/image.h"

#include <algorithm>
#include <cmath>

namespace vista {
namespace {
uint8_t quantise(float v) {
  return uint8_t(std::lround(std::clamp(v, 0.0f, 1.0f) * 255.0f));
}
}  // namespace

void RgbImage::blend(int x, int y, const glm::vec3& c, float a) {
  if (x < 0 || y < 0 || x >= width || y >= height || !(a > 0.0f)) return;
  uint8_t* p = at(x, y);
  a = std::min(a, 1.0f);
  for (int i = 0; i < 3; ++i) p[i] = quantise(p[i] / 255.0f * (1.0f - a) + c[i] * a);
}

RgbImage resolve(const ColorImage& frame, const glm::vec3& background) {
  RgbImage img(frame.width, frame.height);
  for (int y = 0; y < frame.height; ++y) {
    for (int x = 0; x < frame.width; ++x) {
      const glm::vec4& p = frame.at(x, y);
      const glm::vec3 c = glm::vec3(p) + background * (1.0f - std::clamp(p.a, 0.0f, 1.0f));
      uint8_t* o = img.at(x, y);
      for (int i = 0; i < 3; ++i) o[i] = quantise(c[i]);
    }
  }
  return img;
}

}  // namespace vista
