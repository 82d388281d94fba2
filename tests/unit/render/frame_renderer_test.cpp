// Frames are bit-identical for any thread count, region size and work scheme, adaptive or not.
#include "render/frame_renderer.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include "core/error.h"

#include "tests/support/test_volumes.h"

namespace vista {
namespace {

test::IsoScene two_surfaces() {
  test::IsoScene s(test::sampled_volume(test::cube_grid(24),
                                        [](const glm::dvec3& p) {
                                          return glm::length(p - glm::dvec3(11.3, 12.1, 10.7)) +
                                                 0.3 * std::sin(p.x);
                                        }),
                   {{8.0f, {0.9f, 0.8f, 0.7f}, 0.4f}, {5.0f, {1.0f, 1.0f, 1.0f}, 1.0f}});
  s.scene.lighting.lights = {{glm::normalize(glm::dvec3(1, -1, 2)), 1.0}};
  s.scene.lighting.diffuse = 0.8;
  s.scene.lighting.specular = 0.4;
  return s;
}

void expect_same_image(const Frame& a, const Frame& b, const std::string& what) {
  ASSERT_EQ(a.image.width, b.image.width);
  ASSERT_EQ(a.image.height, b.image.height);
  for (int y = 0; y < a.image.height; ++y)
    for (int x = 0; x < a.image.width; ++x) {
      ASSERT_EQ(std::memcmp(&a.image.at(x, y), &b.image.at(x, y), sizeof(glm::vec4)), 0)
          << what << " at pixel " << x << ", " << y;
      const glm::ivec2 pa = a.lattice.nearest(x, y, a.spacing),
                       pb = b.lattice.nearest(x, y, b.spacing);
      ASSERT_EQ(std::memcmp(&a.lattice.at(pa.x, pa.y).depth, &b.lattice.at(pb.x, pb.y).depth,
                            sizeof(float)),
                0)
          << what << " depth at pixel " << x << ", " << y;
    }
}

TEST(FrameRenderer, EveryPixelBitIdenticalForAnyThreadCountAndRegionSize) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  Frame reference;
  FrameRenderer(1, 128).render(s.scene, cam, FrameSettings::every_pixel(), reference);
  for (int threads : {2, 3, 5})
    for (int region : {1, 16, 32}) {
      Frame f;
      FrameRenderer(threads, region).render(s.scene, cam, FrameSettings::every_pixel(), f);
      expect_same_image(f, reference,
                        std::to_string(threads) + " threads, region " + std::to_string(region));
    }
}

// An every-pixel frame has nothing to refine, so its regions share no edges: each point is cast
// once, by one region, whatever the threads and region size, with scan lines' image.
TEST(FrameRenderer, EveryPixelRegionsCastEachPointOnce) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  FrameSettings lines = FrameSettings::every_pixel();
  lines.scheme = WorkScheme::scan_lines;
  Frame reference;
  FrameRenderer(1).render(s.scene, cam, lines, reference);
  const int64_t points =
      int64_t(reference.lattice.points_x()) * int64_t(reference.lattice.points_y());
  for (int threads : {1, 2, 3})
    for (int region : {16, 32, 64}) {
      FrameRenderer r(threads, region);
      Frame f;
      r.render(s.scene, cam, FrameSettings::every_pixel(), f);
      const std::string what =
          std::to_string(threads) + " threads, region " + std::to_string(region);
      EXPECT_EQ(r.stats().rays, points) << what;
      expect_same_image(f, reference, what);
    }
}

// Regions go out costliest first by the previous frame's costs (ties in index order), the
// first frame in index order; switched off, always in index order. The images are the same.
TEST(FrameRenderer, RegionsGoOutCostliestFirstByThePreviousFramesCosts) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  FrameRenderer r(2, 16);
  Frame a, b, c;
  r.render(s.scene, cam, FrameSettings{}, a);
  const FrameStats first = r.stats();
  const int n = first.regions_x * first.regions_y;
  ASSERT_EQ(n, 6 * 4);  // 96 x 60 lattice spans of 16
  ASSERT_EQ(int(first.region_order.size()), n);
  for (int i = 0; i < n; ++i) EXPECT_EQ(first.region_order[size_t(i)], i);
  r.render(s.scene, cam, FrameSettings{}, b);
  const FrameStats second = r.stats();
  std::vector<int> seen(size_t(n), 0);
  for (int k = 0; k < n; ++k) {
    const int i = second.region_order[size_t(k)];
    ++seen[size_t(i)];
    if (k == 0) continue;
    const int prev = second.region_order[size_t(k - 1)];
    const double cp = first.region_seconds[size_t(prev)], ci = first.region_seconds[size_t(i)];
    EXPECT_TRUE(cp > ci || (cp == ci && prev < i)) << "place " << k;
  }
  for (int i = 0; i < n; ++i) EXPECT_EQ(seen[size_t(i)], 1) << "region " << i;
  // The regions' costs differ (the surfaces fill some, others are empty), so the order moved.
  EXPECT_NE(second.region_order, first.region_order);
  r.set_costliest_first(false);
  r.render(s.scene, cam, FrameSettings{}, c);
  EXPECT_EQ(r.stats().region_order, first.region_order);
  expect_same_image(b, a, "costliest first");
  expect_same_image(c, a, "index order");
}

