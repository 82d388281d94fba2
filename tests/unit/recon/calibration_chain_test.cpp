// The calibration chain, image flips, rigid poses from near-orthonormal tracker matrices and
// the transform graph, against answers worked out by hand.
#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"
#include "recon/calibration_chain.h"
#include "recon/transform_graph.h"

namespace vista::recon {
namespace {

glm::dvec3 apply(const glm::dmat4& m, glm::dvec3 p) {
  return glm::dvec3(m * glm::dvec4(p, 1.0));
}

TEST(CalibrationChain, ImageToReferenceKeepsTheCalibrationsShearAndScale) {
  // ImageToProbe with 0.1 mm pixels and a shear: x' = 0.1 x + 0.02 y.
  glm::dmat4 image_to_probe(1.0);
  image_to_probe[0][0] = 0.1;
  image_to_probe[1][1] = 0.1;
  image_to_probe[1][0] = 0.02;
  image_to_probe[3] = glm::dvec4(5, 0, 0, 1);
  const glm::dmat4 probe_to_tracker = glm::translate(glm::dmat4(1.0), {100, 0, 0}) *
                                      glm::rotate(glm::dmat4(1.0), glm::radians(90.0), {0, 0, 1});
  const glm::dmat4 reference_to_tracker = glm::translate(glm::dmat4(1.0), {0, 50, 0});
  const glm::dmat4 m = image_to_reference(reference_to_tracker, probe_to_tracker, image_to_probe);
  // Pixel (10, 20): probe (5 + 1 + 0.4, 2, 0) = (6.4, 2, 0); rotated 90 degrees about z:
  // (-2, 6.4, 0); tracker (98, 6.4, 0); reference (98, -43.6, 0).
  const glm::dvec3 p = apply(m, {10, 20, 0});
  EXPECT_NEAR(p.x, 98.0, 1e-12);
  EXPECT_NEAR(p.y, -43.6, 1e-12);
  EXPECT_NEAR(p.z, 0.0, 1e-12);
}

TEST(CalibrationChain, StoredOrientationsFlipToMarkedFar) {
  const int w = 100, h = 50;
  EXPECT_EQ(apply(mf_from_stored("MFA", w, h), {3, 4, 0}), glm::dvec3(3, 4, 0));
  EXPECT_EQ(apply(mf_from_stored("UF", w, h), {3, 4, 0}), glm::dvec3(96, 4, 0));
  EXPECT_EQ(apply(mf_from_stored("MN", w, h), {3, 4, 0}), glm::dvec3(3, 45, 0));
  EXPECT_EQ(apply(mf_from_stored("UN", w, h), {0, 0, 0}), glm::dvec3(99, 49, 0));
  EXPECT_THROW(mf_from_stored("XX", w, h), InputError);
}

TEST(CalibrationChain, NearlyOrthonormalTrackerRotationsGiveTheNearestRotation) {
  const glm::dquat q = glm::normalize(glm::dquat(0.9, 0.1, -0.3, 0.2));
  glm::dmat4 m(glm::mat3_cast(q));
  m[3] = glm::dvec4(1, 2, 3, 1);
  // Round-off as exported files carry it: every element off by up to 1e-4.
  const double noise[9] = {1e-4, -7e-5, 3e-5, -1e-4, 5e-5, 8e-5, 2e-5, -9e-5, 1e-4};
  for (int c = 0; c < 3; ++c)
    for (int r = 0; r < 3; ++r) m[c][r] += noise[c * 3 + r];
  Pose p;
  double deviation = 0;
  ASSERT_TRUE(rigid_pose_from_matrix(m, &p, &deviation));
  EXPECT_GT(deviation, 1e-5);
  EXPECT_NEAR(glm::length(p.orientation), 1.0, 1e-15);
  EXPECT_LT(angle_between(p.orientation, q), 3e-4);
  EXPECT_EQ(p.position, glm::dvec3(1, 2, 3));
  // The result is exactly a rotation: R^T R = I to round-off.
  const glm::dmat3 r = glm::mat3_cast(p.orientation);
  const glm::dmat3 e = glm::transpose(r) * r;
  for (int c = 0; c < 3; ++c)
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(e[c][k], c == k ? 1.0 : 0.0, 1e-14);
}

TEST(CalibrationChain, ScalesReflectionsAndNonFiniteMatricesAreNotPoses) {
  Pose p;
  glm::dmat4 scaled(1.0);
  scaled[0][0] = 0.1;
  EXPECT_FALSE(rigid_pose_from_matrix(scaled, &p));
  glm::dmat4 mirror(1.0);
  mirror[2][2] = -1.0;
  EXPECT_FALSE(rigid_pose_from_matrix(mirror, &p));
  glm::dmat4 nan(1.0);
  nan[3][1] = std::nan("");
  EXPECT_FALSE(rigid_pose_from_matrix(nan, &p));
  EXPECT_FALSE(rigid_pose_from_matrix(glm::dmat4(0.0), &p));
}

TEST(TransformGraph, ChainsThroughInversesAndCarriesValidity) {
  TransformGraph g;
  const glm::dmat4 a = glm::translate(glm::dmat4(1.0), {1, 0, 0});
  const glm::dmat4 b = glm::scale(glm::dmat4(1.0), {2, 2, 2});
  g.set("Image", "Probe", b);
  g.set("Probe", "Tracker", a);
  g.set("Reference", "Tracker", glm::translate(glm::dmat4(1.0), {0, 5, 0}), false);
  glm::dmat4 m;
  bool valid = false;
  ASSERT_TRUE(g.resolve("Image", "Reference", &m, &valid));
  EXPECT_FALSE(valid);
  EXPECT_EQ(apply(m, {1, 1, 1}), glm::dvec3(3, -3, 2));
  ASSERT_TRUE(g.resolve("Tracker", "Image", &m, &valid));
  EXPECT_TRUE(valid);
  EXPECT_EQ(apply(m, {3, 2, 2}), glm::dvec3(1, 1, 1));
  EXPECT_FALSE(g.resolve("Image", "Stylus", &m, &valid));
  g.set("Reference", "Tracker", glm::dmat4(1.0), true);  // replaced, now valid
  ASSERT_TRUE(g.resolve("Image", "Reference", &m, &valid));
  EXPECT_TRUE(valid);
}

}  // namespace
}  // namespace vista::recon
