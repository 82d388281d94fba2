// Analytic tests of the ray caster: sphere hits, depth-ordered compositing of surfaces in one
// cell (paper Fig. 8), a camera inside the volume, MIP, Beer-Lambert DVR, and hard cases.
#include "render/ray_caster.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "core/error.h"
#include "render/trilinear.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

using test::cube_grid;
using test::IsoScene;
using test::sampled_volume;

Camera any_camera() {
  return perspective_camera({0, 0, -100}, {0, 0, 0}, {0, 1, 0}, 40, 64, 64);
}

// Sphere of radius R around c as the isosurface |p - c| = R of a sampled distance field.
struct SphereCase {
  GridGeometry grid;
  glm::dvec3 centre;
  double radius;
};

SphereCase sphere_case(double spacing, glm::dmat3 direction = glm::dmat3(1.0)) {
  SphereCase s;
  s.grid = cube_grid(48, spacing, glm::dvec3(-10.0 * spacing));
  s.grid.direction = direction;
  s.centre = s.grid.patient_from_index({23.3, 24.1, 22.7});
  s.radius = 15.0 * spacing;
  return s;
}

IsoScene sphere_scene(const SphereCase& sc) {
  return IsoScene(
      sampled_volume(sc.grid, [&](const glm::dvec3& p) { return glm::length(p - sc.centre); }),
      {{float(sc.radius), glm::vec3(1.0f), 1.0f}});
}

// Random rays aimed at impact parameter b from the centre; returns the worst distance (in
// voxels) of a hit point from the true sphere, and counts rays that should hit but missed.
void check_sphere(const SphereCase& sc, double b_lo, double b_hi, int rays, double* worst,
                  int* missed, uint32_t seed) {
  IsoScene s = sphere_scene(sc);
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  std::uniform_real_distribution<double> ub(b_lo, b_hi);
  const double voxel = std::max({sc.grid.spacing.x, sc.grid.spacing.y, sc.grid.spacing.z});
  *worst = 0.0;
  *missed = 0;
  for (int i = 0; i < rays; ++i) {
    const glm::dvec3 dir = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    glm::dvec3 side = glm::normalize(glm::cross(dir, glm::dvec3(n(rng), n(rng), n(rng))));
    const glm::dvec3 closest = sc.centre + side * (ub(rng) * sc.radius);
    const Ray r{closest - dir * (20.0 * voxel), dir};
    const PixelResult px = caster.cast(r);
    if (!std::isfinite(px.depth)) {
      ++*missed;
      continue;
    }
    const glm::dvec3 hit = r.origin + r.direction * double(px.depth);
    *worst = std::max(*worst, std::abs(glm::length(hit - sc.centre) - sc.radius) / voxel);
  }
}

TEST(RayCasterSphere, HitsWithinFiveHundredthsOfAVoxel) {
  double worst;
  int missed;
  check_sphere(sphere_case(1.0), 0.0, 0.98, 3000, &worst, &missed, 1);
  EXPECT_EQ(missed, 0);
  EXPECT_LT(worst, 0.05);
}

TEST(RayCasterSphere, GrazingRaysStayAccurate) {
  double worst;
  int missed;
  // Impact parameters within 2 % of the radius: the rays meet the surface almost tangentially.
  check_sphere(sphere_case(1.0), 0.98, 0.998, 3000, &worst, &missed, 2);
  EXPECT_EQ(missed, 0);
  EXPECT_LT(worst, 0.05);
}

TEST(RayCasterSphere, RaysOutsideMiss) {
  double worst;
  int missed;
  check_sphere(sphere_case(1.0), 1.01, 1.5, 1000, &worst, &missed, 3);
  EXPECT_EQ(missed, 1000);
}

TEST(RayCasterSphere, ExtremeSpacingsAndObliqueGrids) {
  const double a = 0.7;
  const glm::dmat3 rot(std::cos(a), std::sin(a), 0, -std::sin(a) * 0.8, std::cos(a) * 0.8, 0.6,
                       std::sin(a) * 0.6, -std::cos(a) * 0.6, 0.8);
  for (double spacing : {1e-3, 1e3}) {
    double worst;
    int missed;
    check_sphere(sphere_case(spacing), 0.0, 0.99, 500, &worst, &missed, 4);
    EXPECT_EQ(missed, 0) << spacing;
    EXPECT_LT(worst, 0.05) << spacing;
  }
  double worst;
  int missed;
  check_sphere(sphere_case(0.9, rot), 0.0, 0.99, 1000, &worst, &missed, 5);
  EXPECT_EQ(missed, 0);
  EXPECT_LT(worst, 0.05);
  SphereCase aniso = sphere_case(1.0);
  aniso.grid.spacing = {0.5, 1.0, 1.5};
  aniso.grid.dims = {96, 48, 32};
  aniso.grid.origin = {-5.0, -10.0, -15.0};
  aniso.centre = {20.0, 14.0, 12.0};
  check_sphere(aniso, 0.0, 0.99, 1000, &worst, &missed, 6);
  EXPECT_EQ(missed, 0);
  EXPECT_LT(worst, 0.05);
}