TEST(FrameRenderer, AdaptiveBitIdenticalAcrossThreadsRegionsAndSchemes) {
  test::IsoScene s = two_surfaces();
  // 97 x 61: neither a multiple of the start spacing nor of the regions.
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  for (int final_spacing : {1, 4}) {
    FrameSettings settings;
    settings.sampling.start_spacing = 16;
    settings.sampling.final_spacing = final_spacing;
    settings.filter = ResamplingFilter::bicubic;
    settings.scheme = WorkScheme::scan_lines;
    Frame reference;
    FrameRenderer one(1);
    one.render(s.scene, cam, settings, reference);
    const int64_t rays = one.stats().rays;
    EXPECT_LT(rays, 97 * 61 / 2) << "adaptive sampling should skip most of this image";
    for (WorkScheme scheme : {WorkScheme::scan_lines, WorkScheme::regions})
      for (int threads : {1, 2, 3})
        for (int region : {16, 32, 64}) {
          settings.scheme = scheme;
          FrameRenderer r(threads, region);
          Frame f;
          r.render(s.scene, cam, settings, f);
          // Twice: the second frame has a region order from the first's costs.
          r.render(s.scene, cam, settings, f);
          const std::string what =
              std::string(scheme == WorkScheme::regions ? "regions " : "lines ") +
              std::to_string(threads) + " threads, region " + std::to_string(region) + ", final " +
              std::to_string(final_spacing);
          expect_same_image(f, reference, what);
          if (scheme == WorkScheme::scan_lines) {
            EXPECT_EQ(r.stats().rays, rays) << what;
          } else {
            // Regions cast their far edges again (replicated rays), never fewer rays.
            EXPECT_GE(r.stats().rays, rays) << what;
          }
          int64_t per_worker = 0;
          for (int64_t n : r.stats().worker_rays) per_worker += n;
          EXPECT_EQ(per_worker, r.stats().rays) << what;
        }
  }
}

TEST(FrameRenderer, RefiningThePreviousFrameEqualsRenderingFromScratch) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  for (WorkScheme scheme : {WorkScheme::scan_lines, WorkScheme::regions})
    for (int threads : {1, 3}) {
      FrameSettings settings;
      settings.scheme = scheme;
      settings.filter = ResamplingFilter::bicubic;
      FrameRenderer r(threads, 32);
      Frame scratch, progressive;
      r.render(s.scene, cam, settings, scratch);
      const int64_t scratch_rays = r.stats().rays;
      int64_t rays = 0;
      for (int final_spacing : {4, 2, 1}) {
        settings.sampling.final_spacing = final_spacing;
        if (final_spacing == 4)
          r.render(s.scene, cam, settings, progressive);
        else
          r.refine(s.scene, cam, settings, progressive);
        rays += r.stats().rays;
      }
      const std::string what = std::string(scheme == WorkScheme::regions ? "regions" : "lines") +
                               ", " + std::to_string(threads) + " threads";
      expect_same_image(progressive, scratch, what);
      if (scheme == WorkScheme::scan_lines) {
        EXPECT_EQ(rays, scratch_rays) << what;  // every ray cast once over the three frames
      } else {
        EXPECT_LE(rays, scratch_rays) << what;  // coarse edges are copied, not cast again
      }
      // Already as fine: refine renders afresh, with the same result.
      r.refine(s.scene, cam, settings, progressive);
      expect_same_image(progressive, scratch, what + ", refined again");
    }
}

