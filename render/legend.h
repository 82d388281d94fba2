// Legend of the dose levels and structures shown, drawn onto the finished image.
#pragma once

#include <array>
#include <string>
#include <string_view>

#include "core/image.h"
#include "render/render_scene.h"

namespace vista {

// Fixed capacity, so the render thread builds it every frame without allocating.
struct LegendEntry {
  glm::vec3 color{1.0f};
  std::array<char, 48> text{};  // NUL-terminated; longer structure names are cut
  std::string_view label() const { return text.data(); }
};
inline constexpr int kMaxLegendEntries = kMaxDoseSurfaces + kMaxContourLevels + kMaxStructures;
struct Legend {
  int count = 0;
  std::array<LegendEntry, kMaxLegendEntries> entries{};
  void add(const glm::vec3& color, std::string_view label);
};

// Dose isosurfaces, then cut-plane isocontour levels, then visible structures.
void legend_entries(const RenderScene& scene, std::string_view dose_unit, Legend* out);
std::string format_dose(double value, const std::string& unit);

// Draws a translucent box with a swatch and label per entry at the top-left corner.
void draw_legend(RgbImage& img, const Legend& legend, int scale = 2);

}  // namespace vista
