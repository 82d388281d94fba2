// IEC 61217 gantry/collimator/couch rotations mapped into the patient's LPS frame.
#include "core/beam_geometry.h"

#include <cmath>

namespace vista {
namespace {

glm::dvec3 lps_from_iec(const glm::dvec3& v) {
  return {v.x, -v.z, v.y};
}

glm::dvec3 rotate(const glm::dvec3& v, const glm::dvec3& axis, double rad) {
  // Rodrigues' formula; axis is unit.
  return v * std::cos(rad) + glm::cross(axis, v) * std::sin(rad) +
         axis * glm::dot(axis, v) * (1.0 - std::cos(rad));
}

}  // namespace

BeamFrame beam_frame(const Beam& beam) {
  const double deg = M_PI / 180.0;
  const double g = beam.gantry_deg * deg;
  // Gantry rotates about IEC Y: source direction (sin g, 0, cos g), field x (cos g, 0, -sin g).
  glm::dvec3 to_source(std::sin(g), 0.0, std::cos(g));
  glm::dvec3 fx(std::cos(g), 0.0, -std::sin(g));
  glm::dvec3 fy(0.0, 1.0, 0.0);
  // Collimator rotates the field about the beam axis (counter-clockwise seen from the source).
  const double c = beam.collimator_deg * deg;
  glm::dvec3 axis_iec = -to_source;
  fx = rotate(fx, -axis_iec, c);
  fy = rotate(fy, -axis_iec, c);
  // Couch rotation turns the patient about IEC Z; in the patient's frame the beam turns the
  // opposite way.
  const double k = beam.couch_deg * deg;
  const glm::dvec3 z(0.0, 0.0, 1.0);
  to_source = rotate(to_source, z, -k);
  fx = rotate(fx, z, -k);
  fy = rotate(fy, z, -k);

  BeamFrame f;
  f.axis = lps_from_iec(-to_source);
  f.field_x = lps_from_iec(fx);
  f.field_y = lps_from_iec(fy);
  f.source = beam.isocentre - f.axis * beam.sad_mm;
  return f;
}

std::array<glm::dvec3, 4> field_corners(const Beam& beam, double distance_mm) {
  BeamFrame f = beam_frame(beam);
  const double s = distance_mm / beam.sad_mm;
  auto corner = [&](double x, double y) {
    return f.source + f.axis * distance_mm + f.field_x * (x * s) + f.field_y * (y * s);
  };
  return {corner(beam.x1_mm, beam.y1_mm), corner(beam.x2_mm, beam.y1_mm),
          corner(beam.x2_mm, beam.y2_mm), corner(beam.x1_mm, beam.y2_mm)};
}

}  // namespace vista
