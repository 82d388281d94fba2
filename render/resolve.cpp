// Frame resolve to 8-bit RGB, in SIMD lanes where they can take it.
#include "render/resolve.h"

#include <algorithm>
#include <cmath>

#include "render/resolve_lanes.h"

namespace vista {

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
      for (int i = 0; i < 3; ++i) o[i] = quantise_unit(c[i]);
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
      for (int i = 0; i < 3; ++i) o[i] = quantise_unit(p[i] + float(b[i]) * keep);
    }
  }
}

}  // namespace vista
