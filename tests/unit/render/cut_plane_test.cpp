// The cut plane: dose isocontours on linear fields within a tenth of a voxel of the exact line
// (one level or seven at once, axial or oblique planes), the anatomy through its grey window,
// and reconstructed ultrasound over it.
#include <gtest/gtest.h>

#include <algorithm>

#include "render/frame_renderer.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

struct ContourCase {
  RenderVolume dose;
  RenderScene scene;
  Camera camera;
  Frame fb;
};

// `plane` clipped to grid g's box as the scene's cut plane.
void add_cut_plane(RenderScene& scene, const GridGeometry& g, const Plane& plane,
                   float opacity = Polygon{}.opacity) {
  Polygon p;
  p.vertices = clip_plane_to_box(plane, g.T_patient_index(), g.dims);
  ASSERT_GE(p.vertices.size(), 3u);
  p.is_cut_plane = true;
  p.color = glm::vec3(0.5f);
  p.opacity = opacity;
  p.finalize("test");
  scene.polygons = {p};
  scene.cut_plane.polygon_index = 0;
}

// Seen from above by an orthographic camera at 0.4 mm per pixel (a fifth of a 2 mm voxel).
Camera top_view() {
  return orthographic_camera({40, 40, 100}, {40, 40, 4}, {0, 1, 0}, 64.0, 160, 160);
}

void render_every_pixel(const RenderScene& scene, const Camera& cam, Frame& fb) {
  FrameRenderer r(2, 16);
  r.render(scene, cam, FrameSettings::every_pixel(), fb);
}

// Dose grid 41 x 41 x `nz` voxels of 2 mm, cut by `plane` with contours at `levels` in
// `colors`, seen by `camera`.
void render_contours(ContourCase& c, const std::function<double(const glm::dvec3&)>& dose, int nz,
                     const Plane& plane, const std::vector<float>& levels,
                     const std::vector<glm::vec3>& colors, const Camera& camera) {
  GridGeometry g = test::cube_grid(41, 2.0);
  g.dims.z = nz;
  c.dose = test::sampled_volume(g, dose);
  c.scene.dose = &c.dose;
  c.scene.lighting = test::flat_lighting();
  add_cut_plane(c.scene, g, plane);
  c.scene.cut_plane.contour_levels = levels;
  c.scene.cut_plane.contour_colors = colors;
  c.scene.cut_plane.contour_width_px = 1.5f;
  c.camera = camera;
  render_every_pixel(c.scene, c.camera, c.fb);
}

// An axial cut plane through z = 4 mm of a 5-slice grid, seen from above by an orthographic
// camera at 0.4 mm per pixel (a fifth of a voxel), one red contour at `level`.
void render_contour(ContourCase& c, const std::function<double(const glm::dvec3&)>& dose,
                    float level) {
  render_contours(c, dose, 5, {{0, 0, 4.0}, {0, 0, 1}}, {level}, {{1.0f, 0.0f, 0.0f}}, top_view());
}

// Coverage of the contour colour at a pixel: the plane grey 0.5 is blended towards red.
double coverage(const PixelResult& p) {
  return 1.0 - 2.0 * double(p.color.g);
}

glm::dvec3 pixel_point(const Camera& cam, int x, int y) {
  const Ray r = cam.ray(x + 0.5, y + 0.5);
  return r.origin + r.direction * ((4.0 - r.origin.z) / r.direction.z);
}

TEST(CutPlaneContours, LinearRampAlongXLiesOnTheExactLine) {
  ContourCase c;
  // 0.5 Gy per mm along x: level 17.3 Gy lies at x = 34.6 mm, between grid lines.
  render_contour(
      c, [](const glm::dvec3& p) { return 0.5 * p.x; }, 17.3f);
  const double voxel = 2.0;
  for (int y = 10; y < 150; ++y) {
    double sw = 0.0, swx = 0.0;
    for (int x = 0; x < 160; ++x) {
      const double w = coverage(c.fb.lattice.at(x, y));
      if (w <= 1e-6) continue;
      sw += w;
      swx += w * pixel_point(c.camera, x, y).x;
    }
    ASSERT_GT(sw, 0.0) << "row " << y << " shows no contour";
    EXPECT_NEAR(swx / sw, 34.6, 0.1 * voxel) << "row " << y;
    // The drawn width matches the requested 1.5 pixels (0.6 mm).
    EXPECT_NEAR(sw * 0.4, 0.6, 0.15) << "row " << y;
  }
}