// Fig. 8: three surfaces inside one cell, detected in order <1,2,3>, lying in depth order
// <2,1,3>. One 2x2x2 cell whose value rises linearly from 0 to 100 along x.
TEST(RayCasterCompositing, SurfacesInOneCellCompositeInDepthOrder) {
  const GridGeometry g = cube_grid(2);
  auto ramp = [](const glm::dvec3& p) { return 100.0 * p.x; };
  IsoScene s(sampled_volume(g, ramp), {{50.0f, {1, 0, 0}, 0.5f},    // surface 1, at x = 0.5
                                       {30.0f, {0, 1, 0}, 0.5f}});  // surface 2, at x = 0.3
  RenderVolume dose = sampled_volume(g, ramp);
  s.scene.dose = &dose;
  s.scene.dose_surfaces = {{70.0f, {0, 0, 1}, 0.5f}};  // surface 3, at x = 0.7
  s.scene.opacity_cutoff = 1.0f;
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  const PixelResult px = caster.cast({{-1.0, 0.5, 0.5}, {1.0, 0.0, 0.0}});
  // Front to back: green (x=0.3), red (0.5), blue (0.7), each with opacity 0.5.
  EXPECT_NEAR(px.color.g, 0.5f, 1e-5);
  EXPECT_NEAR(px.color.r, 0.25f, 1e-5);
  EXPECT_NEAR(px.color.b, 0.125f, 1e-5);
  EXPECT_NEAR(px.alpha, 0.875f, 1e-5);
  // Composited in detection order, red would weigh 0.5 and green 0.25.
  EXPECT_GT(px.color.g - px.color.r, 0.2f);
  // The depth is where opacity first reaches one half: at the first surface, x = 0.3.
  EXPECT_NEAR(px.depth, 1.3f, 1e-5);
  // Seen from the other side the order reverses: blue first.
  const PixelResult back = caster.cast({{2.0, 0.5, 0.5}, {-1.0, 0.0, 0.0}});
  EXPECT_NEAR(back.color.b, 0.5f, 1e-5);
  EXPECT_NEAR(back.color.r, 0.25f, 1e-5);
  EXPECT_NEAR(back.color.g, 0.125f, 1e-5);
}

// A [[polygon]] between two anatomy surfaces composites in depth order with them wherever it
// lies: between, behind both, in front of the grid, and from the other side. A 3 x 2 x 2 grid
// rising 50 a voxel along x: red at x = 0.5, green at 1.5, each at opacity 0.5, blue plane.
TEST(RayCasterCompositing, APolygonBetweenTwoSurfacesCompositesInDepthOrder) {
  GridGeometry g = cube_grid(2);
  g.dims.x = 3;
  IsoScene s(sampled_volume(g, [](const glm::dvec3& p) { return 50.0 * p.x; }),
             {{25.0f, {1, 0, 0}, 0.5f}, {75.0f, {0, 1, 0}, 0.5f}});
  s.scene.opacity_cutoff = 1.0f;
  const Camera cam = any_camera();
  struct Case {
    double x;           // where the plane lies
    glm::vec3 forward;  // the colour seen along +x
    glm::vec3 back;     // and along -x
  };
  const Case cases[] = {{1.0, {0.5f, 0.125f, 0.25f}, {0.125f, 0.5f, 0.25f}},
                        {1.8, {0.5f, 0.25f, 0.125f}, {0.125f, 0.25f, 0.5f}},
                        {-0.5, {0.25f, 0.125f, 0.5f}, {0.25f, 0.5f, 0.125f}}};
  for (const Case& c : cases) {
    Polygon p;
    p.vertices = {{c.x, -5, -5}, {c.x, 5, -5}, {c.x, 5, 5}, {c.x, -5, 5}};
    p.color = {0, 0, 1};
    p.opacity = 0.5f;
    p.finalize("test");
    s.scene.polygons = {p};
    RayCaster caster;
    caster.begin_frame(s.scene, cam);
    const PixelResult f = caster.cast({{-1.0, 0.5, 0.5}, {1.0, 0.0, 0.0}});
    const PixelResult b = caster.cast({{3.0, 0.5, 0.5}, {-1.0, 0.0, 0.0}});
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(f.color[k], c.forward[k], 1e-5) << "plane at x = " << c.x << ", channel " << k;
      EXPECT_NEAR(b.color[k], c.back[k], 1e-5) << "plane at x = " << c.x << ", channel " << k;
    }
    EXPECT_NEAR(f.alpha, 0.875f, 1e-5);
  }
}

