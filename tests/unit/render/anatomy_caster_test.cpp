// The walks made for anatomy-only scenes against the general walk, their oracle: the same
// surfaces met, depths within 1e-3 mm, colours within 1/255, MIP maxima equal, on analytic
// volumes with every hard case (axis rays, an eye inside the grid and inside a surface,
// plateaus at the isovalue, grids that are not whole blocks) and on the peers' CThead views.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>
#include <thread>

#include "firmware-host/session/scene_loader.h"
#include "io/data_directory.h"
#include "io/scene_file.h"
#include "render/cell_masks.h"
#include "render/ray_caster.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

struct Differences {
  int rays = 0, hits = 0;
  int surfaces = 0, depth = 0, colour = 0, mip = 0;
  double worst_depth = 0.0, worst_colour = 0.0;
};

// Casts every pixel of `camera` with the specialised walk `want` and with the general one.
Differences compare_walks(const RenderScene& scene, const Camera& camera, RayCaster::Variant want,
                          bool entry_map = true) {
  RayCaster fast, general;
  general.set_specialised(false);
  fast.set_entry_map(entry_map);
  fast.begin_frame(scene, camera);
  general.begin_frame(scene, camera);
  EXPECT_EQ(fast.variant(), want);
  EXPECT_EQ(general.variant(), RayCaster::Variant::general);
  Differences d;
  for (int y = 0; y < camera.height; ++y)
    for (int x = 0; x < camera.width; ++x) {
      const Ray ray = camera.ray(x + 0.5, y + 0.5);
      const PixelResult a = fast.cast(ray), b = general.cast(ray);
      ++d.rays;
      d.hits += b.alpha > 0.0f;
      if (a.surfaces != b.surfaces) ++d.surfaces;
      if (std::isfinite(a.depth) != std::isfinite(b.depth)) {
        ++d.depth;
      } else if (std::isfinite(a.depth)) {
        const double e = std::abs(double(a.depth) - b.depth);
        d.worst_depth = std::max(d.worst_depth, e);
        if (e > 1e-3) ++d.depth;
      }
      double c = std::abs(double(a.alpha) - b.alpha);
      for (int k = 0; k < 3; ++k) c = std::max(c, std::abs(double(a.color[k]) - b.color[k]));
      d.worst_colour = std::max(d.worst_colour, c);
      if (c > 1.0 / 255.0) ++d.colour;
      if (a.mip_value != b.mip_value &&
          !(std::abs(double(a.mip_value) - b.mip_value) <= 1e-6 * std::abs(double(b.mip_value))))
        ++d.mip;
    }
  return d;
}

void expect_same(const Differences& d, int min_hits) {
  EXPECT_GE(d.hits, min_hits) << "too few rays met anything for the comparison to mean much";
  EXPECT_EQ(d.surfaces, 0) << "of " << d.rays << " rays";
  EXPECT_EQ(d.depth, 0) << "worst " << d.worst_depth << " mm";
  EXPECT_EQ(d.colour, 0) << "worst " << d.worst_colour;
  EXPECT_EQ(d.mip, 0);
}

// Two nested spheres (a translucent skin around an opaque core) on a grid that is not whole
// bricks or blocks, centred off the cell lattice.
test::IsoScene nested_spheres(int n) {
  const glm::dvec3 c(n * 0.47, n * 0.52, n * 0.5);
  test::IsoScene s(test::sampled_volume(test::cube_grid(n),
                                        [&](const glm::dvec3& p) { return glm::length(p - c); }),
                   {{0.4f * float(n), {0.9f, 0.7f, 0.6f}, 0.35f}, {0.2f * float(n), {1, 1, 1}, 1}});
  s.scene.lighting = Lighting{};
  s.scene.lighting.lights = {{glm::normalize(glm::dvec3(0.3, -0.5, -0.8)), 1.0}};
  return s;
}

