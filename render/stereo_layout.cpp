// Stereo composition: copies rows (or channels) of each eye into the output image.
#include "render/stereo_layout.h"

#include <algorithm>

namespace vista {

const char* stereo_layout_name(StereoLayout l) {
  switch (l) {
    case StereoLayout::mono:
      return "mono";
    case StereoLayout::side_by_side:
      return "side by side";
    case StereoLayout::top_bottom:
      return "top/bottom";
    case StereoLayout::frame_sequential:
      return "frame-sequential";
    case StereoLayout::anaglyph:
      return "anaglyph";
  }
  return "?";
}

int eyes_per_frame(StereoLayout l) {
  return l == StereoLayout::mono || l == StereoLayout::frame_sequential ? 1 : 2;
}

glm::ivec2 eye_image_size(StereoLayout l, int width, int height) {
  if (l == StereoLayout::side_by_side) return {width / 2, height};
  if (l == StereoLayout::top_bottom) return {width, height / 2};
  return {width, height};
}

void compose_eye(StereoLayout l, int eye, const RgbImage& e, RgbImage& out) {
  if (l == StereoLayout::anaglyph) {
    const size_t n = std::min(e.rgb.size(), out.rgb.size());
    // Red carries the left eye; green and blue the right (red/cyan glasses).
    for (size_t i = 0; i < n; i += 3) {
      if (eye == 0)
        out.rgb[i] = e.rgb[i];
      else
        out.rgb[i + 1] = e.rgb[i + 1], out.rgb[i + 2] = e.rgb[i + 2];
    }
    return;
  }
  const int x0 = l == StereoLayout::side_by_side ? eye * (out.width / 2) : 0;
  const int y0 = l == StereoLayout::top_bottom ? eye * (out.height / 2) : 0;
  const int w = std::min(e.width, out.width - x0), h = std::min(e.height, out.height - y0);
  for (int y = 0; y < h; ++y) std::copy_n(e.at(0, y), size_t(w) * 3, out.at(x0, y0 + y));
}

}  // namespace vista