TEST(CutPlaneContours, ObliqueGradientLiesOnTheExactLine) {
  ContourCase c;
  // Gradient 0.5 Gy/mm along (0.6, 0.8): the 30 Gy contour is the line 0.6 x + 0.8 y = 60.
  render_contour(
      c, [](const glm::dvec3& p) { return 0.3 * p.x + 0.4 * p.y; }, 30.0f);
  double sw = 0.0, swd = 0.0, worst = 0.0;
  for (int y = 0; y < 160; ++y)
    for (int x = 0; x < 160; ++x) {
      const double w = coverage(c.fb.lattice.at(x, y));
      if (w <= 1e-6) continue;
      const glm::dvec3 p = pixel_point(c.camera, x, y);
      const double d = 0.6 * p.x + 0.8 * p.y - 60.0;
      sw += w;
      swd += w * d;
      if (w > 0.99) worst = std::max(worst, std::abs(d));
    }
  ASSERT_GT(sw, 50.0);
  EXPECT_NEAR(swd / sw, 0.0, 0.1 * 2.0);  // no bias across the line
  EXPECT_LT(worst, 0.3 + 0.2);            // fully covered pixels lie within the half width
}

// Seven levels at once (the most a cut plane takes), each in its own colour: every line lies
// on its own exact position, in its own colour, none lost or swapped.
TEST(CutPlaneContours, SevenLevelsAtOnceEachOnItsLineInItsColour) {
  ContourCase c;
  const std::vector<float> levels = {5, 10, 15, 20, 25, 30, 35};  // 0.5 Gy/mm: x = 2 level
  const std::vector<glm::vec3> colors = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}, {1, 1, 0},
                                         {1, 0, 1}, {0, 1, 1}, {1, 1, 1}};
  render_contours(
      c, [](const glm::dvec3& p) { return 0.5 * p.x; }, 5, {{0, 0, 4.0}, {0, 0, 1}}, levels, colors,
      top_view());
  for (size_t l = 0; l < levels.size(); ++l) {
    const double want_x = 2.0 * levels[l];
    const glm::dvec3 dir = glm::normalize(glm::dvec3(colors[l]) - 0.5);
    for (int y = 20; y < 140; y += 10) {
      double sw = 0.0, swx = 0.0;
      for (int x = 0; x < 160; ++x) {
        const glm::dvec3 px = pixel_point(c.camera, x, y);
        if (std::abs(px.x - want_x) > 5.0) continue;  // the lines are 10 mm apart
        const glm::dvec3 off = glm::dvec3(c.fb.lattice.at(x, y).color) - 0.5;
        const double w = glm::length(off);
        if (w <= 1e-6) continue;
        // The blend moves the plane's grey towards this level's colour, no other.
        EXPECT_GT(glm::dot(off / w, dir), 0.99) << "level " << levels[l] << " row " << y;
        sw += w;
        swx += w * px.x;
      }
      ASSERT_GT(sw, 0.0) << "level " << levels[l] << " missing in row " << y;
      EXPECT_NEAR(swx / sw, want_x, 0.1 * 2.0) << "level " << levels[l] << " row " << y;
    }
  }
}

// A cut plane tilted out of every axis (normal (1, 1, 1)): the contour of a dose linear in x
// is where the plane meets x = 2 level, seen head-on through the plane.
TEST(CutPlaneContours, ObliquePlaneContourLiesOnThePlanesLine) {
  ContourCase c;
  const glm::dvec3 centre(40, 40, 40), n = glm::normalize(glm::dvec3(1, 1, 1));
  render_contours(
      c, [](const glm::dvec3& p) { return 0.5 * p.x; }, 41, {centre, n}, {21.3f},
      {{1.0f, 0.0f, 0.0f}},
      orthographic_camera(centre + n * 200.0, centre, {0, 0, 1}, 64.0, 160, 160));
  double sw = 0.0, swx = 0.0;
  int rows_with_line = 0;
  for (int y = 0; y < 160; ++y) {
    double row = 0.0;
    for (int x = 0; x < 160; ++x) {
      const double w = coverage(c.fb.lattice.at(x, y));
      if (w <= 1e-6) continue;
      const Ray r = c.camera.ray(x + 0.5, y + 0.5);
      const glm::dvec3 p =
          r.origin + r.direction * (glm::dot(centre - r.origin, n) / glm::dot(r.direction, n));
      sw += w;
      swx += w * p.x;
      row += w;
      if (w > 0.99) {
        EXPECT_NEAR(p.x, 42.6, 0.6) << x << "," << y;  // within the half width
      }
    }
    rows_with_line += row > 0.0;
  }
  EXPECT_GT(rows_with_line, 60);
  EXPECT_NEAR(swx / sw, 42.6, 0.1 * 2.0);
}

