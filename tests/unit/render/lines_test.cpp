// Lines are depth-tested against the ray-cast surfaces and against each other.
#include "render/lines.h"

#include <gtest/gtest.h>

#include <cmath>

#include "render/frame_renderer.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

struct LineScene {
  test::IsoScene iso;
  Camera cam;
  Frame fb;
  LineScene()
      : iso(test::sampled_volume(
                test::cube_grid(49),
                [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(24.0)); }),
            {{10.0f, {1, 0, 0}, 1.0f}}),
        cam(perspective_camera({24, 24, -60}, {24, 24, 24}, {0, 1, 0}, 30, 128, 128)) {
    FrameRenderer r(2);
    r.render(iso.scene, cam, FrameSettings::every_pixel(), fb);
  }
  glm::vec3 colour_at(const glm::dvec3& p) {
    glm::dvec2 px;
    EXPECT_TRUE(cam.project(p, &px));
    return glm::vec3(fb.image.at(int(px.x), int(px.y)));
  }
};

TEST(Lines, HiddenBehindAnOpaqueSurfaceShownInFront) {
  LineScene s;
  // The opaque red sphere spans z in [14, 34] on the axis.
  const std::vector<LineSegment> lines = {
      {{14, 24.5, 5}, {34, 24.5, 5}, {1, 1, 1}, 2.0f, 1.0f},    // in front of the sphere
      {{14, 23.5, 45}, {34, 23.5, 45}, {0, 1, 0}, 2.0f, 1.0f},  // behind it
      {{44, 20, 45}, {44, 28, 45}, {0, 0, 1}, 2.0f, 1.0f},      // behind, but beside it
  };
  LineDepth scratch;
  draw_lines(lines, s.cam, s.fb.lattice, 1, s.fb.image, scratch);
  const glm::vec3 front = s.colour_at({24, 24.5, 5});
  EXPECT_GT(front.g, 0.9f);
  EXPECT_GT(front.b, 0.9f);
  const glm::vec3 behind = s.colour_at({24, 23.5, 45});
  EXPECT_LT(behind.g, 0.05f);  // the sphere's red, untouched
  EXPECT_GT(behind.r, 0.5f);
  const glm::vec3 beside = s.colour_at({44, 24, 45});
  EXPECT_GT(beside.b, 0.9f);
}

TEST(Lines, NearerLineHidesFartherOne) {
  LineScene s;
  // Two crossing lines in empty space next to the sphere; draw the far one last.
  const std::vector<LineSegment> lines = {
      {{33, 14, -10}, {33, 34, -10}, {0, 1, 0}, 3.0f, 1.0f},  // near
      {{25, 24, 0}, {45, 24, 0}, {0, 0, 1}, 3.0f, 1.0f},      // far, drawn after
  };
  LineDepth scratch;
  draw_lines(lines, s.cam, s.fb.lattice, 1, s.fb.image, scratch);
  glm::dvec2 px;
  ASSERT_TRUE(s.cam.project({33, 24, -10}, &px));
  const glm::vec4& p = s.fb.image.at(int(px.x), int(px.y));
  EXPECT_GT(p.g, 0.9f);
  EXPECT_LT(p.b, 0.1f);
}