std::vector<Camera> cameras_around(const glm::dvec3& centre, double distance, int size) {
  std::vector<Camera> cams;
  const glm::dvec3 dirs[] = {{1, 0, 0},    {0, 1, 0},    {0, 0, -1},    {1, 1, 1},
                             {-1, 2, 0.5}, {0.3, -1, 2}, {-1, -1e-9, 0}};
  for (const glm::dvec3& v : dirs) {
    const glm::dvec3 eye = centre + glm::normalize(v) * distance;
    const glm::dvec3 up =
        std::abs(glm::normalize(v).z) > 0.9 ? glm::dvec3(0, 1, 0) : glm::dvec3(0, 0, 1);
    cams.push_back(perspective_camera(eye, centre, up, 40, size, size));
  }
  return cams;
}

TEST(AnatomyCaster, IsosurfacesMatchTheGeneralWalkFromOutside) {
  test::IsoScene s = nested_spheres(45);
  for (const Camera& cam : cameras_around({22, 22, 22}, 90, 48))
    expect_same(compare_walks(s.scene, cam, RayCaster::Variant::anatomy_iso), 500);
}

TEST(AnatomyCaster, IsosurfacesMatchWithTheEyeInsideTheGridAndInsideASurface) {
  test::IsoScene s = nested_spheres(45);
  // Inside the grid between the surfaces, then inside the skin, then inside the core.
  for (double r : {20.0, 12.0, 3.0})
    for (const Camera& cam : cameras_around({21.2, 23.4, 22.5}, r, 40))
      expect_same(compare_walks(s.scene, cam, RayCaster::Variant::anatomy_iso), 100);
}

TEST(AnatomyCaster, PlateausAtTheIsovalueMatch) {
  // A 0/1 box rendered at its label value: every crossing is a side flip at a face.
  const GridGeometry g = test::cube_grid(37);
  test::IsoScene s(test::sampled_volume(g,
                                        [](const glm::dvec3& p) {
                                          return (p.x >= 9 && p.x <= 27 && p.y >= 5 && p.y <= 30 &&
                                                  p.z >= 11 && p.z <= 20)
                                                     ? 1.0
                                                     : 0.0;
                                        }),
                   {{1.0f, {1, 1, 1}, 1.0f}});
  for (const Camera& cam : cameras_around({18, 18, 18}, 70, 48))
    expect_same(compare_walks(s.scene, cam, RayCaster::Variant::anatomy_iso), 200);
}

test::IsoScene noise_with_blobs() {
  GridGeometry g = test::cube_grid(41);
  g.spacing = {1.0, 0.8, 1.7};
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1000.0);
  test::IsoScene s(test::sampled_volume(
                       g,
                       [&](const glm::dvec3& p) {
                         // A few bright blobs over noise, so bricks differ.
                         return u(rng) * 0.3 +
                                2000.0 * std::exp(-glm::length(p - glm::dvec3(30, 10, 20)) / 4.0);
                       }),
                   {});
  s.scene.mode = RenderMode::mip;
  s.scene.mip_level = 600;
  s.scene.mip_window = 1400;
  return s;
}

TEST(AnatomyCaster, MaximumIntensityMatchesOnNoise) {
  const test::IsoScene s = noise_with_blobs();
  for (const Camera& cam : cameras_around({20, 16, 34}, 110, 40))
    expect_same(compare_walks(s.scene, cam, RayCaster::Variant::anatomy_mip), 500);
}

