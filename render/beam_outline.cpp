// Line segments of a beam's wireframe, built from its IEC geometry.
#include "render/beam_outline.h"

namespace vista {

void beam_outline(const Beam& beam, double far_mm, const glm::vec3& color, float width_px,
                  std::span<LineSegment, kBeamOutlineSegments> out) {
  const BeamFrame f = beam_frame(beam);
  const auto iso = field_corners(beam, beam.sad_mm);
  const auto far = field_corners(beam, far_mm);
  size_t n = 0;
  auto add = [&](const glm::dvec3& a, const glm::dvec3& b, float w) {
    out[n++] = {a, b, color, w, 1.0f};
  };
  for (int i = 0; i < 4; ++i) {
    add(f.source, far[i], width_px);
    add(iso[i], iso[(i + 1) % 4], width_px);
    add(far[i], far[(i + 1) % 4], width_px);
  }
  add(f.source, f.source + f.axis * far_mm, 0.5f * width_px);
}

std::vector<LineSegment> beam_outline(const Beam& beam, double far_mm, const glm::vec3& color,
                                      float width_px) {
  std::vector<LineSegment> out(kBeamOutlineSegments);
  beam_outline(beam, far_mm, color, width_px, std::span<LineSegment, kBeamOutlineSegments>(out));
  return out;
}

}  // namespace vista
