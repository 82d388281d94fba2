// Legend layout: one row per entry, swatch then label.
#include "render/legend.h"

#include <algorithm>
#include <cstdio>

#include "render/bitmap_font.h"

namespace vista {

std::string format_dose(double value, const std::string& unit) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.1f %s", value, unit.c_str());
  return buf;
}

void Legend::add(const glm::vec3& color, std::string_view label) {
  if (count >= kMaxLegendEntries) return;
  LegendEntry& e = entries[size_t(count++)];
  e.color = color;
  const size_t n = std::min(label.size(), e.text.size() - 1);
  std::copy_n(label.data(), n, e.text.data());
  e.text[n] = '\0';
}

void legend_entries(const RenderScene& scene, std::string_view unit, Legend* out) {
  out->count = 0;
  if (scene.mode == RenderMode::mip) return;  // MIP shows neither surfaces nor contours
  char line[64];
  const int u = int(std::min<size_t>(unit.size(), 16));
  if (scene.dose) {
    for (const auto& s : scene.dose_surfaces) {
      std::snprintf(line, sizeof line, "Dose %.1f %.*s", double(s.value), u, unit.data());
      out->add(s.color, line);
    }
    const auto& cp = scene.cut_plane;
    if (cp.polygon_index >= 0)
      for (size_t i = 0; i < cp.contour_levels.size(); ++i) {
        std::snprintf(line, sizeof line, "Line %.1f %.*s", double(cp.contour_levels[i]), u,
                      unit.data());
        out->add(cp.contour_colors[i], line);
      }
  }
  if (scene.labels)
    for (const auto& s : scene.structures)
      if (s.visible && s.opacity > 0.0f) out->add(s.color, s.name);
}

void draw_legend(RgbImage& img, const Legend& legend, int scale) {
  if (legend.count == 0) return;
  const int row = (kGlyphHeight + 3) * scale, pad = 3 * scale, swatch = kGlyphHeight * scale;
  int w = 0;
  for (int i = 0; i < legend.count; ++i)
    w = std::max(w, text_width(legend.entries[size_t(i)].label(), scale));
  const int box_w = pad * 3 + swatch + w, box_h = pad * 2 + row * legend.count - 3 * scale;
  for (int y = 0; y < box_h; ++y)
    for (int x = 0; x < box_w; ++x) img.blend(x + pad, y + pad, glm::vec3(0.0f), 0.6f);
  for (int i = 0; i < legend.count; ++i) {
    const LegendEntry& e = legend.entries[size_t(i)];
    const int y = 2 * pad + i * row;
    for (int sy = 0; sy < swatch; ++sy)
      for (int sx = 0; sx < swatch; ++sx) img.blend(2 * pad + sx, y + sy, e.color, 1.0f);
    draw_text(img, 3 * pad + swatch, y, e.label(), glm::vec3(1.0f), scale);
  }
}

}  // namespace vista