// The MIP walk starts from a floor taken where the last ray its thread cast found its
// maximum. The maximum must not depend on it to the bit, or images would depend on the order
// and the threads their rays are cast on: each ray cast after itself (the best floor), after
// a ray through the far corner, in reverse order and alone on a fresh thread (no floor).
TEST(AnatomyCaster, MaximumIntensityDoesNotDependOnTheRayCastBefore) {
  const test::IsoScene s = noise_with_blobs();
  for (const Camera& cam : cameras_around({20, 16, 34}, 110, 24)) {
    RayCaster caster;
    caster.begin_frame(s.scene, cam);
    ASSERT_EQ(caster.variant(), RayCaster::Variant::anatomy_mip);
    const int n = cam.width * cam.height;
    auto ray = [&](int p) { return cam.ray(p % cam.width + 0.5, p / cam.width + 0.5); };
    std::vector<float> fresh(n), forward(n), reverse(n), twice(n), after_corner(n);
    RayCounters alone, primed;
    std::thread([&] {
      for (int p = 0; p < n; ++p) {
        // A thread per ray: none has a floor.
        std::thread([&] { fresh[p] = caster.cast(ray(p), alone).mip_value; }).join();
      }
    }).join();
    for (int p = 0; p < n; ++p) forward[p] = caster.cast(ray(p)).mip_value;
    for (int p = n - 1; p >= 0; --p) reverse[p] = caster.cast(ray(p)).mip_value;
    for (int p = 0; p < n; ++p) {
      caster.cast(ray(p));
      twice[p] = caster.cast(ray(p), primed).mip_value;
    }
    for (int p = 0; p < n; ++p) {
      caster.cast(ray(0));
      after_corner[p] = caster.cast(ray(p)).mip_value;
    }
    int differ = 0, met = 0;
    for (int p = 0; p < n; ++p) {
      met += fresh[p] > -INFINITY && fresh[p] != 0.0f;
      differ += forward[p] != fresh[p] || reverse[p] != fresh[p] || twice[p] != fresh[p] ||
                after_corner[p] != fresh[p];
    }
    EXPECT_GT(met, n / 4);
    EXPECT_EQ(differ, 0) << "of " << n << " rays";
    // The floor is used: with the ray's own maximum as floor fewer cubics are solved.
    EXPECT_LT(primed.cubics_solved, alone.cubics_solved);
  }
}

// A medium with a transparent gap, so stretches are skipped and pieces split at steps and
// cells; shaded and unshaded, a step shorter and one longer than the cells: walk `want` against
// the general walk, from outside and from inside the grid.
void expect_volume_rendering_matches(test::IsoScene& s, RayCaster::Variant want, int min_hits) {
  s.scene.transfer_function = TransferFunction({{0, {1, 1, 1}, 0.6f},
                                                {7, {1, 0.9f, 0.8f}, 0.5f},
                                                {9, {1, 1, 1}, 0.0f},
                                                {12, {1, 1, 1}, 0.0f},
                                                {14, {0.8f, 0.3f, 0.2f}, 0.08f},
                                                {20, {0.2f, 0.3f, 0.8f}, 0.0f}},
                                               "test");
  s.rebuild_masks();
  for (RenderMode mode : {RenderMode::dvr, RenderMode::dvr_shaded})
    for (float step : {0.37f, 1.6f}) {
      s.scene.mode = mode;
      s.scene.dvr_step_mm = step;
      for (const Camera& cam : cameras_around({22, 22, 22}, 80, 40))
        expect_same(compare_walks(s.scene, cam, want), min_hits);
      for (const Camera& cam : cameras_around({21.2, 23.4, 22.5}, 12, 24))
        expect_same(compare_walks(s.scene, cam, want), min_hits * 3 / 5);
    }
}

TEST(AnatomyCaster, VolumeRenderingMatchesTheGeneralWalk) {
  test::IsoScene s = nested_spheres(45);
  expect_volume_rendering_matches(s, RayCaster::Variant::anatomy_dvr, 500);
}

TEST(AnatomyCaster, ScenesWithMoreThanAnatomyTakeTheMergedOrTheGeneralWalk) {
  test::IsoScene s = nested_spheres(20);
  const Camera cam = perspective_camera({60, 10, 10}, {10, 10, 10}, {0, 0, 1}, 30, 8, 8);
  RayCaster caster;
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::anatomy_iso);
  s.scene.polygons.push_back(Polygon{});
  s.scene.polygons.back().vertices = {{0, 0, 5}, {20, 0, 5}, {20, 20, 5}};
  s.scene.polygons.back().finalize("test");
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::merged_iso);
  s.scene.mode = RenderMode::dvr;  // DVR with a polygon
  s.scene.transfer_function =
      TransferFunction({{0, {1, 1, 1}, 0.0f}, {9, {1, 1, 1}, 0.5f}}, "test");
  s.rebuild_masks();
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::merged_dvr);
  // Transfer masks now stale: the general walk.
  s.scene.transfer_function =
      TransferFunction({{0, {1, 1, 1}, 0.0f}, {8, {1, 1, 1}, 0.5f}}, "test");
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::general);
  s.scene.mode = RenderMode::isosurface;
  s.scene.polygons.clear();
  s.scene.anatomy_surfaces[0].value += 1.0f;  // masks now stale: the general walk, exact
  caster.begin_frame(s.scene, cam);
  EXPECT_EQ(caster.variant(), RayCaster::Variant::general);
}

