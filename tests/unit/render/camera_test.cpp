// Camera rays and projection are inverse; stereo eyes have off-axis frusta sharing a window.
#include "render/camera.h"

#include <gtest/gtest.h>

#include <glm/gtc/matrix_transform.hpp>

#include "core/error.h"

namespace vista {
namespace {

TEST(Camera, ProjectInvertsRayForBothProjections) {
  const Camera cams[] = {perspective_camera({10, -300, 40}, {0, 0, 0}, {0, 0, 1}, 35, 640, 512),
                         orthographic_camera({10, -300, 40}, {0, 0, 0}, {0, 0, 1}, 250, 640, 512)};
  for (const Camera& c : cams)
    for (double x : {0.5, 100.25, 639.5})
      for (double y : {0.5, 300.0, 511.5}) {
        const Ray r = c.ray(x, y);
        EXPECT_NEAR(glm::length(r.direction), 1.0, 1e-12);
        glm::dvec2 px;
        ASSERT_TRUE(c.project(r.origin + r.direction * 123.0, &px));
        EXPECT_NEAR(px.x, x, 1e-9);
        EXPECT_NEAR(px.y, y, 1e-9);
      }
}

TEST(Camera, ImageIsUprightAndUnmirrored) {
  // Looking at the patient's face (from anterior, -y), with superior up: the patient's left
  // (+x) appears on the image's right, superior (+z) at the top.
  const Camera c = perspective_camera({0, -500, 0}, {0, 0, 0}, {0, 0, 1}, 30, 100, 100);
  glm::dvec2 left, top;
  ASSERT_TRUE(c.project({50, 0, 0}, &left));
  ASSERT_TRUE(c.project({0, 0, 50}, &top));
  EXPECT_GT(left.x, 50.0);
  EXPECT_LT(top.y, 50.0);
}

TEST(Camera, StereoEyesShareTheWindowAtTheConvergenceDistance) {
  const Camera centre = perspective_camera({0, 0, 0}, {0, 0, 500}, {0, 1, 0}, 40, 320, 256);
  const double ipd = 64.0, conv = 500.0;
  const auto eyes = stereo_pair(centre, ipd, conv);
  EXPECT_NEAR(glm::length(eyes[1].eye - eyes[0].eye), ipd, 1e-12);
  // Left eye to the left: along -right.
  EXPECT_LT(glm::dot(eyes[0].eye - centre.eye, centre.right), 0.0);
  // The frusta are asymmetric (shifted in opposite directions).
  EXPECT_GT(eyes[0].right_edge + eyes[0].left, 0.0);
  EXPECT_LT(eyes[1].right_edge + eyes[1].left, 0.0);
  for (double x : {0.5, 160.0, 319.5})
    for (double y : {0.5, 128.0, 255.5}) {
      // The same pixel of both eyes and of the centre camera looks at the same point of the
      // convergence plane: zero parallax there.
      glm::dvec3 hit[3];
      const Camera* cs[3] = {&eyes[0], &eyes[1], &centre};
      for (int e = 0; e < 3; ++e) {
        const Ray r = cs[e]->ray(x, y);
        hit[e] = r.origin + r.direction * ((conv - r.origin.z) / r.direction.z);
      }
      EXPECT_NEAR(glm::length(hit[0] - hit[1]), 0.0, 1e-9);
      EXPECT_NEAR(glm::length(hit[0] - hit[2]), 0.0, 1e-9);
    }
  // A nearer point has crossed (negative) parallax: it appears further right to the left eye.
  glm::dvec2 pl, pr;
  ASSERT_TRUE(eyes[0].project({0, 0, 250}, &pl));
  ASSERT_TRUE(eyes[1].project({0, 0, 250}, &pr));
  EXPECT_GT(pl.x, pr.x);
}

TEST(Camera, RotationAboutAPivotKnownAnswerAndNoDrift) {
  const Camera c = perspective_camera({0, -100, 0}, {0, 0, 0}, {0, 0, 1}, 30, 64, 48);
  // A quarter turn about +z through the origin moves the eye from -y to +x.
  const Camera q = rotated_about(c, {0, 0, 0}, {0, 0, 1}, M_PI / 2);
  EXPECT_NEAR(q.eye.x, 100.0, 1e-9);
  EXPECT_NEAR(q.eye.y, 0.0, 1e-9);
  EXPECT_NEAR(q.forward.x, -1.0, 1e-12);
  EXPECT_NEAR(glm::dot(q.up, glm::dvec3(0, 0, 1)), 1.0, 1e-12);
  // Ten thousand small turns, one full circle in all: back where it started, frame still
  // orthonormal and right-handed as the original.
  Camera r = c;
  for (int i = 0; i < 10000; ++i) r = rotated_about(r, {0, 0, 0}, {0, 0, 1}, 2.0 * M_PI / 10000);
  EXPECT_NEAR(glm::length(r.eye - c.eye), 0.0, 1e-6);
  EXPECT_NEAR(glm::length(r.forward), 1.0, 1e-12);
  EXPECT_NEAR(glm::dot(r.forward, r.up), 0.0, 1e-12);
  EXPECT_NEAR(glm::length(r.right - c.right), 0.0, 1e-9);
  // Rays through the same pixel turn with the camera.
  const Ray a = c.ray(10.5, 20.5), b = q.ray(10.5, 20.5);
  EXPECT_NEAR(b.direction.x, -a.direction.y, 1e-12);
  EXPECT_NEAR(b.direction.y, a.direction.x, 1e-12);
}

TEST(Camera, RejectsDegenerateSetups) {
  EXPECT_ANY_THROW(perspective_camera({0, 0, 0}, {0, 0, 0}, {0, 1, 0}, 30, 10, 10));
  EXPECT_ANY_THROW(perspective_camera({0, 0, 0}, {0, 0, 1}, {0, 0, 1}, 30, 10, 10));
  EXPECT_ANY_THROW(perspective_camera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 180, 10, 10));
  const Camera c = perspective_camera({0, 0, 0}, {0, 0, 1}, {0, 1, 0}, 30, 10, 10);
  EXPECT_ANY_THROW(stereo_pair(c, 64, 0));
}

}  // namespace
}  // namespace vista

