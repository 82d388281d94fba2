// The legend's entries and the picked point's values asserted against what the scene holds:
// labels and colours in their order, and at a picked pixel the analytic surface point with
// the dose and anatomy there.
#include <gtest/gtest.h>

#include "render/legend.h"
#include "render/pick.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

TEST(Legend, DoseSurfacesThenContourLevelsThenVisibleStructuresWithTheirColours) {
  RenderVolume dose =
      test::sampled_volume(test::cube_grid(4), [](const glm::dvec3&) { return 1.0; });
  LabelVolume labels;
  RenderScene s;
  s.dose = &dose;
  s.dose_surfaces = {{20.0f, {1, 0, 0}, 0.5f}, {45.5f, {0, 1, 0}, 0.5f}};
  s.cut_plane.polygon_index = 0;
  s.cut_plane.contour_levels = {5.0f, 12.25f, 60.0f};
  s.cut_plane.contour_colors = {{0, 0, 1}, {1, 1, 0}, {1, 0, 1}};
  s.labels = &labels;
  const std::string long_name(60, 'x');
  s.structures = {{"PTV", {0.2f, 0.4f, 0.6f}, 0.5f, true},
                  {"hidden", {1, 1, 1}, 0.5f, false},
                  {"clear", {1, 1, 1}, 0.0f, true},
                  {long_name, {0.9f, 0.1f, 0.1f}, 0.3f, true}};
  Legend legend;
  legend_entries(s, "Gy", &legend);
  const std::vector<std::pair<std::string, glm::vec3>> want = {
      {"Dose 20.0 Gy", {1, 0, 0}},
      {"Dose 45.5 Gy", {0, 1, 0}},
      {"Line 5.0 Gy", {0, 0, 1}},
      {"Line 12.2 Gy", {1, 1, 0}},
      {"Line 60.0 Gy", {1, 0, 1}},
      {"PTV", {0.2f, 0.4f, 0.6f}},
      {std::string(47, 'x'), {0.9f, 0.1f, 0.1f}}};
  ASSERT_EQ(legend.count, int(want.size()));
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(legend.entries[i].label(), want[i].first) << i;
    EXPECT_EQ(legend.entries[i].color, want[i].second) << i;
  }
  // Without a cut plane its levels are not listed; in MIP nothing is.
  s.cut_plane.polygon_index = -1;
  legend_entries(s, "Gy", &legend);
  EXPECT_EQ(legend.count, 4);
  s.mode = RenderMode::mip;
  legend_entries(s, "Gy", &legend);
  EXPECT_EQ(legend.count, 0);
}

TEST(Legend, DrawnAsSwatchesInTheTopLeftCornerOnly) {
  Legend legend;
  legend.add({1, 0, 0}, "Dose 20.0 Gy");
  legend.add({0, 0, 1}, "PTV");
  RgbImage img(640, 512);
  draw_legend(img, legend);
  int red = 0, blue = 0, outside = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const uint8_t* p = img.at(x, y);
      const bool drawn = p[0] || p[1] || p[2];
      if (drawn && (x >= img.width / 2 || y >= img.height / 2)) ++outside;
      red += p[0] == 255 && p[1] == 0 && p[2] == 0;
      blue += p[0] == 0 && p[1] == 0 && p[2] == 255;
    }
  EXPECT_GT(red, 20);  // a solid swatch of each entry's colour
  EXPECT_GT(blue, 20);
  EXPECT_EQ(outside, 0);
}

// A sphere of radius 10 mm at iso 0 of f = 10 - |p - c| and a dose linear in x: the picked
// centre pixel is the sphere's near pole, with the dose of the field there and the anatomy at
// the isovalue; a pixel beside the sphere meets nothing opaque.
TEST(Pick, ThePickedPixelIsTheSurfacePointWithItsDoseAndAnatomy) {
  const glm::dvec3 c(20, 20, 20);
  test::IsoScene s(
      test::sampled_volume(test::cube_grid(41),
                           [&](const glm::dvec3& p) { return 10.0 - glm::length(p - c); }),
      {{0.0f, {1, 1, 1}, 1.0f}});
  RenderVolume dose = test::sampled_volume(test::cube_grid(21, 2.0),
                                           [](const glm::dvec3& p) { return 2.0 + 0.5 * p.x; });
  s.scene.dose = &dose;
  const Camera cam = perspective_camera({20, 20, 120}, c, {0, 1, 0}, 20, 65, 65);
  RayCaster caster;
  caster.begin_frame(s.scene, cam);
  const auto q = pick_pixel(caster, 32, 32);
  ASSERT_TRUE(q.has_value());
  const glm::dvec3 pole = c + glm::dvec3(0, 0, 10);
  EXPECT_LT(glm::length(q->point - pole), 0.05)
      << q->point.x << " " << q->point.y << " " << q->point.z;
  ASSERT_TRUE(q->dose.has_value());
  EXPECT_NEAR(*q->dose, 2.0 + 0.5 * q->point.x, 1e-4);  // trilinear is exact on a linear field
  ASSERT_TRUE(q->anatomy.has_value());
  EXPECT_NEAR(*q->anatomy, 0.0, 0.05);
  EXPECT_FALSE(pick_pixel(caster, 1, 1).has_value());
}

}  // namespace
}  // namespace vista
