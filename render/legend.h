// Legend of the dose levels and structures shown, drawn onto the finished image.
#pragma once

#include <string>
#include <vector>

#include "render/image.h"
#include "render/render_scene.h"

namespace vista {

struct LegendEntry {
  glm::vec3 color;
  std::string label;
};

// Dose isosurfaces, then cut-plane isocontour levels, then visible structures.
std::vector<LegendEntry> legend_entries(const RenderScene& scene, const std::string& dose_unit);
std::string format_dose(double value, const std::string& unit);

// Draws a translucent box with a swatch and label per entry at the top-left corner.
void draw_legend(RgbImage& img, const std::vector<LegendEntry>& entries, int scale = 2);

}  // namespace vista
