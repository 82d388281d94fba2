// A 5x7 bitmap font for on-image labels (legend, picked values).
#pragma once

#include <glm/glm.hpp>
#include <string_view>

#include "core/image.h"

namespace vista {

// Hand-made because the labels must render identically on machines with no font packages
// and inside the frame path, where loading a font library per frame is not an option.
inline constexpr int kGlyphWidth = 5, kGlyphHeight = 7;

// Draws text with its top-left corner at (x, y), each font pixel scale x scale image pixels.
// Unknown characters are drawn as a box.
void draw_text(RgbImage& img, int x, int y, std::string_view text, const glm::vec3& color,
               int scale = 1);
int text_width(std::string_view text, int scale = 1);

}  // namespace vista
