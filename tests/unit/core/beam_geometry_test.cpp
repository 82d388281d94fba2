// Tests of IEC 61217 beam geometry against the cardinal gantry angles.
#include "core/beam_geometry.h"

#include <gtest/gtest.h>

namespace vista {
namespace {

void expect_vec(const glm::dvec3& a, const glm::dvec3& b, double tol = 1e-9) {
  EXPECT_NEAR(a.x, b.x, tol);
  EXPECT_NEAR(a.y, b.y, tol);
  EXPECT_NEAR(a.z, b.z, tol);
}

TEST(BeamGeometry, CardinalGantryAnglesForHeadFirstSupine) {
  Beam b;
  b.isocentre = {10.0, 20.0, 30.0};
  b.sad_mm = 1000.0;
  b.gantry_deg = 0.0;  // source above the patient: anterior is -y in LPS
  expect_vec(beam_frame(b).source, b.isocentre + glm::dvec3(0, -1000, 0));
  b.gantry_deg = 90.0;  // source on the patient's left: +x
  expect_vec(beam_frame(b).source, b.isocentre + glm::dvec3(1000, 0, 0));
  b.gantry_deg = 180.0;  // posterior
  expect_vec(beam_frame(b).source, b.isocentre + glm::dvec3(0, 1000, 0));
  b.gantry_deg = 270.0;  // patient's right
  expect_vec(beam_frame(b).source, b.isocentre + glm::dvec3(-1000, 0, 0));
}

TEST(BeamGeometry, FrameIsOrthonormalForAnyAngles) {
  Beam b;
  for (double g : {0.0, 33.0, 181.0})
    for (double c : {0.0, 45.0, 300.0})
      for (double k : {0.0, 10.0, 270.0}) {
        b.gantry_deg = g;
        b.collimator_deg = c;
        b.couch_deg = k;
        const BeamFrame f = beam_frame(b);
        EXPECT_NEAR(glm::length(f.axis), 1.0, 1e-12);
        EXPECT_NEAR(glm::dot(f.axis, f.field_x), 0.0, 1e-12);
        EXPECT_NEAR(glm::dot(f.axis, f.field_y), 0.0, 1e-12);
        EXPECT_NEAR(glm::dot(f.field_x, f.field_y), 0.0, 1e-12);
        expect_vec(f.source + f.axis * b.sad_mm, b.isocentre, 1e-9);
      }
}

TEST(BeamGeometry, FieldCornersDivergeFromTheSource) {
  Beam b;
  b.x1_mm = -30;
  b.x2_mm = 50;
  b.y1_mm = -20;
  b.y2_mm = 40;
  b.gantry_deg = 57.0;
  const BeamFrame f = beam_frame(b);
  const auto at_iso = field_corners(b, b.sad_mm);
  const auto at_far = field_corners(b, 1500.0);
  // At the isocentre plane the field is exactly the jaw opening.
  EXPECT_NEAR(glm::length(at_iso[1] - at_iso[0]), 80.0, 1e-9);
  EXPECT_NEAR(glm::length(at_iso[3] - at_iso[0]), 60.0, 1e-9);
  for (int i = 0; i < 4; ++i) {
    // Each far corner is on the ray from the source through the isocentre-plane corner.
    const glm::dvec3 u = glm::normalize(at_iso[i] - f.source);
    const glm::dvec3 v = glm::normalize(at_far[i] - f.source);
    expect_vec(u, v, 1e-12);
  }
  EXPECT_NEAR(glm::length(at_far[1] - at_far[0]), 80.0 * 1.5, 1e-9);
}

}  // namespace
}  // namespace vista
