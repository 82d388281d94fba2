// Pictures of how a frame was sampled and shared among the workers.
#include "render/test_modes.h"

#include <algorithm>
#include <cstdio>

#include "render/bitmap_font.h"

namespace vista {
namespace {

// Distinct worker tints: red and blue first, as in the paper's two-colour figure.
glm::vec3 worker_colour(int w) {
  static const glm::vec3 kColours[] = {{0.75f, 0.1f, 0.1f}, {0.1f, 0.2f, 0.8f}, {0.1f, 0.6f, 0.2f},
                                       {0.7f, 0.6f, 0.1f},  {0.6f, 0.1f, 0.6f}, {0.1f, 0.6f, 0.6f}};
  return kColours[w % 6];
}

void fill_rect(RgbImage& img, int x0, int y0, int x1, int y1, const glm::vec3& c, float a) {
  for (int y = std::max(0, y0); y < std::min(img.height, y1); ++y)
    for (int x = std::max(0, x0); x < std::min(img.width, x1); ++x) img.blend(x, y, c, a);
}

}  // namespace

RgbImage sampling_pattern(const Frame& frame, const FrameStats& stats, const RgbImage& image) {
  RgbImage out(image.width, image.height);
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      glm::vec3 c(0.25f);
      if (stats.region_size > 0 && !stats.region_worker.empty()) {
        const int rx = std::min(x / stats.region_size, stats.regions_x - 1);
        const int ry = std::min(y / stats.region_size, stats.regions_y - 1);
        c = worker_colour(stats.region_worker[size_t(ry * stats.regions_x + rx)]);
        if ((rx + ry) % 2) c *= 0.8f;  // neighbouring regions of one worker stay apart
      }
      const uint8_t* p = image.at(x, y);
      const glm::vec3 faint = glm::vec3(p[0], p[1], p[2]) / 255.0f;
      uint8_t* o = out.at(x, y);
      const glm::vec3 mix = 0.65f * c + 0.35f * faint;
      for (int i = 0; i < 3; ++i) o[i] = uint8_t(std::clamp(mix[i], 0.0f, 1.0f) * 255.0f);
    }
  const SampleLattice& l = frame.lattice;
  for (int y = 0; y < std::min(l.points_y(), image.height); ++y)
    for (int x = 0; x < std::min(l.points_x(), image.width); ++x)
      if (l.state(x, y) == PointState::sampled) out.blend(x, y, glm::vec3(1.0f), 1.0f);
  return out;
}

void draw_load_graph(RgbImage& image, const FrameStats& stats) {
  const int n = int(stats.worker_seconds.size());
  if (n == 0) return;
  const double busiest =
      *std::max_element(stats.worker_seconds.begin(), stats.worker_seconds.end());
  const int scale = image.height >= 400 ? 2 : 1;
  const int bar_w = 12 * scale, gap = 6 * scale, max_h = image.height / 4;
  const int label_h = (kGlyphHeight + 3) * scale;
  const int x0 = 8 * scale, base = image.height - 8 * scale - label_h;
  fill_rect(image, x0 - 4 * scale, base - max_h - label_h - 4 * scale,
            x0 + n * (bar_w + gap) + 4 * scale, image.height - 4 * scale, glm::vec3(0.0f), 0.6f);
  draw_text(image, x0, base - max_h - label_h, "load", glm::vec3(1.0f), scale);
  for (int w = 0; w < n; ++w) {
    const double share = busiest > 0.0 ? stats.worker_seconds[size_t(w)] / busiest : 0.0;
    const int h = int(share * max_h + 0.5);
    const int x = x0 + w * (bar_w + gap);
    fill_rect(image, x, base - h, x + bar_w, base, worker_colour(w), 1.0f);
    char pct[8];
    std::snprintf(pct, sizeof pct, "%d", int(share * 100.0 + 0.5));
    draw_text(image, x, base + 3 * scale, pct, glm::vec3(1.0f), scale);
  }
}

}  // namespace vista
