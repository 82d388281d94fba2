// Structure surfaces as the ray caster draws them (the half level of each label bit's
// trilinear indicator): hits on an analytic labelled sphere, depth order against a dose
// surface on another grid, brick skipping with label masks, many structures at once and the
// refusal past the limit. Pinned before the caster's rewrite (issue 17).
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "render/brick_grid.h"
#include "render/ray_caster.h"
#include "render/ray_compositing.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

// An anatomy no surface of which is ever met (all 0, isovalue 1000), with label bits: bit k
// set at voxels within radius[k] of the centre.
struct LabelledScene {
  test::IsoScene iso;
  LabelVolume labels;
  std::unique_ptr<LabelBricks> bricks;
  glm::dvec3 centre;
  double spacing;

  LabelledScene(int n, double spacing_mm, const std::vector<double>& radius)
      : iso(test::sampled_volume(test::cube_grid(n, spacing_mm, glm::dvec3(-3.0)),
                                 [](const glm::dvec3&) { return 0.0; }),
            {{1000.0f, {1, 1, 1}, 1.0f}}),
        spacing(spacing_mm) {
    const GridGeometry& g = iso.volume->geometry();
    centre = g.patient_from_index({n * 0.48, n * 0.51, n * 0.53});
    labels.geometry = g;
    labels.bits.assign(size_t(g.voxel_count()), 0u);
    size_t v = 0;
    for (int k = 0; k < g.dims.z; ++k)
      for (int j = 0; j < g.dims.y; ++j)
        for (int i = 0; i < g.dims.x; ++i, ++v) {
          const double d = glm::length(g.patient_from_index({i, j, k}) - centre);
          for (size_t s = 0; s < radius.size(); ++s)
            if (d <= radius[s]) labels.bits[v] |= 1u << s;
        }
    bricks = std::make_unique<LabelBricks>(LabelBricks::build(labels.bits.data(), g.dims));
    iso.scene.labels = &labels;
    iso.scene.label_bricks = bricks.get();
    for (size_t s = 0; s < radius.size(); ++s)
      iso.scene.structures.push_back({"s" + std::to_string(s), {0, 1, 0}, 1.0f, s == 0});
  }
  RenderScene& scene() { return iso.scene; }
};

Camera far_camera() {
  return perspective_camera({0, 0, -300}, {0, 0, 0}, {0, 1, 0}, 30, 64, 64);
}

// The indicator's half level lies between an inside and an outside voxel: in a cell with one
// of each, so within a cell diagonal of the sphere, and on average much nearer.
TEST(RayCasterStructures, AnAnalyticLabelledSphereIsHitWithinACell) {
  const double R = 14.0;
  LabelledScene ls(44, 1.5, {R});
  RayCaster caster;
  const Camera cam = far_camera();
  caster.begin_frame(ls.scene(), cam);
  double worst = 0.0, sum = 0.0;
  int n = 0;
  for (int k = 0; k < 400; ++k) {
    const double a = 0.9 * R * (k / 400.0 - 0.5) * 2.0, b = 0.37 * a;
    for (const glm::dvec3 dir :
         {glm::dvec3(1, 0, 0), glm::dvec3(0, -1, 0), glm::normalize(glm::dvec3(1, 1, -1))}) {
      // Aimed past the centre by (a, b) across the ray.
      const glm::dvec3 u = glm::normalize(glm::cross(dir, glm::dvec3(0.3, 0.5, 0.8)));
      const glm::dvec3 w = glm::cross(dir, u);
      const Ray ray{ls.centre - dir * (3.0 * R) + u * a + w * b, dir};
      const PixelResult px = caster.cast(ray);
      ASSERT_TRUE(std::isfinite(px.depth)) << "missed at offset " << a;
      const double e =
          std::abs(glm::length(ray.origin + ray.direction * double(px.depth) - ls.centre) - R);
      worst = std::max(worst, e);
      sum += e;
      ++n;
      EXPECT_NEAR(px.color.g, 1.0f, 1e-5);  // flat lighting: the structure's colour
      EXPECT_EQ(px.surfaces, add_surface(0u, uint32_t(cast_detail::EventKind::structure) << 8));
    }
  }
  EXPECT_LE(worst, std::sqrt(3.0) * ls.spacing);
  EXPECT_LT(sum / n, 0.5 * ls.spacing);
}

