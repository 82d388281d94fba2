// Tests of grid placement: index/patient round trips and the checks on bad geometry.
#include "core/grid_geometry.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace vista {
namespace {

GridGeometry oblique_grid() {
  GridGeometry g;
  g.dims = {10, 20, 30};
  g.spacing = {0.8, 1.1, 2.5};
  g.origin = {-100.0, 40.0, 7.0};
  const double a = 0.4;  // rotate about z, then tilt about x
  glm::dmat3 rz(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  glm::dmat3 rx(1, 0, 0, 0, std::cos(0.2), std::sin(0.2), 0, -std::sin(0.2), std::cos(0.2));
  g.direction = rx * rz;
  return g;
}

TEST(GridGeometry, VoxelCentresFollowTheDicomFormula) {
  const GridGeometry g = oblique_grid();
  const glm::dvec3 ijk(3, 4, 5);
  const glm::dvec3 expect = g.origin + g.direction[0] * (3 * g.spacing.x) +
                            g.direction[1] * (4 * g.spacing.y) + g.direction[2] * (5 * g.spacing.z);
  const glm::dvec3 got = g.patient_from_index(ijk);
  EXPECT_NEAR(glm::length(got - expect), 0.0, 1e-12);
}

TEST(GridGeometry, IndexPatientRoundTrip) {
  const GridGeometry g = oblique_grid();
  for (double x : {-3.5, 0.0, 4.25, 9.0})
    for (double z : {0.0, 13.7, 29.0}) {
      const glm::dvec3 ijk(x, 2.0 * x - 1.0, z);
      EXPECT_NEAR(glm::length(g.index_from_patient(g.patient_from_index(ijk)) - ijk), 0.0, 1e-10);
    }
}

TEST(GridGeometry, BoundsEncloseAllCorners) {
  const GridGeometry g = oblique_grid();
  auto [lo, hi] = g.patient_bounds();
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 p = g.patient_from_index({(c & 1) ? 9 : 0, (c & 2) ? 19 : 0, (c & 4) ? 29 : 0});
    for (int a = 0; a < 3; ++a) {
      EXPECT_GE(p[a], lo[a] - 1e-9);
      EXPECT_LE(p[a], hi[a] + 1e-9);
    }
  }
}

TEST(GridGeometry, RejectsBadGeometryWithTheFieldNamed) {
  GridGeometry g = oblique_grid();
  g.validate("ok");
  g.spacing.y = 0.0;
  EXPECT_THROW(g.validate("grid"), InputError);
  g = oblique_grid();
  g.dims.z = 1;
  EXPECT_THROW(g.validate("grid"), InputError);
  g = oblique_grid();
  g.origin.x = NAN;
  EXPECT_THROW(g.validate("grid"), InputError);
  g = oblique_grid();
  g.direction[2] = g.direction[0] * 0.999 + g.direction[1] * 0.0447;  // nearly singular
  g.direction[2] = glm::normalize(g.direction[2]);
  try {
    g.validate("ct.dcm");
    FAIL() << "a near-singular direction must be rejected";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where(), "ct.dcm");
    EXPECT_NE(std::string(e.what()).find("degenerate"), std::string::npos);
  }
}

}  // namespace
}  // namespace vista
