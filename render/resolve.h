// Resolving a premultiplied frame over its background into 8-bit RGB.
#pragma once

#include <glm/glm.hpp>

#include "core/image.h"

namespace vista {

// Composites the premultiplied frame over the background and quantises it.
RgbImage resolve(const ColorImage& frame, const glm::vec3& background);
// The same for rows [y0, y1) into an image of the frame's size, for workers sharing a frame.
void resolve_rows(const ColorImage& frame, const glm::vec3& background, int y0, int y1,
                  RgbImage& out);
// Over an image of the frame's size instead of a colour (video see-through).
void resolve_rows(const ColorImage& frame, const RgbImage& background, int y0, int y1,
                  RgbImage& out);

}  // namespace vista
