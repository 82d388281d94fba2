// Wireframe of a divergent beam: edges from the source through the field corners.
#pragma once

#include <span>
#include <vector>

#include "core/beam_geometry.h"
#include "render/lines.h"

namespace vista {

// The four divergent edges from the source to far_mm (from the source), the field outline
// at the isocentre plane and at far_mm, and the central axis.
inline constexpr int kBeamOutlineSegments = 13;
void beam_outline(const Beam& beam, double far_mm, const glm::vec3& color, float width_px,
                  std::span<LineSegment, kBeamOutlineSegments> out);  // allocation-free
std::vector<LineSegment> beam_outline(const Beam& beam, double far_mm, const glm::vec3& color,
                                      float width_px);

}  // namespace vista