// The scratch is reset after each call: a frame drawn with the scratch of an earlier frame
// (whose near line covered these pixels) equals one drawn with a fresh scratch, and the
// scratch is left as it was given, infinite everywhere.
TEST(Lines, ReusedScratchForgetsTheLastFramesLines) {
  LineScene s;
  const ColorImage before = s.fb.image;
  const std::vector<LineSegment> near = {{{33, 14, -10}, {33, 34, -10}, {0, 1, 0}, 3.0f, 1.0f}};
  const std::vector<LineSegment> far = {{{25, 24, 0}, {45, 24, 0}, {0, 0, 1}, 3.0f, 1.0f}};
  LineDepth reused;
  draw_lines(near, s.cam, s.fb.lattice, 1, s.fb.image, reused);
  for (float d : reused.depth) ASSERT_TRUE(std::isinf(d));
  ColorImage with_reused = before, with_fresh = before;
  draw_lines(far, s.cam, s.fb.lattice, 1, with_reused, reused);
  LineDepth fresh;
  draw_lines(far, s.cam, s.fb.lattice, 1, with_fresh, fresh);
  int drawn = 0;
  for (size_t i = 0; i < with_fresh.rgba.size(); ++i) {
    ASSERT_EQ(with_reused.rgba[i], with_fresh.rgba[i]) << "pixel " << i;
    drawn += with_fresh.rgba[i] != before.rgba[i];
  }
  EXPECT_GT(drawn, 20);  // the far line is drawn where the near one was last frame
  glm::dvec2 px;
  ASSERT_TRUE(s.cam.project({33, 24, 0}, &px));
  EXPECT_GT(with_reused.at(int(px.x), int(px.y)).b, 0.9f);
}

// Shared among workers by rows, the lines draw the same image as on one thread: crossing
// lines, one hidden behind the other, and lines that run through every worker's rows.
TEST(Lines, RowsSharedAmongWorkersDrawTheSameImage) {
  LineScene s;
  const std::vector<LineSegment> lines = {
      {{33, 14, -10}, {33, 34, -10}, {0, 1, 0}, 3.0f, 1.0f},  // near, vertical: every band
      {{25, 24, 0}, {45, 24, 0}, {0, 0, 1}, 3.0f, 1.0f},      // far, crossing it
      {{10, 10, 5}, {38, 38, 45}, {1, 1, 1}, 1.5f, 0.7f},     // diagonal, through the sphere
      {{14, 24.5, 5}, {34, 24.5, 5}, {1, 1, 0}, 2.0f, 1.0f},  // in front of the sphere
  };
  ColorImage serial = s.fb.image;
  LineDepth scratch;
  draw_lines(lines, s.cam, s.fb.lattice, 1, serial, scratch);
  int drawn = 0;
  for (size_t i = 0; i < serial.rgba.size(); ++i) drawn += serial.rgba[i] != s.fb.image.rgba[i];
  EXPECT_GT(drawn, 200);
  for (int threads : {1, 2, 3, 5}) {
    WorkerPool pool(threads);
    ColorImage shared = s.fb.image;
    draw_lines(lines, s.cam, s.fb.lattice, 1, shared, scratch, pool);
    for (size_t i = 0; i < serial.rgba.size(); ++i)
      ASSERT_EQ(shared.rgba[i], serial.rgba[i]) << threads << " threads, pixel " << i;
    for (float d : scratch.depth) ASSERT_TRUE(std::isinf(d)) << threads << " threads";
  }
}

TEST(Lines, SeenThroughATranslucentSurfaceAttenuated) {
  test::IsoScene iso(
      test::sampled_volume(test::cube_grid(49),
                           [](const glm::dvec3& p) { return glm::length(p - glm::dvec3(24.0)); }),
      {{10.0f, {0, 0, 0}, 0.5f}});  // black, half transparent: only dims
  iso.scene.opacity_cutoff = 1.0f;
  const Camera cam = perspective_camera({24, 24, -60}, {24, 24, 24}, {0, 1, 0}, 30, 64, 64);
  Frame fb;
  FrameRenderer r(1);
  r.render(iso.scene, cam, FrameSettings::every_pixel(), fb);
  // A white line inside the sphere: behind the front surface (alpha 0.5), in front of the back.
  LineDepth scratch;
  draw_lines({{{14, 24, 24}, {34, 24, 24}, {1, 1, 1}, 3.0f, 1.0f}}, cam, fb.lattice, 1, fb.image,
             scratch);
  glm::dvec2 px;
  ASSERT_TRUE(cam.project({24, 24, 24}, &px));
  EXPECT_NEAR(fb.image.at(int(px.x), int(px.y)).r, 0.5f, 0.02f);
}

}  // namespace
}  // namespace vista