// Cut-away (the seed's cut plane that removes what lies on the viewer's side): an opaque
// sphere cut through its centre shows the plane, with the sphere's inside on it, where it
// showed its near pole; the far half stays; off, the near pole is back.
TEST(RayCasterCutAway, TheViewersSideOfTheCutPlaneIsRemoved) {
  const glm::dvec3 c(20, 20, 20);
  IsoScene s(
      sampled_volume(cube_grid(41), [&](const glm::dvec3& p) { return 10.0 - glm::length(p - c); }),
      {{0.0f, {1, 1, 1}, 1.0f}});
  Polygon plane;
  plane.vertices = {{0, 0, 20}, {40, 0, 20}, {40, 40, 20}, {0, 40, 20}};
  plane.is_cut_plane = true;
  plane.opacity = 1.0f;
  plane.finalize("test");
  s.scene.polygons = {plane};
  s.scene.cut_plane.polygon_index = 0;
  s.scene.cut_plane.window = 2.0f;  // inside the sphere (values > 1) the plane is white
  s.scene.cut_plane.level = 1.0f;
  const Camera cam = perspective_camera({20, 20, 80}, c, {0, 1, 0}, 30, 64, 64);
  const Ray centre{{20, 20, 80}, {0, 0, -1}};
  const Ray off_axis{{26, 20, 80}, {0, 0, -1}};  // meets the sphere at z = 20 + 8
  const Ray outside{{33, 33, 80}, {0, 0, -1}};   // misses the sphere; air on the plane
  for (bool cut : {false, true}) {
    s.scene.cut_plane.cut_away_viewer_side = cut;
    RayCaster caster;
    caster.begin_frame(s.scene, cam);
    const PixelResult a = caster.cast(centre), b = caster.cast(off_axis), o = caster.cast(outside);
    EXPECT_NEAR(a.depth, cut ? 60.0 : 50.0, 0.05) << (cut ? "cut away" : "whole");
    EXPECT_NEAR(b.depth, cut ? 60.0 : 52.0, 0.05) << (cut ? "cut away" : "whole");
    EXPECT_NEAR(a.alpha, 1.0f, 1e-6);
    EXPECT_FALSE(std::isfinite(o.depth)) << "air on the plane hides nothing";
    if (cut) {
      EXPECT_NEAR(a.color.r, 1.0f, 1e-6);  // the sphere's inside, white in the window
    }
  }
  // Seen from the far side, the other half is the viewer's and is cut away instead.
  s.scene.cut_plane.cut_away_viewer_side = true;
  const Camera below = perspective_camera({20, 20, -40}, c, {0, 1, 0}, 30, 64, 64);
  RayCaster caster;
  caster.begin_frame(s.scene, below);
  EXPECT_NEAR(caster.cast({{20, 20, -40}, {0, 0, 1}}).depth, 60.0, 0.05);
}

