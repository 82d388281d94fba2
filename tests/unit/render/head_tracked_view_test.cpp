// Head-tracked frusta with known answers: the screen's corners project onto the image corners
// from any eye, a centred eye gives the symmetric frustum of the right angle, points on the
// screen have zero parallax between the eyes, degenerate screens and eyes behind the screen
// are refused; HMD eyes sit ipd apart with their asymmetric windows; the lens warp and its
// inverse round-trip, and warping a uniform image leaves its centre unchanged.
#include <gtest/gtest.h>

#include <cmath>

#include "render/head_tracked_view.h"

namespace vista {
namespace {

// A 400 x 300 mm screen in the z = 0 plane, facing +z.
const ScreenCorners kScreen{{-200, -150, 0}, {200, -150, 0}, {-200, 150, 0}};

TEST(ScreenCamera, CornersProjectOntoImageCornersFromAnyEye) {
  for (const glm::dvec3 eye :
       {glm::dvec3(0, 0, 600), glm::dvec3(150, -80, 450), glm::dvec3(-500, 300, 200)}) {
    Camera c;
    ASSERT_TRUE(screen_camera(eye, kScreen, 800, 600, &c));
    glm::dvec2 px;
    ASSERT_TRUE(c.project(kScreen.lower_left, &px));
    EXPECT_NEAR(px.x, 0, 1e-9);
    EXPECT_NEAR(px.y, 600, 1e-9);
    ASSERT_TRUE(c.project({200, 150, 0}, &px));  // upper right
    EXPECT_NEAR(px.x, 800, 1e-9);
    EXPECT_NEAR(px.y, 0, 1e-9);
    // A point behind the screen on the line from the eye through the screen centre lands on
    // the image centre.
    const glm::dvec3 behind = eye + (glm::dvec3(0, 0, 0) - eye) * 2.5;
    ASSERT_TRUE(c.project(behind, &px));
    EXPECT_NEAR(px.x, 400, 1e-9);
    EXPECT_NEAR(px.y, 300, 1e-9);
  }
}

TEST(ScreenCamera, CentredEyeGivesTheSymmetricFrustum) {
  Camera c;
  ASSERT_TRUE(screen_camera({0, 0, 600}, kScreen, 800, 600, &c));
  EXPECT_NEAR(c.left, -200, 1e-12);
  EXPECT_NEAR(c.right_edge, 200, 1e-12);
  EXPECT_NEAR(c.focal, 600, 1e-12);
  // Vertical field of view 2 atan(150 / 600).
  const Ray top = c.ray(400, 0);
  EXPECT_NEAR(std::acos(glm::dot(top.direction, c.forward)), std::atan(150.0 / 600.0), 1e-9);
}

TEST(ScreenCamera, PointsOnTheScreenHaveZeroParallax) {
  std::array<Camera, 2> eyes;
  ASSERT_TRUE(screen_stereo_cameras({30, 10, 550}, glm::angleAxis(0.2, glm::dvec3(0, 1, 0)), 64,
                                    kScreen, 800, 600, &eyes));
  EXPECT_NEAR(glm::length(eyes[1].eye - eyes[0].eye), 64, 1e-9);
  for (const glm::dvec3 p : {glm::dvec3(0, 0, 0), glm::dvec3(120, -70, 0)}) {
    glm::dvec2 a, b;
    ASSERT_TRUE(eyes[0].project(p, &a));
    ASSERT_TRUE(eyes[1].project(p, &b));
    EXPECT_NEAR(glm::length(a - b), 0, 1e-9);
  }
  glm::dvec2 a, b;  // a point in front of the screen shows crossed parallax
  ASSERT_TRUE(eyes[0].project({0, 0, 100}, &a));
  ASSERT_TRUE(eyes[1].project({0, 0, 100}, &b));
  EXPECT_GT(a.x, b.x);
}

TEST(ScreenCamera, DegenerateScreensAndEyesBehindAreRefused) {
  Camera c;
  c.focal = 42;
  EXPECT_FALSE(screen_camera({0, 0, -10}, kScreen, 8, 6, &c));  // behind
  EXPECT_FALSE(screen_camera({0, 0, 0}, kScreen, 8, 6, &c));    // on the plane
  EXPECT_FALSE(screen_camera({0, 0, 600}, {{0, 0, 0}, {0, 0, 0}, {0, 1, 0}}, 8, 6, &c));
  EXPECT_FALSE(
      screen_camera({0, 0, 600}, {{0, 0, 0}, {1, 0, 0}, {0.5, 1, 0}}, 8, 6, &c));  // sheared
  EXPECT_FALSE(screen_camera({NAN, 0, 600}, kScreen, 8, 6, &c));
  EXPECT_EQ(c.focal, 42);  // untouched
  // Grazing: the eye nearly in the screen plane still gives a finite camera.
  ASSERT_TRUE(screen_camera({0, 0, 1e-3}, kScreen, 8, 6, &c));
  EXPECT_TRUE(std::isfinite(c.left) && std::isfinite(c.focal));
}

TEST(HmdEyes, IpdApartWithTheirAsymmetricWindows) {
  HmdOptics o;
  o.ipd_mm = 63;
  o.fov[0] = {0.9, 0.7, 0.8, 0.85};  // wider to the outside
  o.fov[1] = {0.7, 0.9, 0.8, 0.85};
  const glm::dquat q = glm::angleAxis(0.5, glm::dvec3(0, 1, 0));
  const auto eyes = hmd_eye_cameras({10, 1600, -300}, q, o, 640, 800);
  EXPECT_NEAR(glm::length(eyes[1].eye - eyes[0].eye), 63, 1e-9);
  EXPECT_NEAR(glm::dot(eyes[1].eye - eyes[0].eye, q * glm::dvec3(1, 0, 0)), 63, 1e-9);
  EXPECT_NEAR(glm::length(eyes[0].forward - q * glm::dvec3(0, 0, -1)), 0, 1e-12);
  // The left image edge of the left eye is 0.9 rad from its axis, measured in its horizontal
  // plane.
  const Ray edge = eyes[0].ray(0, 400);
  EXPECT_NEAR(std::atan2(-glm::dot(edge.direction, eyes[0].right),
                         glm::dot(edge.direction, eyes[0].forward)),
              0.9, 1e-9);
  EXPECT_NEAR(eyes[1].right_edge, std::tan(0.9), 1e-12);
}

TEST(LensDistortion, InverseRoundTripsAndTheCentreStays) {
  LensDistortion d;
  d.scale = 1.7;
  d.centre = {0.15, 0};
  for (double x = -1; x <= 1; x += 0.25) {
    for (double y = -0.8; y <= 0.8; y += 0.2) {
      const glm::dvec2 p(x, y);
      const glm::dvec2 back = distortion_display_point(d, distortion_source(d, p));
      EXPECT_NEAR(glm::length(back - p), 0, 1e-10) << x << " " << y;
    }
  }
  EXPECT_NEAR(glm::length(distortion_source(d, d.centre) - d.centre), 0, 1e-15);
  // Barrel: further out, the display samples proportionally further out in the rendering.
  const double r1 =
      glm::length(distortion_source(d, d.centre + glm::dvec2(0.2, 0)) - d.centre) / 0.2;
  const double r2 =
      glm::length(distortion_source(d, d.centre + glm::dvec2(0.8, 0)) - d.centre) / 0.8;
  EXPECT_GT(r2, r1);
}

TEST(LensDistortion, WarpKeepsAUniformCentreAndBlacksTheOutside) {
  RgbImage in(64, 48);
  for (auto& v : in.rgb) v = 200;
  LensDistortion d;
  d.scale = 1.0;  // no shrink: the corners sample outside the rendering
  RgbImage out;
  predistort(in, d, &out);
  ASSERT_EQ(out.width, 64);
  EXPECT_EQ(out.at(32, 24)[0], 200);
  EXPECT_EQ(out.at(0, 0)[1], 0);
}

}  // namespace
}  // namespace vista
