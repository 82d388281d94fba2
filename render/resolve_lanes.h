// A frame's rows resolved to 8-bit RGB in SIMD lanes: every displayed frame passes through this,
// so it must cost a fraction of a millisecond, and it gives the bytes the scalar resolve gives.
#pragma once

#include <glm/glm.hpp>

#include "core/image.h"

namespace vista {

// Pixels [0, count) of one row: the premultiplied colour over a background colour, or over an
// RGB row of the same width (video see-through), as resolve_rows quantises them. Returns how
// many it resolved (whole vectors); the caller resolves the rest.
int resolve_row_lanes(const glm::vec4* row, int count, const glm::vec3& background, uint8_t* out);
int resolve_row_lanes(const glm::vec4* row, int count, const uint8_t* background, uint8_t* out);

}  // namespace vista