// The ultrasound grid is walked alongside the anatomy and dose grids: a sphere on its own
// oblique grid (as a probe sweep lies) is hit within 0.05 voxels, and a dose surface in
// front of it composites first.
TEST(RayCasterCompositing, UltrasoundOnItsOwnGridBesideTheDose) {
  const double a = 0.4;
  const glm::dmat3 rot(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  const SphereCase us = sphere_case(0.5, rot);
  const RenderVolume us_volume =
      sampled_volume(us.grid, [&](const glm::dvec3& p) { return glm::length(p - us.centre); });
  // Dose: a plane x = xd in front of the sphere along +x, on a coarse axis-aligned grid.
  const double xd = us.centre.x - us.radius - 2.0;
  const GridGeometry dg = cube_grid(20, 3.0, us.centre - glm::dvec3(30.0));
  const RenderVolume dose = sampled_volume(dg, [&](const glm::dvec3& p) { return p.x - xd; });
  RenderScene scene;
  scene.ultrasound = &us_volume;
  scene.ultrasound_surfaces = {{float(us.radius), {1, 0, 0}, 1.0f}};
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(scene, cam);
  double worst = 0;
  for (int k = 0; k < 200; ++k) {
    const double y = us.centre.y + (k / 200.0 - 0.5) * 1.8 * us.radius;
    const Ray r{{us.centre.x - 3 * us.radius, y, us.centre.z}, {1, 0, 0}};
    const PixelResult px = caster.cast(r);
    ASSERT_TRUE(std::isfinite(px.depth)) << k;
    const glm::dvec3 hit = r.origin + r.direction * double(px.depth);
    worst = std::max(worst, std::abs(glm::length(hit - us.centre) - us.radius) / 0.5);
    EXPECT_EQ(px.color.b, 0.0f);
  }
  EXPECT_LT(worst, 0.05);
  const Ray centre_ray{{us.centre.x - 3 * us.radius, us.centre.y, us.centre.z}, {1, 0, 0}};
  const PixelResult alone = caster.cast(centre_ray);
  EXPECT_GT(alone.color.r, 0.1f);
  scene.dose = &dose;
  scene.dose_surfaces = {{0.0f, {0, 0, 1}, 0.5f}};
  scene.opacity_cutoff = 1.0f;
  caster.begin_frame(scene, cam);
  const PixelResult px = caster.cast(centre_ray);
  // The dose plane first (half its lit blue), then the sphere through what it lets pass.
  EXPECT_GT(px.color.b, 0.05f);
  EXPECT_NEAR(px.color.r, 0.5f * alone.color.r, 1e-5);
  EXPECT_NEAR(px.alpha, 1.0f, 1e-5);
  EXPECT_NEAR(px.depth, float(2.0 * us.radius - 2.0), 1e-3);  // the dose plane: alpha 1/2
}

TEST(RayCasterCompositing, OneSurfaceCrossedThreeTimesInOneCell) {
  // Corner values chosen so the interpolant along the diagonal ray oscillates.
  GridGeometry g = cube_grid(2);
  std::vector<float> v = {10, -30, -30, 30, -30, 30, 30, -10};
  IsoScene s(RenderVolume(g, v), {{0.0f, {1, 1, 1}, 0.3f}});
  s.scene.opacity_cutoff = 1.0f;
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  const glm::dvec3 dir = glm::normalize(glm::dvec3(1, 1, 1));
  const PixelResult px = caster.cast({glm::dvec3(-0.5), dir});
  // Along the diagonal f(s) = 10 - 90 s' + ... has three roots in the cell.
  const float c[8] = {10, -30, -30, 30, -30, 30, 30, -10};
  const RayCubic f = trilinear_along_ray(c, glm::dvec3(0.0), glm::dvec3(1.0));
  double r[kMaxCubicCrossings];
  int8_t side = 0;
  ASSERT_EQ(ray_cubic_crossings(f, 0.0, 1.0, &side, r), 3);
  const float expect_alpha = 1.0f - 0.7f * 0.7f * 0.7f;
  EXPECT_NEAR(px.alpha, expect_alpha, 1e-5);
  EXPECT_EQ(px.knot_count, 3);
}

TEST(RayCasterCamera, InsideTheVolume) {
  SphereCase sc = sphere_case(1.0);
  IsoScene s = sphere_scene(sc);
  // A wide-angle camera at the sphere's centre: every ray meets the surface at distance R.
  const Camera cam = perspective_camera(sc.centre, sc.centre + glm::dvec3(0.3, 0.2, 1.0), {0, 1, 0},
                                        100.0, 48, 40);
  RayCaster caster;
  caster.begin_frame(s.scene, cam);
  for (int y = 0; y < cam.height; ++y)
    for (int x = 0; x < cam.width; ++x) {
      const PixelResult px = caster.cast(cam.ray(x + 0.5, y + 0.5));
      ASSERT_TRUE(std::isfinite(px.depth));
      EXPECT_NEAR(px.depth, sc.radius, 0.05);
    }
}

TEST(RayCasterMip, EqualsBruteForceMaximumAlongTheRay) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> val(0, 1000);
  GridGeometry g = cube_grid(12, 1.5, {-8.25, -8.25, -8.25});
  std::vector<float> v(size_t(g.voxel_count()));
  for (float& x : v) x = val(rng);
  IsoScene s(RenderVolume(g, v), {});
  s.scene.mode = RenderMode::mip;
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 40; ++i) {
    const glm::dvec3 dir = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    const glm::dvec3 through(n(rng) * 3, n(rng) * 3, n(rng) * 3);
    const Ray r{through - dir * 40.0, dir};
    const PixelResult px = caster.cast(r);
    double brute = -INFINITY;
    const int N = 100000;
    for (int k = 0; k <= N; ++k) {
      float sample;
      if (s.volume->sample(r.origin + r.direction * (80.0 * k / N), &sample))
        brute = std::max(brute, double(sample));
    }
    if (brute == -INFINITY) {
      EXPECT_EQ(px.mip_value, -INFINITY);
      continue;
    }
    // The exact maximum can only exceed a sampled one, by at most slope * step.
    EXPECT_GE(px.mip_value, brute - 1e-3);
    EXPECT_LE(px.mip_value, brute + 2.0);
  }
}

