// Frame resolve to 8-bit RGB and simple pixel blending for overlays.
#include "render/image.h"

#include <algorithm>
#include <cmath>

#include "render/resolve_lanes.h"

namespace vista {
namespace {
// Round half up after clamping to [0, 1]: the same as lround there, without the libm call
// (this runs for every channel of every displayed frame).
uint8_t quantise(float v) {
  return uint8_t(std::clamp(v, 0.0f, 1.0f) * 255.0f + 0.5f);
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
  resolve_rows(frame, background, 0, frame.height, img);
  return img;
}

void resolve_rows(const ColorImage& frame, const glm::vec3& background, int y0, int y1,
                  RgbImage& out) {
  for (int y = y0; y < y1; ++y) {
    const glm::vec4* row = &frame.at(0, y);
    const int done = resolve_row_lanes(row, frame.width, background, out.at(0, y));
    uint8_t* o = out.at(0, y) + 3 * done;
    for (int x = done; x < frame.width; ++x, o += 3) {
      const glm::vec4& p = row[x];
      const glm::vec3 c = glm::vec3(p) + background * (1.0f - std::clamp(p.a, 0.0f, 1.0f));
      for (int i = 0; i < 3; ++i) o[i] = quantise(c[i]);
    }
  }
}

void resolve_rows(const ColorImage& frame, const RgbImage& background, int y0, int y1,
                  RgbImage& out) {
  for (int y = y0; y < y1; ++y) {
    const glm::vec4* row = &frame.at(0, y);
    const int done = resolve_row_lanes(row, frame.width, background.at(0, y), out.at(0, y));
    const uint8_t* b = background.at(0, y) + 3 * done;
    uint8_t* o = out.at(0, y) + 3 * done;
    for (int x = done; x < frame.width; ++x, o += 3, b += 3) {
      const glm::vec4& p = row[x];
      const float keep = (1.0f - std::clamp(p.a, 0.0f, 1.0f)) / 255.0f;
      for (int i = 0; i < 3; ++i) o[i] = quantise(p[i] + float(b[i]) * keep);
    }
  }
}

}  // namespace vista