// The anatomy on the plane through its grey window: a CT ramp of 25 units per mm along x with
// window 400, level 1000 is black up to x = 32 mm, white from 48, linear between (exact for a
// linear field), and the plane fades out below an eighth of the window (air shows the scene).
TEST(CutPlaneAnatomy, GreyFollowsTheWindowAndLevelAndAirFadesOut) {
  GridGeometry g = test::cube_grid(41, 2.0);
  g.dims.z = 5;
  test::IsoScene a(test::sampled_volume(g, [](const glm::dvec3& p) { return 25.0 * p.x; }), {});
  RenderScene& scene = a.scene;
  add_cut_plane(scene, g, {{0, 0, 4.0}, {0, 0, 1}}, 1.0f);
  scene.cut_plane.window = 400.0f;
  scene.cut_plane.level = 1000.0f;
  const Camera cam = top_view();
  Frame fb;
  render_every_pixel(scene, cam, fb);
  int grey_pixels = 0, air_pixels = 0;
  for (int y = 10; y < 150; y += 7)
    for (int x = 0; x < 160; ++x) {
      const double px = pixel_point(cam, x, y).x;
      const PixelResult& q = fb.lattice.at(x, y);
      const double want = std::clamp((25.0 * px - 800.0) / 400.0, 0.0, 1.0);
      if (want > 0.125) {
        ASSERT_EQ(q.alpha, 1.0f) << x << "," << y;
        ASSERT_NEAR(q.color.r, want, 2e-3) << "x = " << px << " mm";
        ++grey_pixels;
      } else if (want == 0.0) {
        ASSERT_EQ(q.alpha, 0.0f) << "air at x = " << px << " mm hides the scene";
        ++air_pixels;
      }
    }
  EXPECT_GT(grey_pixels, 1000);
  EXPECT_GT(air_pixels, 500);
}

// Reconstructed ultrasound on the cut plane: its grey through its own window, blended over the
// plane by its opacity, only where the reconstruction holds a value (0: nothing pasted there).
TEST(CutPlaneUltrasound, EchoesShowInTheirWindowWhereTheVolumeHasThem) {
  GridGeometry g = test::cube_grid(41, 2.0);
  g.dims.z = 5;
  // Echo 204 on the half x < 40 mm, nothing (0) beyond.
  const RenderVolume us =
      test::sampled_volume(g, [](const glm::dvec3& p) { return p.x < 40.0 ? 204.0 : 0.0; });
  RenderScene scene;
  scene.ultrasound = &us;
  scene.lighting = test::flat_lighting();
  add_cut_plane(scene, g, {{0, 0, 4.0}, {0, 0, 1}}, 1.0f);
  scene.cut_plane.ultrasound_window = 255.0f;
  scene.cut_plane.ultrasound_level = 127.5f;
  scene.cut_plane.ultrasound_opacity = 0.8f;
  const Camera cam = top_view();
  Frame fb;
  render_every_pixel(scene, cam, fb);
  // x = 20 mm (pixel 30): 0.5 grey blended 80 % towards 204/255 = 0.8 -> 0.74.
  EXPECT_NEAR(fb.lattice.at(30, 80).color.r, 0.5f + 0.8f * (0.8f - 0.5f), 1e-3);
  // x = 60 mm (pixel 130): no echoes there, the plane's own grey.
  EXPECT_NEAR(fb.lattice.at(130, 80).color.r, 0.5f, 1e-3);
  // Switched off, the echoes are gone.
  scene.cut_plane.show_ultrasound = false;
  render_every_pixel(scene, cam, fb);
  EXPECT_NEAR(fb.lattice.at(30, 80).color.r, 0.5f, 1e-3);
}

}  // namespace
}  // namespace vista