double slab_chord(const Ray& r, double lo, double hi) {
  double t0 = 0.0, t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    double ta = (lo - r.origin[a]) / r.direction[a], tb = (hi - r.origin[a]) / r.direction[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  return std::max(0.0, t1 - t0);
}

TEST(RayCasterDvr, HomogeneousSlabMatchesBeerLambert) {
  const GridGeometry g = cube_grid(11);
  IsoScene s(sampled_volume(g, [](const glm::dvec3&) { return 500.0; }), {});
  s.scene.mode = RenderMode::dvr;
  const float sigma = 0.05f;
  s.scene.transfer_function =
      TransferFunction({{0.f, {1, 1, 1}, sigma}, {1000.f, {1, 1, 1}, sigma}}, "test");
  s.scene.opacity_cutoff = 1.0f;
  std::mt19937 rng(13);
  std::normal_distribution<double> n(0, 1);
  for (float step : {0.25f, 0.7f, 3.0f}) {
    s.scene.dvr_step_mm = step;
    RayCaster caster;
    const Camera cam = any_camera();
    caster.begin_frame(s.scene, cam);
    for (int i = 0; i < 200; ++i) {
      const glm::dvec3 dir = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
      const Ray r{glm::dvec3(5.0) + glm::dvec3(n(rng), n(rng), n(rng)) - dir * 30.0, dir};
      const double L = slab_chord(r, 0.0, 10.0);
      const PixelResult px = caster.cast(r);
      const double expect = 1.0 - std::exp(-sigma * L);
      EXPECT_NEAR(px.alpha, expect, 2e-5) << "step " << step << " chord " << L;
      EXPECT_NEAR(px.color.r, expect, 2e-5);
    }
  }
}

// A DVR step far below the voxel size costs hours and adds nothing: refused with the bound.
TEST(RayCasterDvr, AStepFarBelowTheVoxelSizeIsRefused) {
  const GridGeometry g = cube_grid(11, 2.0);
  IsoScene s(sampled_volume(g, [](const glm::dvec3&) { return 500.0; }), {});
  s.scene.mode = RenderMode::dvr;
  s.scene.transfer_function =
      TransferFunction({{0.f, {1, 1, 1}, 0.1f}, {1000.f, {1, 1, 1}, 0.1f}}, "test");
  RayCaster caster;
  const Camera cam = any_camera();
  s.scene.dvr_step_mm = 1e-7f;
  try {
    caster.begin_frame(s.scene, cam);
    FAIL() << "a 1e-7 mm step was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("0.02 mm"), std::string::npos) << e.what();
  }
  s.scene.dvr_step_mm = 0.02f;  // 1/100 of the 2 mm voxels: the finest step allowed
  EXPECT_NO_THROW(caster.begin_frame(s.scene, cam));
  s.scene.dvr_step_mm = 0.0199f;
  EXPECT_THROW(caster.begin_frame(s.scene, cam), InputError);
}

// A ramp through a linear extinction is exact at any step, on rays whose step boundaries fall
// on cell faces where rounding once put the ray a hair short of a boundary it had reached (the
// rest of that cell then took the previous step's sample).
TEST(RayCasterDvr, LinearRampThroughLinearExtinctionIsExactWhereStepsMeetCellFaces) {
  const GridGeometry g = cube_grid(21, 0.5);
  IsoScene s(sampled_volume(g, [](const glm::dvec3& p) { return 100.0 * p.x; }), {});
  s.scene.mode = RenderMode::dvr;
  s.scene.transfer_function =
      TransferFunction({{0.f, {1, 1, 1}, 0.0f}, {1000.f, {1, 1, 1}, 0.2f}}, "ramp");
  s.scene.opacity_cutoff = 1.0f;
  const double optical = 0.0002 * 0.5 * 1000.0 * 10.0;  // integral of 0.0002 * 100 x over [0, 10]
  for (float step : {0.1f, 0.25f, 0.5f}) {
    s.scene.dvr_step_mm = step;
    RayCaster caster;
    caster.begin_frame(s.scene, any_camera());
    for (int j = 0; j < 30; ++j) {
      const double x0 = -5.0 - 0.37 * j, y = 0.1 + 0.33 * j;  // entry distances off round numbers
      const PixelResult px = caster.cast({{x0, y, 3.3}, {1.0, 0.0, 0.0}});
      EXPECT_NEAR(px.alpha, 1.0 - std::exp(-optical), 2e-4) << "step " << step << " x0 " << x0;
    }
  }
}

TEST(RayCasterDvr, EarlyRayTerminationStopsAtTheThreshold) {
  const GridGeometry g = cube_grid(11);
  IsoScene s(sampled_volume(g, [](const glm::dvec3&) { return 500.0; }), {});
  s.scene.mode = RenderMode::dvr;
  s.scene.transfer_function =
      TransferFunction({{0.f, {1, 1, 1}, 0.5f}, {1000.f, {1, 1, 1}, 0.5f}}, "t");
  s.scene.dvr_step_mm = 0.5f;
  s.scene.opacity_cutoff = 0.9f;
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  const PixelResult px = caster.cast({{-1.0, 5.0, 5.0}, {1.0, 0.0, 0.0}});
  const float step_alpha = 1.0f - std::exp(-0.5f * 0.5f);
  EXPECT_GE(px.alpha, 0.9f);
  EXPECT_LT(px.alpha, 0.9f + step_alpha);
}

// The ultrasound's own transfer function, on its own oblique grid, in isosurface mode: an
// echo rising linearly along the grid's first axis through an extinction rising linearly with
// the echo integrates exactly (the midpoint rule is exact for a linear integrand), at any step.
TEST(RayCasterUltrasoundDvr, LinearEchoThroughLinearExtinctionIsExact) {
  const double a = 0.4;
  const glm::dmat3 rot(std::cos(a), std::sin(a), 0, -std::sin(a), std::cos(a), 0, 0, 0, 1);
  GridGeometry g = cube_grid(21, 0.5);
  g.direction = rot;
  const glm::dvec3 ex = rot[0];
  const RenderVolume echo =
      sampled_volume(g, [&](const glm::dvec3& p) { return 10.0 * glm::dot(p - g.origin, ex); });
  RenderScene scene;
  scene.ultrasound = &echo;
  scene.opacity_cutoff = 1.0f;
  // Extinction 0.002 per grey level per mm, red.
  scene.ultrasound_transfer =
      TransferFunction({{0.f, {1, 0, 0}, 0.0f}, {255.f, {1, 0, 0}, 0.51f}}, "us");
  for (float step : {0.2f, 0.5f, 1.7f}) {
    scene.ultrasound_step_mm = step;
    RayCaster caster;
    caster.begin_frame(scene, any_camera());
    for (int k = 0; k < 5; ++k) {
      // Rays along the grid's first axis at several heights: v runs 0..100 over 10 mm.
      const glm::dvec3 o = g.origin + rot[1] * (1.0 + 2.0 * k) + rot[2] * 3.3 - ex * 5.0;
      const PixelResult px = caster.cast({o, ex});
      const double optical = 0.002 * 0.5 * (0.0 + 100.0) * 10.0;  // integral of k(v(x)) dx
      EXPECT_NEAR(px.alpha, 1.0 - std::exp(-optical), 2e-4) << step << " ray " << k;
      EXPECT_NEAR(px.color.r, px.alpha, 1e-6);
      EXPECT_EQ(px.color.g, 0.0f);
    }
  }
}

// Anatomy DVR and ultrasound DVR overlapping: extinctions add and colours mix by extinction,
// as one medium holding both would; and bricks the transfer function makes transparent are
// skipped without changing the picture.
TEST(RayCasterUltrasoundDvr, OverlapsTheAnatomyAsOneMediumAndSkipsTransparentBricks) {
  const GridGeometry g = cube_grid(11);
  IsoScene s(sampled_volume(g, [](const glm::dvec3&) { return 500.0; }), {});
  s.scene.mode = RenderMode::dvr;
  s.scene.transfer_function =
      TransferFunction({{0.f, {0, 0, 1}, 0.05f}, {1000.f, {0, 0, 1}, 0.05f}}, "ct");
  s.scene.dvr_step_mm = 0.7f;
  // The echo: 200 in x < 5, 0 beyond, so half the box is transparent to its function.
  const RenderVolume echo =
      sampled_volume(g, [](const glm::dvec3& p) { return p.x < 5.0 ? 200.0 : 0.0; });
  s.scene.ultrasound = &echo;
  s.scene.ultrasound_transfer = TransferFunction(
      {{0.f, {1, 0, 0}, 0.0f}, {100.f, {1, 0, 0}, 0.0f}, {200.f, {1, 0, 0}, 0.15f}}, "us");
  s.scene.ultrasound_step_mm = 0.3f;
  s.scene.opacity_cutoff = 1.0f;
  RayCaster caster;
  caster.begin_frame(s.scene, any_camera());
  // Along +x at y = z = 5: 4 mm of both media (x in [0, 4], where the echo is 200 at every
  // corner), the cell x in [4, 5] where the echo falls from 200 to 0, then 5 mm of anatomy.
  const PixelResult px = caster.cast({{-1.0, 5.0, 5.0}, {1.0, 0.0, 0.0}});
  const double both = 1.0 - std::exp(-(0.05 + 0.15) * 4.0);
  EXPECT_GT(px.alpha, both);
  EXPECT_LT(px.alpha, 1.0 - std::exp(-(0.05 * 10.0 + 0.15 * 5.0)));
  // Over the first 4 mm alone (a ray ending there is cut by the box): three quarters red.
  const RenderVolume short_echo =
      sampled_volume(cube_grid(5), [](const glm::dvec3&) { return 200.0; });
  IsoScene t(sampled_volume(cube_grid(5), [](const glm::dvec3&) { return 500.0; }), {});
  t.scene.mode = RenderMode::dvr;
  t.scene.transfer_function = s.scene.transfer_function;
  t.scene.ultrasound = &short_echo;
  t.scene.ultrasound_transfer = s.scene.ultrasound_transfer;
  t.scene.opacity_cutoff = 1.0f;
  RayCaster c2;
  c2.begin_frame(t.scene, any_camera());
  const PixelResult q = c2.cast({{-1.0, 2.0, 2.0}, {1.0, 0.0, 0.0}});
  EXPECT_NEAR(q.alpha, both, 1e-4);
  EXPECT_NEAR(q.color.r, 0.75 * both, 1e-4);
  EXPECT_NEAR(q.color.b, 0.25 * both, 1e-4);
  // Skipping the echo's transparent bricks changes nothing.
  s.scene.empty_space_skipping = false;
  RayCaster plain;
  plain.begin_frame(s.scene, any_camera());
  const PixelResult unskipped = plain.cast({{-1.0, 5.0, 5.0}, {1.0, 0.0, 0.0}});
  EXPECT_NEAR(unskipped.alpha, px.alpha, 1e-6);
  EXPECT_NEAR(unskipped.color.r, px.color.r, 1e-6);
}

// --- Hard cases: results stay finite and correct where naive code divides by zero. ---

TEST(RayCasterHardCases, ZeroGradientsNeverProduceNaN) {
  const GridGeometry g = cube_grid(8);
  // A constant volume (every gradient zero) and a parabola whose minimum touches the iso.
  IsoScene flat(sampled_volume(g, [](const glm::dvec3&) { return 500.0; }),
                {{500.0f, {1, 1, 1}, 1.0f}, {400.0f, {1, 1, 1}, 1.0f}});
  for (int k = 0; k < 8; ++k)
    for (int j = 0; j < 8; ++j)
      for (int i = 0; i < 8; ++i) ASSERT_EQ(flat.normals->at(i, j, k), kNoNormal);
  // The dome -(x-3)^2 touches the isovalue 0 from below at x = 3, where its gradient is zero.
  IsoScene bowl(sampled_volume(g, [](const glm::dvec3& p) { return -(p.x - 3) * (p.x - 3); }),
                {{0.0f, {1, 1, 1}, 1.0f}});
  const Camera cam = perspective_camera({3.5, 3.5, -20}, {3.5, 3.5, 3.5}, {0, 1, 0}, 30, 32, 32);
  for (IsoScene* s : {&flat, &bowl}) {
    RayCaster caster;
    caster.begin_frame(s->scene, cam);
    for (int y = 0; y < 32; ++y)
      for (int x = 0; x < 32; ++x) {
        const PixelResult px = caster.cast(cam.ray(x + 0.5, y + 0.5));
        ASSERT_TRUE(std::isfinite(px.color.r) && std::isfinite(px.color.g) &&
                    std::isfinite(px.alpha));
      }
  }
  // Along x through the parabola's vertex the ray touches the surface exactly at x = 3.
  RayCaster caster;
  caster.begin_frame(bowl.scene, cam);
  const PixelResult px = caster.cast({{-1.0, 2.0, 2.0}, {1.0, 0.0, 0.0}});
  EXPECT_NEAR(px.depth, 4.0f, 1e-6);
  EXPECT_TRUE(std::isfinite(px.color.r));
}

TEST(RayCasterHardCases, RaysInCellFacesAndEdges) {
  SphereCase sc = sphere_case(1.0);
  IsoScene s = sphere_scene(sc);
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  // Rays along each axis lying exactly in voxel planes (integer coordinates), including the
  // volume's own outer faces, where the ray is inside only by a hair.
  for (int axis = 0; axis < 3; ++axis) {
    for (double off : {-4.0, 0.0, 3.0}) {
      glm::dvec3 o = glm::round(sc.centre) + glm::dvec3(off, -off, off);
      o[axis] = -50.0;
      glm::dvec3 d(0.0);
      d[axis] = 1.0;
      const PixelResult px = caster.cast({o, d});
      ASSERT_TRUE(std::isfinite(px.depth)) << axis << " " << off;
      const glm::dvec3 hit = o + d * double(px.depth);
      EXPECT_LT(std::abs(glm::length(hit - sc.centre) - sc.radius), 0.05);
    }
    glm::dvec3 face = sc.grid.patient_from_index(glm::dvec3(0.0));  // on the outer corner edge
    glm::dvec3 d(0.0);
    d[axis] = 1.0;
    face[axis] -= 10.0;
    const PixelResult px = caster.cast({face, d});
    EXPECT_TRUE(std::isfinite(px.alpha));
  }
}

TEST(RayCasterHardCases, RaysStartingOnASurfaceOrAVoxelBoundary) {
  const GridGeometry g = cube_grid(10);
  IsoScene s(sampled_volume(g, [](const glm::dvec3& p) { return p.x; }), {{5.0f, {1, 1, 1}, 1.0f}});
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  // The origin lies on the isosurface x = 5, which is also a voxel boundary.
  for (double dx : {1.0, -1.0}) {
    const PixelResult px = caster.cast({{5.0, 4.0, 4.0}, {dx, 0.0, 0.0}});
    EXPECT_NEAR(px.depth, 0.0f, 1e-6) << dx;
  }
  // Oblique rays from a voxel corner agree with the same rays started earlier.
  std::mt19937 rng(17);
  std::normal_distribution<double> n(0, 1);
  for (int i = 0; i < 200; ++i) {
    glm::dvec3 d = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    if (std::abs(d.x) < 0.05) continue;
    const glm::dvec3 o(3.0, 4.0, 6.0);
    const PixelResult a = caster.cast({o, d});
    const PixelResult b = caster.cast({o - d * 0.001, d});
    if (!std::isfinite(a.depth)) {
      // b starts 1 um further back in the same volume, so it may only add a hit there.
      EXPECT_TRUE(!std::isfinite(b.depth) || b.depth < 0.0015f);
      continue;
    }
    EXPECT_NEAR(a.depth + 0.001f, b.depth, 1e-4);
    const double x = o.x + d.x * a.depth;
    EXPECT_NEAR(x, 5.0, 1e-4);
  }
}

TEST(RayCasterHardCases, NonFiniteVoxelsAreRejectedWithTheirIndex) {
  ScalarVolume v;
  v.geometry = cube_grid(4);
  std::vector<float> data(64, 1.0f);
  data[1 + 4 * 2 + 16 * 3] = NAN;
  v.voxels = data;
  try {
    v.validate("dose.raw");
    FAIL() << "NaN voxel accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("(1, 2, 3)"), std::string::npos) << e.what();
    EXPECT_EQ(e.where(), "dose.raw");
  }
  data[1 + 4 * 2 + 16 * 3] = 1.0f;
  data[63] = INFINITY;
  v.voxels = data;
  EXPECT_THROW(v.validate("dose.raw"), InputError);
  data[63] = 1.0f;
  v.voxels = data;
  EXPECT_NO_THROW(v.validate("dose.raw"));
}

TEST(RayCasterHardCases, NonFiniteRaysGiveEmptyPixels) {
  SphereCase sc = sphere_case(1.0);
  IsoScene s = sphere_scene(sc);
  RayCaster caster;
  const Camera cam = any_camera();
  caster.begin_frame(s.scene, cam);
  const PixelResult px = caster.cast({{NAN, 0, 0}, {1, 0, 0}});
  EXPECT_EQ(px.alpha, 0.0f);
  EXPECT_TRUE(std::isfinite(px.color.r));
}

// --- Plateaus at the isovalue: masks and label volumes rendered at their label value. ---

// A 0/1 box mask: voxels with every index in [lo, hi] are 1. Under side = (f >= iso) at
// iso 1 the inside is the union of cells whose corners are all 1, the index box [lo, hi]^3.
struct MaskBox {
  GridGeometry grid = cube_grid(24);
  int lo = 6, hi = 17;
  RenderVolume volume() const {
    return sampled_volume(grid, [&](const glm::dvec3& p) {
      for (int a = 0; a < 3; ++a)
        if (p[a] < lo - 1e-9 || p[a] > hi + 1e-9) return 0.0;
      return 1.0;
    });
  }
  // Where a ray first meets the box [lo, hi]^3 (the slab method), or INFINITY.
  double entry(const Ray& r) const {
    double t0 = 0.0, t1 = INFINITY;
    for (int a = 0; a < 3; ++a) {
      if (r.direction[a] == 0.0) {
        if (r.origin[a] < lo || r.origin[a] > hi) return INFINITY;
        continue;
      }
      double ta = (lo - r.origin[a]) / r.direction[a], tb = (hi - r.origin[a]) / r.direction[a];
      if (ta > tb) std::swap(ta, tb);
      t0 = std::max(t0, ta);
      t1 = std::min(t1, tb);
    }
    return t0 <= t1 ? t0 : INFINITY;
  }
};

Camera oblique_camera(double degrees) {
  const double a = degrees * M_PI / 180.0;
  const glm::dvec3 centre(11.5, 11.5, 11.5);
  const glm::dvec3 eye = centre + 60.0 * glm::dvec3(std::cos(a) * 0.8, 0.45, std::sin(a) * 0.8);
  return perspective_camera(eye, centre, {0, 1, 0}, 35, 64, 64);
}

TEST(RayCasterPlateaus, AMaskAtItsLabelValueIsDrawnWhereThePlateauBegins) {
  const MaskBox box;
  IsoScene at_one(box.volume(), {{1.0f, {1, 1, 1}, 1.0f}});
  IsoScene below(box.volume(), {{std::nextafter(1.0f, 0.0f), {1, 1, 1}, 1.0f}});
  const Camera cam = oblique_camera(31.0);
  RayCaster a, b;
  a.begin_frame(at_one.scene, cam);
  b.begin_frame(below.scene, cam);
  int hits = 0, disagree = 0;
  double worst = 0.0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const Ray r = cam.ray(x + 0.5, y + 0.5);
      const double truth = box.entry(r);
      const PixelResult pa = a.cast(r), pb = b.cast(r);
      ASSERT_EQ(std::isfinite(pa.depth), std::isfinite(truth)) << x << " " << y;
      if (std::isfinite(pa.depth) != std::isfinite(pb.depth)) ++disagree;
      if (!std::isfinite(truth)) continue;
      ++hits;
      worst = std::max(worst, std::abs(double(pa.depth) - truth));
      if (std::isfinite(pb.depth)) {
        EXPECT_NEAR(pa.depth, pb.depth, 1e-3) << x << " " << y;
      }
    }
  EXPECT_GT(hits, 500);
  EXPECT_LT(worst, 1e-3);  // in voxels (1 mm spacing)
  EXPECT_EQ(disagree, 0);
}

