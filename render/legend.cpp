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

std::vector<LegendEntry> legend_entries(const RenderScene& scene, const std::string& unit) {
  std::vector<LegendEntry> out;
  if (scene.mode == RenderMode::mip) return out;  // MIP shows neither surfaces nor contours
  if (scene.dose) {
    for (const auto& s : scene.dose_surfaces)
      out.push_back({s.color, "Dose " + format_dose(s.value, unit)});
    const auto& cp = scene.cut_plane;
    for (size_t i = 0; i < cp.contour_levels.size(); ++i)
      out.push_back({cp.contour_colors[i], "Line " + format_dose(cp.contour_levels[i], unit)});
  }
  if (scene.labels)
    for (const auto& s : scene.structures)
      if (s.visible && s.opacity > 0.0f) out.push_back({s.color, s.name});
  return out;
}

void draw_legend(RgbImage& img, const std::vector<LegendEntry>& entries, int scale) {
  if (entries.empty()) return;
  const int row = (kGlyphHeight + 3) * scale, pad = 3 * scale, swatch = kGlyphHeight * scale;
  int w = 0;
  for (const auto& e : entries) w = std::max(w, text_width(e.label, scale));
  const int box_w = pad * 3 + swatch + w, box_h = pad * 2 + row * int(entries.size()) - 3 * scale;
  for (int y = 0; y < box_h; ++y)
    for (int x = 0; x < box_w; ++x) img.blend(x + pad, y + pad, glm::vec3(0.0f), 0.6f);
  for (size_t i = 0; i < entries.size(); ++i) {
    const int y = 2 * pad + int(i) * row;
    for (int sy = 0; sy < swatch; ++sy)
      for (int sx = 0; sx < swatch; ++sx) img.blend(2 * pad + sx, y + sy, entries[i].color, 1.0f);
    draw_text(img, 3 * pad + swatch, y, entries[i].label, glm::vec3(1.0f), scale);
  }
}

}  // namespace vista