// A still session's last step: the points an adaptive frame filled in are cast a few rows at
// a time until the frame is the every-pixel frame, with no sampled point cast again.
TEST(FrameRenderer, CompletingARefinedFrameGivesTheEveryPixelFrame) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 97, 61);
  for (WorkScheme scheme : {WorkScheme::scan_lines, WorkScheme::regions})
    for (int threads : {1, 3}) {
      const std::string what = std::string(scheme == WorkScheme::regions ? "regions" : "lines") +
                               ", " + std::to_string(threads) + " threads";
      FrameRenderer r(threads, 32);
      Frame exact, still;
      r.render(s.scene, cam, FrameSettings::every_pixel(), exact);
      FrameSettings settings;
      settings.scheme = scheme;
      r.render(s.scene, cam, settings, still);
      int64_t filled = 0;
      for (int y = 0; y < still.lattice.points_y(); ++y)
        for (int x = 0; x < still.lattice.points_x(); ++x)
          filled += still.lattice.state(x, y) == PointState::filled;
      ASSERT_GT(filled, 1000) << what;  // the adaptive frame did interpolate
      int64_t rays = 0;
      int calls = 0;
      bool done = false;
      while (!done) {
        done = r.complete(s.scene, cam, settings, still, 7);
        rays += r.stats().rays;
        ASSERT_LT(++calls, 100) << what;
      }
      EXPECT_EQ(calls, (still.lattice.points_y() + 6) / 7) << what;
      EXPECT_EQ(rays, filled) << what;
      expect_same_image(still, exact, what);
      EXPECT_TRUE(r.complete(s.scene, cam, settings, still, 7)) << what;  // nothing left
    }
  // A frame not refined to every pixel's spacing is rendered every pixel at once.
  FrameRenderer r(2);
  Frame exact, coarse;
  r.render(s.scene, cam, FrameSettings::every_pixel(), exact);
  FrameSettings settings;
  settings.sampling.final_spacing = 2;
  r.render(s.scene, cam, settings, coarse);
  EXPECT_TRUE(r.complete(s.scene, cam, settings, coarse, 7));
  expect_same_image(coarse, exact, "from spacing 2");
}

TEST(FrameRenderer, AdaptiveFrameCloseToEveryPixelFrame) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 128, 96);
  Frame exact, adaptive;
  FrameRenderer r(2);
  r.render(s.scene, cam, FrameSettings::every_pixel(), exact);
  FrameSettings settings;
  settings.sampling.threshold = 1.0f / 64.0f;
  r.render(s.scene, cam, settings, adaptive);
  EXPECT_LT(r.stats().rays, 128 * 96 / 2);
  double worst = 0.0;
  for (int y = 0; y < 96; ++y)
    for (int x = 0; x < 128; ++x)
      worst = std::max(worst, double(glm::length(exact.image.at(x, y) - adaptive.image.at(x, y))));
  // Interpolated only where neighbours agree to 1/64, and wherever surfaces change the
  // sampling goes down to every pixel: nothing is far off.
  EXPECT_LT(worst, 0.1);
}

TEST(FrameRenderer, RendersManyFramesWithOnePool) {
  test::IsoScene s(
      test::sampled_volume(test::cube_grid(8), [](const glm::dvec3& p) { return p.x; }),
      {{3.5f, {1, 1, 1}, 1.0f}});
  FrameRenderer r(3, 8);
  Frame f;
  for (int i = 0; i < 50; ++i) {
    const Camera cam =
        perspective_camera({-20.0 + i * 0.1, 3.5, 3.5}, {3.5, 3.5, 3.5}, {0, 0, 1}, 30, 20, 20);
    r.render(s.scene, cam, FrameSettings::every_pixel(), f);
    const Ray ray = cam.ray(10.5, 10.5);
    ASSERT_NEAR(f.lattice.at(10, 10).depth, (3.5 - ray.origin.x) / ray.direction.x, 1e-4);
  }
}

TEST(FrameRenderer, RejectsSettingsItCannotHonour) {
  test::IsoScene s = two_surfaces();
  const Camera cam = perspective_camera({12, 12, -40}, {12, 12, 12}, {0, 1, 0}, 40, 32, 32);
  FrameRenderer r(1, 16);
  Frame f;
  FrameSettings bad;
  bad.sampling.start_spacing = 32;  // larger than the regions
  EXPECT_THROW(r.render(s.scene, cam, bad, f), InputError);
  bad.sampling.start_spacing = 12;  // not a power of two
  bad.scheme = WorkScheme::scan_lines;
  EXPECT_THROW(r.render(s.scene, cam, bad, f), InputError);
  bad.sampling.start_spacing = 4;
  bad.sampling.final_spacing = 8;  // coarser than the start
  EXPECT_THROW(r.render(s.scene, cam, bad, f), InputError);
}

}  // namespace
}  // namespace vista
