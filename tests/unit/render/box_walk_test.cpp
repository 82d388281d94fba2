// The nested box walk's column footprint: the columns RayColumns gives a ray in a brick
// hold every cell the cell walk enters there, from near and from 1e12 mm away, on axis and
// grazing rays, and their bits are the rectangle they name.
#include "render/box_walk.h"

#include <gtest/gtest.h>

#include <random>

namespace vista {
namespace {

TEST(BrickColumns, BitsAreTheRectangleTheyName) {
  for (int u0 = 0; u0 < 8; ++u0)
    for (int u1 = u0; u1 < 8; ++u1)
      for (int v0 = 0; v0 < 8; ++v0)
        for (int v1 = v0; v1 < 8; ++v1) {
          BrickColumns c{{u0, v0}, {u1, v1}};
          uint64_t want = 0;
          for (int v = v0; v <= v1; ++v)
            for (int u = u0; u <= u1; ++u) want |= uint64_t(1) << (u + 8 * v);
          ASSERT_EQ(c.bits(), want) << u0 << "-" << u1 << ", " << v0 << "-" << v1;
        }
}

TEST(BrickColumns, HoldEveryCellTheWalkEnters) {
  const glm::ivec3 cells(37, 29, 21);  // not whole bricks
  const glm::ivec3 bricks = (cells + 7) / 8;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 4000; ++n) {
    glm::dvec3 d(u(rng), u(rng), u(rng));
    if (n % 5 == 1) d[n % 3] = 0.0;                          // in a plane of the grid
    if (n % 5 == 2) d = glm::dvec3(0.0), d[n % 3] = u(rng);  // along an axis
    if (n % 5 == 3) d[(n + 1) % 3] = 1e-9 * u(rng);          // grazing a face
    if (glm::length(d) == 0.0) continue;
    d = glm::normalize(d);
    // Through a point of the grid, on a face or edge now and then; from near or very far.
    glm::dvec3 p(18.0 + 17.0 * u(rng), 14.0 + 13.0 * u(rng), 10.0 + 9.0 * u(rng));
    if (n % 7 == 0) p = glm::floor(p);
    const double back = n % 3 == 0 ? 1e12 : 60.0;
    const IndexRay r(p - d * back, d);
    const int along = main_axis(d);
    const RayColumns columns(r, 8, cells, back + 80.0);
    walk_boxes(r, 8, glm::ivec3(0), bricks - 1, back - 80.0, back + 80.0,
               [&](const glm::ivec3& bb, double t, double t_end) {
                 if (!(t_end > t)) return true;
                 const BrickColumns span = columns.in(bb, t, t_end);
                 const int across[2] = {along == 0 ? 1 : 0, along == 2 ? 1 : 2};
                 walk_boxes(r, 1, bb * 8, glm::min(bb * 8 + 7, cells - 1), t, t_end,
                            [&](const glm::ivec3& c, double t0, double t1) {
                              if (!(t1 > t0)) return true;
                              for (int i = 0; i < 2; ++i) {
                                const int q = c[across[i]] - bb[across[i]] * 8;
                                EXPECT_GE(q, span.first[i]) << n;
                                EXPECT_LE(q, span.last[i]) << n;
                              }
                              ++checked;
                              return true;
                            });
                 return true;
               });
  }
  EXPECT_GT(checked, 100000);
}

}  // namespace
}  // namespace vista
