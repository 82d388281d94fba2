// Cut-plane isocontours on linear dose fields lie within a tenth of a voxel of the exact line.
#include <gtest/gtest.h>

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

// Dose grid 41 x 41 x 5 voxels of 2 mm; an axial cut plane through z = 4 mm, seen from above
// by an orthographic camera at 0.4 mm per pixel (a fifth of a voxel).
void render_contour(ContourCase& c, const std::function<double(const glm::dvec3&)>& dose,
                    float level) {
  GridGeometry g = test::cube_grid(41, 2.0);
  g.dims.z = 5;
  c.dose = test::sampled_volume(g, dose);
  c.scene.dose = &c.dose;
  c.scene.lighting = test::flat_lighting();
  Polygon p;
  p.vertices = clip_plane_to_box({{0, 0, 4.0}, {0, 0, 1}}, g.T_patient_index(), g.dims);
  ASSERT_EQ(p.vertices.size(), 4u);
  p.is_cut_plane = true;
  p.color = glm::vec3(0.5f);
  p.finalize("test");
  c.scene.polygons = {p};
  c.scene.cut_plane.polygon_index = 0;
  c.scene.cut_plane.contour_levels = {level};
  c.scene.cut_plane.contour_colors = {{1.0f, 0.0f, 0.0f}};
  c.scene.cut_plane.contour_width_px = 1.5f;
  c.camera = orthographic_camera({40, 40, 100}, {40, 40, 4}, {0, 1, 0}, 64.0, 160, 160);
  FrameRenderer r(2, 16);
  r.render(c.scene, c.camera, FrameSettings::every_pixel(), c.fb);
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
  Polygon p;
  p.vertices = clip_plane_to_box({{0, 0, 4.0}, {0, 0, 1}}, g.T_patient_index(), g.dims);
  p.is_cut_plane = true;
  p.color = glm::vec3(0.5f);
  p.opacity = 1.0f;
  p.finalize("test");
  scene.polygons = {p};
  scene.cut_plane.polygon_index = 0;
  scene.cut_plane.ultrasound_window = 255.0f;
  scene.cut_plane.ultrasound_level = 127.5f;
  scene.cut_plane.ultrasound_opacity = 0.8f;
  const Camera cam = orthographic_camera({40, 40, 100}, {40, 40, 4}, {0, 1, 0}, 64.0, 160, 160);
  FrameRenderer r(2, 16);
  Frame fb;
  r.render(scene, cam, FrameSettings::every_pixel(), fb);
  // x = 20 mm (pixel 30): 0.5 grey blended 80 % towards 204/255 = 0.8 -> 0.74.
  EXPECT_NEAR(fb.lattice.at(30, 80).color.r, 0.5f + 0.8f * (0.8f - 0.5f), 1e-3);
  // x = 60 mm (pixel 130): no echoes there, the plane's own grey.
  EXPECT_NEAR(fb.lattice.at(130, 80).color.r, 0.5f, 1e-3);
  // Switched off, the echoes are gone.
  scene.cut_plane.show_ultrasound = false;
  r.render(scene, cam, FrameSettings::every_pixel(), fb);
  EXPECT_NEAR(fb.lattice.at(30, 80).color.r, 0.5f, 1e-3);
}

}  // namespace
}  // namespace vista