TEST(RayCasterPlateaus, ATinyTurnChangesNoPixel) {
  const MaskBox box;
  IsoScene s(box.volume(), {{1.0f, {1, 1, 1}, 1.0f}});
  const Camera c0 = oblique_camera(31.0), c1 = oblique_camera(31.0 + 1e-9);
  RayCaster a, b;
  a.begin_frame(s.scene, c0);
  b.begin_frame(s.scene, c1);
  int changed = 0;
  for (int y = 0; y < 64; ++y)
    for (int x = 0; x < 64; ++x) {
      const PixelResult pa = a.cast(c0.ray(x + 0.5, y + 0.5));
      const PixelResult pb = b.cast(c1.ray(x + 0.5, y + 0.5));
      const bool same = pa.surfaces == pb.surfaces &&
                        (pa.depth == pb.depth || std::abs(pa.depth - pb.depth) < 1e-4);
      changed += same ? 0 : 1;
    }
  EXPECT_EQ(changed, 0);
}

TEST(RayCasterPlateaus, AnIsovalueAtTheDataMinimumHasNoSurface) {
  // Data >= 0 everywhere, iso 0: every point is inside, so no crossing exists, and the volume's
  // boundary is not a surface.
  const MaskBox box;
  IsoScene s(box.volume(), {{0.0f, {1, 1, 1}, 1.0f}});
  for (double deg : {0.0, 31.0, 77.7}) {
    const Camera cam = oblique_camera(deg);
    RayCaster caster;
    caster.begin_frame(s.scene, cam);
    int drawn = 0;
    for (int y = 0; y < 64; ++y)
      for (int x = 0; x < 64; ++x) drawn += caster.cast(cam.ray(x + 0.5, y + 0.5)).alpha > 0.0f;
    EXPECT_EQ(drawn, 0) << deg;
  }
}

}  // namespace
}  // namespace vista