// Brick skipping with the label masks, and without them (every brick with labels walked), and
// with no skipping at all: the same picture.
TEST(RayCasterStructures, LabelMasksSkipBricksWithoutChangingThePicture) {
  LabelledScene ls(44, 1.5, {14.0, 6.0});
  ls.scene().structures[1].visible = true;
  ls.scene().structures[1].color = {1, 0, 0};
  ls.scene().structures[0].opacity = 0.4f;
  const Camera cam =
      perspective_camera(ls.centre + glm::dvec3(60, 25, -75), ls.centre, {0, 1, 0}, 30, 48, 48);
  auto render = [&](RenderScene scene, RayCounters* counters) {
    RayCaster caster;
    caster.begin_frame(scene, cam);
    std::vector<PixelResult> out;
    for (int y = 0; y < cam.height; ++y)
      for (int x = 0; x < cam.width; ++x)
        out.push_back(caster.cast(cam.ray(x + 0.5, y + 0.5), *counters));
    return out;
  };
  RayCounters with{}, without{}, none{};
  const auto a = render(ls.scene(), &with);
  RenderScene no_masks = ls.scene();
  no_masks.label_bricks = nullptr;
  const auto b = render(no_masks, &without);
  RenderScene no_skipping = ls.scene();
  no_skipping.empty_space_skipping = false;
  const auto c = render(no_skipping, &none);
  int shown = 0, both = 0;
  for (size_t i = 0; i < a.size(); ++i) {
    shown += a[i].alpha > 0.0f;
    both += a[i].alpha > 0.5f;  // through the translucent outer sphere onto the inner one
    for (const auto* other : {&b[i], &c[i]}) {
      ASSERT_EQ(a[i].surfaces, other->surfaces) << i;
      ASSERT_EQ(std::isfinite(a[i].depth), std::isfinite(other->depth)) << i;
      if (std::isfinite(a[i].depth)) {
        ASSERT_NEAR(a[i].depth, other->depth, 1e-3) << i;
      }
      ASSERT_NEAR(a[i].color.r, other->color.r, 1.0 / 255) << i;
      ASSERT_NEAR(a[i].color.g, other->color.g, 1.0 / 255) << i;
      ASSERT_NEAR(a[i].alpha, other->alpha, 1.0 / 255) << i;
    }
  }
  EXPECT_GT(shown, 300);
  EXPECT_GT(both, 50);
  EXPECT_LT(with.bricks_tested - with.bricks_skipped,
            without.bricks_tested - without.bricks_skipped)
      << "the masks should let rays pass bricks wholly inside or outside";
}

// A translucent dose surface in front of an opaque structure composites first, and the other
// way round; the dose lies on its own coarser grid, offset from the anatomy's.
TEST(RayCasterStructures, DepthOrderAgainstADoseSurfaceOnAnotherGrid) {
  LabelledScene ls(44, 1.5, {8.0, 16.0});
  const GridGeometry dg = test::cube_grid(30, 2.5, ls.centre - glm::dvec3(36.3, 35.1, 37.7));
  const RenderVolume dose =
      test::sampled_volume(dg, [&](const glm::dvec3& p) { return glm::length(p - ls.centre); });
  RenderScene& s = ls.scene();
  s.dose = &dose;
  s.opacity_cutoff = 1.0f;
  const Ray ray{ls.centre - glm::dvec3(0, 0, 60), {0, 0, 1}};
  const Camera cam = far_camera();
  auto cast = [&] {
    RayCaster caster;
    caster.begin_frame(s, cam);
    return caster.cast(ray);
  };
  // Dose at 12 mm (red, 0.4) around the structure of radius 8 (green, opaque).
  s.dose_surfaces = {{12.0f, {1, 0, 0}, 0.4f}};
  const PixelResult dose_first = cast();
  EXPECT_NEAR(dose_first.color.r, 0.4f, 1e-4);
  EXPECT_NEAR(dose_first.color.g, 0.6f, 1e-4);
  EXPECT_NEAR(dose_first.alpha, 1.0f, 1e-4);
  // Opacity reaches 1/2 at the structure, within a cell diagonal of its sphere.
  EXPECT_NEAR(dose_first.depth, 60.0 - 8.0, 1.5 * std::sqrt(3.0));

  // The structure of radius 16 (green, 0.4) around an opaque dose surface at 12 mm (red).
  s.structures[0].visible = false;
  s.structures[1].visible = true;
  s.structures[1].opacity = 0.4f;
  s.dose_surfaces = {{12.0f, {1, 0, 0}, 1.0f}};
  const PixelResult structure_first = cast();
  EXPECT_NEAR(structure_first.color.g, 0.4f, 1e-4);
  EXPECT_NEAR(structure_first.color.r, 0.6f, 1e-4);
  // The dose sphere, within 0.1 of its 2.5 mm voxels (a distance field sampled trilinearly).
  EXPECT_NEAR(structure_first.depth, 48.0, 0.1 * 2.5);
}

// Structures up to the limit draw at once (as an RTSTRUCT with dozens of ROIs gives); one past
// it is refused with a message, not drawn wrongly.
TEST(RayCasterStructures, ThirtyTwoStructuresDrawAndOneMoreIsRefused) {
  std::vector<double> radius;  // nested shells further apart than a voxel
  for (int k = 0; k < kMaxStructures; ++k) radius.push_back(55.0 - 1.7 * k);
  LabelledScene ls(84, 1.5, radius);
  RenderScene& s = ls.scene();
  for (int k = 0; k < kMaxStructures; ++k) {
    s.structures[size_t(k)].visible = true;
    s.structures[size_t(k)].opacity = 0.05f;
  }
  s.opacity_cutoff = 1.0f;
  RayCaster caster;
  const Camera cam = far_camera();
  caster.begin_frame(s, cam);
  const PixelResult px = caster.cast({ls.centre - glm::dvec3(0, 0, 100), {0, 0, 1}});
  // Through the centre every shell is met going in, outermost first, and again coming out.
  EXPECT_NEAR(px.alpha, 1.0 - std::pow(0.95, 2 * kMaxStructures), 1e-4);
  uint32_t expected = 0;
  const uint32_t structure = uint32_t(cast_detail::EventKind::structure) << 8;
  for (int k = 0; k < kMaxStructures; ++k)
    expected = add_surface(expected, structure | uint32_t(k));
  for (int k = kMaxStructures - 1; k >= 0; --k)
    expected = add_surface(expected, structure | uint32_t(k));
  EXPECT_EQ(px.surfaces, expected) << "the shells were not composited in depth order";
  s.structures.push_back({"one too many", {1, 1, 1}, 1.0f, true});
  EXPECT_THROW(caster.begin_frame(s, cam), InputError);
}

}  // namespace
}  // namespace vista