namespace vista {
namespace {

TEST(IntrinsicCamera, ProjectsLikeThePinholeModel) {
  // A camera 200 mm from the origin, turned a little, with an off-centre principal point.
  glm::dmat4 T = glm::rotate(glm::dmat4(1.0), 0.3, glm::normalize(glm::dvec3(1, 2, 0.5)));
  T[3] = glm::dvec4(5, -3, -200, 1);
  const double fx = 500, fy = 480, cx = 301.2, cy = 243.7;
  const Camera c = intrinsic_camera(T, fx, fy, cx, cy, 640, 480);
  for (const glm::dvec3 p :
       {glm::dvec3(0, 0, 0), glm::dvec3(30, -20, 10), glm::dvec3(-50, 40, 60)}) {
    const glm::dvec3 q = glm::dvec3(glm::inverse(T) * glm::dvec4(p, 1));
    const glm::dvec2 opencv(fx * q.x / q.z + cx, fy * q.y / q.z + cy);
    glm::dvec2 px;
    ASSERT_TRUE(c.project(p, &px));
    // Vista's pixel i spans [i, i+1); OpenCV's is centred on i.
    EXPECT_NEAR(px.x - 0.5, opencv.x, 1e-9);
    EXPECT_NEAR(px.y - 0.5, opencv.y, 1e-9);
    // And the ray through that pixel passes through the point.
    const Ray r = c.ray(px.x, px.y);
    const glm::dvec3 d = p - r.origin;
    EXPECT_NEAR(glm::length(glm::cross(d, r.direction)) / glm::length(d), 0.0, 1e-9);
  }
  EXPECT_THROW(intrinsic_camera(T, 0, fy, cx, cy, 640, 480), InputError);
}

}  // namespace
}  // namespace vista
