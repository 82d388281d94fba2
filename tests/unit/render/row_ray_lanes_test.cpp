// A row's rays made in SIMD lanes are the scalar code's to the bit: Camera::ray's direction, the
// index-space direction dmat3(T) * direction, IndexRay::set's inverses and GridWalker::start's
// clip, on random off-axis cameras over sheared, flipped and unevenly spaced grids, with eyes
// outside, inside and exactly on the grid's face planes.
#include "render/row_ray_lanes.h"

#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/grid_geometry.h"
#include "render/box_walk.h"
#include "render/camera.h"
#include "render/grid_walker.h"

namespace vista {
namespace {

bool same_bits(double a, double b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(RowRayLanes, EveryValueIsTheScalarCodesToTheBit) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int rays = 0, clipped = 0, unclipped = 0;
  for (int trial = 0; trial < 60; ++trial) {
    GridGeometry g;
    g.dims = {20 + trial % 7, 31, 17 + trial % 5};
    g.spacing = {0.7 + 0.5 * (u(rng) + 1), 1.1, 2.0 + u(rng)};
    g.origin = {u(rng) * 50, u(rng) * 50, u(rng) * 50};
    if (trial % 3 == 1)
      g.direction[1] = glm::normalize(glm::dvec3(0.3 * u(rng), 1.0, 0.2 * u(rng)));
    if (trial % 4 == 2) g.direction[0] = -g.direction[0];
    const glm::dmat4 T = g.T_index_patient();
    const glm::dvec3 centre = g.patient_from_index(glm::dvec3(g.dims) * 0.5);
    glm::dvec3 eye = centre + 80.0 * glm::normalize(glm::dvec3(u(rng), u(rng), u(rng)));
    if (trial % 5 == 3) eye = centre + glm::dvec3(u(rng), u(rng), u(rng));  // inside
    if (trial % 6 == 4) eye = g.patient_from_index({0.0, 7.0, -9.0});       // on a face plane
    const int width = 37 + trial, height = 23;
    Camera cam = perspective_camera(eye, centre, {0, 0, 1}, 20 + trial, width, height);
    // An off-axis window, as a stereo eye's or a head-tracked display's.
    cam.left += 0.1 * u(rng);
    cam.right_edge += 0.1 * u(rng);
    const glm::dvec3 o(T * glm::dvec4(cam.eye, 1.0));
    const int y = trial % height;
    const RowRayFrame f = row_ray_frame(cam, T, g.dims, y);
    for (int x0 = 0; x0 < width; x0 += kRowRayLanes) {
      const int n = std::min(kRowRayLanes, width - x0);
      double px[kRowRayLanes];
      for (int k = 0; k < n; ++k) px[k] = x0 + k + 0.5;
      RowRays out;
      row_rays(f, px, n, &out);
      for (int k = 0; k < n; ++k, ++rays) {
        const Ray ray = cam.ray(px[k], y + 0.5);
        const glm::dvec3 d(glm::dmat3(T) * ray.direction);
        const IndexRay r(o, d);
        GridWalker clip;
        const bool in = clip.start(o, d, g.dims, 0.0, INFINITY);
        for (int a = 0; a < 3; ++a) {
          ASSERT_TRUE(same_bits(out.dir[a][k], ray.direction[a])) << trial << " " << k << " " << a;
          ASSERT_TRUE(same_bits(out.d[a][k], d[a])) << trial << " " << k << " " << a;
          ASSERT_TRUE(same_bits(out.inv_d[a][k], r.inv_d[a])) << trial << " " << k << " " << a;
        }
        ASSERT_EQ(out.clipped[k] != 0.0, in) << trial << " " << k;
        if (!in) {
          ++unclipped;
          continue;
        }
        ++clipped;
        ASSERT_TRUE(same_bits(out.t_in[k], clip.t_in)) << trial << " " << k;
        ASSERT_TRUE(same_bits(out.t_out[k], clip.t_out)) << trial << " " << k;
      }
    }
  }
  EXPECT_GT(clipped, 1000);
  EXPECT_GT(unclipped, 100);
  EXPECT_GT(rays, 3000);
}

}  // namespace
}  // namespace vista