// Polygons before, through and behind a translucent skin over an opaque core: each merged into
// the anatomy's crossings by depth (and into DVR's steps), with the eye outside and inside the
// grid.
TEST(AnatomyCaster, MergedWalkMatchesTheGeneralWalkWithPolygons) {
  test::IsoScene s = nested_spheres(45);
  auto quad = [&](double x, float opacity, const glm::vec3& color) {
    Polygon p;
    for (const glm::dvec2 q :
         {glm::dvec2(-1, -1), glm::dvec2(1, -1), glm::dvec2(1, 1), glm::dvec2(-1, 1)})
      p.vertices.push_back({x + 3.0 * q.y, 22.0 + 15.0 * q.x, 22.0 + 15.0 * q.y});
    p.opacity = opacity;
    p.color = color;
    p.finalize("test quad");
    s.scene.polygons.push_back(p);
  };
  quad(60.0, 0.4f, {0.2f, 0.4f, 1.0f});  // in the empty space before the grid, seen from +x
  quad(25.0, 0.6f, {1.0f, 0.9f, 0.1f});  // through both spheres, tilted
  quad(4.0, 1.0f, {0.3f, 1.0f, 0.3f});   // behind the core from +x, before it from -x
  for (bool entry_map : {true, false}) {
    for (const Camera& cam : cameras_around({22, 22, 22}, 90, 48))
      expect_same(compare_walks(s.scene, cam, RayCaster::Variant::merged_iso, entry_map), 500);
    for (const Camera& cam : cameras_around({21.2, 23.4, 22.5}, 12, 32))
      expect_same(compare_walks(s.scene, cam, RayCaster::Variant::merged_iso, entry_map), 300);
  }
  expect_volume_rendering_matches(s, RayCaster::Variant::merged_dvr, 400);
}

// The demo and CThead scenes (anatomy surfaces, labelled structures, dose surfaces, a cut plane
// with cut-away and isocontours, beams) from their own cameras, an orbit, and from inside.
TEST(AnatomyCaster, MergedWalkMatchesTheGeneralWalkOnTheDemoAndCthead) {
  std::vector<std::string> scenes = {"demo"};
  if (find_data_directory(VISTA_SOURCE_DIR))
    scenes.push_back((std::filesystem::path(VISTA_SOURCE_DIR) / "scenes/cthead.toml").string());
  for (const std::string& name : scenes) {
    SCOPED_TRACE(name);
    LoadedScene scene = load_scene(load_scene_description(name));
    ASSERT_FALSE(scene.render.dose_surfaces.empty());
    ASSERT_FALSE(scene.render.polygons.empty());
    ASSERT_NE(scene.render.labels, nullptr);
    std::vector<Camera> cams = scene_cameras(scene, 96, 80);
    for (const Camera& c : orbit_cameras(scene, 6, 96, 80)) cams.push_back(c);
    const GridGeometry& g = scene.render.anatomy->geometry();
    const glm::dvec3 centre = g.patient_from_index(glm::dvec3(g.dims - 1) * 0.5);
    for (const Camera& c : cameras_around(centre + glm::dvec3(7.3, -4.1, 2.2), 25, 40))
      cams.push_back(c);
    for (size_t v = 0; v < cams.size(); ++v) {
      SCOPED_TRACE("camera " + std::to_string(v));
      resolve_lights(scene, cams[v]);
      for (bool entry_map : {true, false})
        expect_same(compare_walks(scene.render, cams[v], RayCaster::Variant::merged_iso, entry_map),
                    200);
    }
    // The same scenes as shaded DVR (CThead's skin-to-bone transfer function, the demo given
    // one): structures, dose surfaces and the cut plane merged between the samples' steps.
    if (scene.render.transfer_function.points().empty()) continue;
    scene.render.mode = RenderMode::dvr_shaded;
    ASSERT_NE(scene.render.anatomy_transfer_masks, nullptr);
    for (size_t v = 0; v < cams.size(); ++v) {
      SCOPED_TRACE("DVR camera " + std::to_string(v));
      resolve_lights(scene, cams[v]);
      for (bool entry_map : {true, false})
        expect_same(compare_walks(scene.render, cams[v], RayCaster::Variant::merged_dvr, entry_map),
                    200);
    }
  }
}

// The 24 peer views of CThead (scenes/orbit.toml), at a reduced size, for the bone surface,
// MIP and shaded DVR with the peers' transfer function.
TEST(AnatomyCaster, CtheadOrbitViewsMatchTheGeneralWalk) {
  if (!find_data_directory(VISTA_SOURCE_DIR))
    GTEST_SKIP() << "shared data not found (../shared/data or $VISTA_DATA_DIR)";
  LoadedScene scene =
      load_scene(read_scene_file(std::filesystem::path(VISTA_SOURCE_DIR) / "scenes/orbit.toml"));
  const std::vector<Camera> cams = orbit_cameras(scene, 24, 80, 64);
  // The scene opens as an isosurface, so its MIP columns are made here.
  ASSERT_EQ(scene.render.anatomy_mip_columns, nullptr);
  const MipColumns columns = MipColumns::build(*scene.render.anatomy);
  for (size_t v = 0; v < cams.size(); ++v) {
    resolve_lights(scene, cams[v]);
    scene.render.mode = RenderMode::isosurface;
    SCOPED_TRACE("view " + std::to_string(v));
    expect_same(compare_walks(scene.render, cams[v], RayCaster::Variant::anatomy_iso), 800);
    scene.render.mode = RenderMode::mip;
    expect_same(compare_walks(scene.render, cams[v], RayCaster::Variant::anatomy_mip), 1000);
    // Passing bricks over by their columns changes no maximum, to the bit.
    RenderScene with_columns = scene.render;
    with_columns.anatomy_mip_columns = &columns;
    expect_same(compare_walks(with_columns, cams[v], RayCaster::Variant::anatomy_mip), 1000);
    RayCaster plain, fast;
    plain.begin_frame(scene.render, cams[v]);
    fast.begin_frame(with_columns, cams[v]);
    RayCounters by_columns, by_bricks;
    for (int y = 0; y < cams[v].height; y += 3)
      for (int x = 0; x < cams[v].width; ++x) {
        const Ray ray = cams[v].ray(x + 0.5, y + 0.5);
        ASSERT_EQ(fast.cast(ray, by_columns).mip_value, plain.cast(ray, by_bricks).mip_value)
            << x << ", " << y;
      }
    EXPECT_GT(by_columns.bricks_skipped, by_bricks.bricks_skipped);
    // The same rays from 1e12 mm back along themselves: o + d t then rounds to 1e-4 voxel, and
    // the columns crossed must still hold every cell the walk enters.
    if (v == 0)
      for (int y = 0; y < cams[v].height; y += 5)
        for (int x = 0; x < cams[v].width; x += 2) {
          Ray ray = cams[v].ray(x + 0.5, y + 0.5);
          ray.origin -= ray.direction * 1e12;
          ASSERT_EQ(fast.cast(ray).mip_value, plain.cast(ray).mip_value)
              << "far " << x << ", " << y;
        }
    scene.render.mode = RenderMode::dvr_shaded;
    expect_same(compare_walks(scene.render, cams[v], RayCaster::Variant::anatomy_dvr), 1000);
  }
}

}  // namespace
}  // namespace vista
