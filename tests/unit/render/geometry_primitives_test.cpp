// Polygons (intersection with bounding-box culling, plane clipping), normals, transfer
// functions and beam wireframes against exact answers.
#include <gtest/gtest.h>

#include "render/shading.h"

#include <cstring>
#include <limits>
#include <random>

#include "core/error.h"
#include "render/beam_outline.h"
#include "render/normals.h"
#include "render/polygon.h"
#include "render/transfer_function.h"

namespace vista {
namespace {

TEST(Polygon, RayIntersectionInsideOutsideAndEdgeOn) {
  Polygon sq;
  sq.vertices = {{0, 0, 5}, {10, 0, 5}, {10, 10, 5}, {0, 10, 5}};
  sq.finalize("square");
  EXPECT_NEAR(sq.intersect({{3, 4, 0}, {0, 0, 1}}), 5.0, 1e-12);
  EXPECT_LT(sq.intersect({{11, 4, 0}, {0, 0, 1}}), 0.0);  // outside the outline
  EXPECT_LT(sq.intersect({{3, 4, 0}, {0, 0, -1}}), 0.0);  // behind the ray
  EXPECT_LT(sq.intersect({{3, 4, 5}, {1, 0, 0}}), 0.0);   // lying in the plane: edge-on
  const glm::dvec3 d = glm::normalize(glm::dvec3(1, 1, 1));
  EXPECT_NEAR(sq.intersect({glm::dvec3(2, 2, 2) - d * 0.0, d}), std::sqrt(27.0), 1e-12);
}

TEST(Polygon, NonConvexUsesEvenOdd) {
  Polygon l;  // an L shape
  l.vertices = {{0, 0, 0}, {10, 0, 0}, {10, 3, 0}, {3, 3, 0}, {3, 10, 0}, {0, 10, 0}};
  l.finalize("L");
  EXPECT_GT(l.intersect({{1, 8, 5}, {0, 0, -1}}), 0.0);
  EXPECT_LT(l.intersect({{8, 8, 5}, {0, 0, -1}}), 0.0);  // in the notch
  Polygon line;
  line.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  EXPECT_THROW(line.finalize("line"), InputError);
}

TEST(Polygon, PlaneClippedToABoxIsItsExactSection) {
  GridGeometry g;
  g.dims = {11, 11, 11};
  // Plane x + y + z = 15 through a 10 mm cube: a regular hexagon with vertices on the edges.
  const glm::dvec3 n = glm::normalize(glm::dvec3(1, 1, 1));
  auto pts = clip_plane_to_box({{5, 5, 5}, n}, g.T_patient_index(), g.dims);
  ASSERT_EQ(pts.size(), 6u);
  for (const auto& p : pts) EXPECT_NEAR(p.x + p.y + p.z, 15.0, 1e-9);
  for (size_t i = 0; i < 6; ++i)
    EXPECT_NEAR(glm::length(pts[i] - pts[(i + 1) % 6]), 5.0 * std::sqrt(2.0), 1e-9);
  // An axial plane gives the square face; a plane outside gives nothing.
  EXPECT_EQ(clip_plane_to_box({{0, 0, 3}, {0, 0, 1}}, g.T_patient_index(), g.dims).size(), 4u);
  EXPECT_TRUE(clip_plane_to_box({{0, 0, 30}, {0, 0, 1}}, g.T_patient_index(), g.dims).empty());
}

TEST(Normals, OctahedralCodesRoundTripWithinOneDegree) {
  std::mt19937 rng(1);
  std::normal_distribution<double> n(0, 1);
  double worst = 0.0;
  for (int i = 0; i < 20000; ++i) {
    const glm::dvec3 v = glm::normalize(glm::dvec3(n(rng), n(rng), n(rng)));
    const uint16_t code = encode_normal(v);
    ASSERT_NE(code, kNoNormal);
    worst = std::max(worst, std::acos(std::min(1.0, glm::dot(v, decode_normal(code)))));
  }
  EXPECT_LT(worst * 180.0 / M_PI, 1.0);
  EXPECT_EQ(encode_normal(glm::dvec3(0.0)), kNoNormal);
  EXPECT_EQ(encode_normal(glm::dvec3(NAN, 0, 0)), kNoNormal);
  EXPECT_NEAR(glm::dot(decode_normal(encode_normal({0, 0, -1})), glm::dvec3(0, 0, -1)), 1.0, 1e-4);
}

TEST(Normals, GradientDirectionsInPatientSpace) {
  // A ramp along patient +x on a grid whose i axis points along patient -x.
  GridGeometry g;
  g.dims = {6, 6, 6};
  g.spacing = {2.0, 1.0, 0.5};
  g.direction = glm::dmat3(-1, 0, 0, 0, 1, 0, 0, 0, -1);
  std::vector<float> v(216);
  for (int k = 0, n = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i, ++n) v[size_t(n)] = float(g.patient_from_index({i, j, k}).x);
  const RenderVolume vol(g, v);
  const NormalVolume nv = NormalVolume::compute(vol);
  for (int k = 0; k < 6; ++k)
    for (int j = 0; j < 6; ++j)
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(decode_normal(nv.at(i, j, k)).x, 1.0, 1e-3);
}

// The codes live brick by brick with an apron: every voxel reads back as its own central
// difference, and a cell's eight codes are its corners' codes, on a grid of partial bricks.
TEST(Normals, BrickedCodesAreEachVoxelsOwnAndCellsSeeTheirCorners) {
  GridGeometry g;
  g.dims = {19, 10, 17};
  const glm::dvec3 c(9.3, 4.1, 8.7);
  std::vector<float> v(size_t(g.voxel_count()));
  for (int k = 0, n = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i, ++n)
        v[size_t(n)] = float(glm::length(glm::dvec3(i, j, k) - c));
  const RenderVolume vol(g, v);
  const NormalVolume nv = NormalVolume::compute(vol);
  for (int k = 0; k < g.dims.z; ++k)
    for (int j = 0; j < g.dims.y; ++j)
      for (int i = 0; i < g.dims.x; ++i) {
        glm::dvec3 grad;
        for (int a = 0; a < 3; ++a) {
          glm::ivec3 lo(i, j, k), hi(i, j, k);
          lo[a] = std::max(lo[a] - 1, 0);
          hi[a] = std::min(hi[a] + 1, g.dims[a] - 1);
          grad[a] = (double(vol.at(hi.x, hi.y, hi.z)) - vol.at(lo.x, lo.y, lo.z)) / (hi[a] - lo[a]);
        }
        ASSERT_EQ(nv.at(i, j, k), encode_normal(glm::normalize(grad))) << i << "," << j << "," << k;
      }
  for (int k = 0; k + 1 < g.dims.z; ++k)
    for (int j = 0; j + 1 < g.dims.y; ++j)
      for (int i = 0; i + 1 < g.dims.x; ++i) {
        uint16_t codes[8];
        nv.cell_codes({i, j, k}, codes);
        for (int q = 0; q < 8; ++q)
          ASSERT_EQ(codes[q], nv.at(i + (q & 1), j + ((q >> 1) & 1), k + ((q >> 2) & 1)))
              << i << "," << j << "," << k << " corner " << q;
      }
}

// Whole-number voxels make exact ties between two code levels (gradients like (1, 1, -1) or
// (-1, -1, 0.5)), where the gradient's rounding and its unit vector's pick different levels:
// the gradient pass's SIMD lanes hand them back to the scalar path. On u16 grids with partial
// bricks, axis-aligned (the ties) and oblique, every voxel's code is the one encode_normal gives
// its unit gradient g / |g| in patient space.
TEST(Normals, WholeNumberGridsCodeEachVoxelsUnitGradient) {
  const double c = std::cos(0.4), n = std::sin(0.4);
  for (const glm::dmat3& direction : {glm::dmat3(1.0), glm::dmat3(c, n, 0, -n, c, 0, 0, 0, 1)}) {
    ScalarVolume s;
    s.geometry.dims = {21, 18, 11};
    s.geometry.spacing = {1.0, 1.0, 2.0};
    s.geometry.direction = direction;
    std::mt19937 rng(7);
    std::uniform_int_distribution<int> step(0, 3);
    std::vector<uint16_t> v(size_t(s.geometry.voxel_count()));
    for (uint16_t& x : v) x = uint16_t(step(rng));
    v[5] = 60000;  // a large value among small ones
    s.voxels = v;
    const RenderVolume vol(s);
    const NormalVolume nv = NormalVolume::compute(vol);
    const glm::dmat3 to_patient = glm::transpose(glm::dmat3(vol.T_index_patient()));
    const glm::ivec3 d = s.geometry.dims;
    int ties = 0;
    for (int k = 0; k < d.z; ++k)
      for (int j = 0; j < d.y; ++j)
        for (int i = 0; i < d.x; ++i) {
          glm::dvec3 grad;
          for (int a = 0; a < 3; ++a) {
            glm::ivec3 lo(i, j, k), hi(i, j, k);
            lo[a] = std::max(lo[a] - 1, 0);
            hi[a] = std::min(hi[a] + 1, d[a] - 1);
            grad[a] =
                (double(vol.at(hi.x, hi.y, hi.z)) - vol.at(lo.x, lo.y, lo.z)) / (hi[a] - lo[a]);
          }
          const glm::dvec3 g = to_patient * grad;
          const uint16_t expected =
              grad == glm::dvec3(0.0) ? kNoNormal : encode_normal(g / glm::length(g));
          ASSERT_EQ(nv.at(i, j, k), expected) << i << "," << j << "," << k;
          ties += grad != glm::dvec3(0.0) && encode_normal(g) != expected;
        }
    // The axis-aligned grid does hold the cases the test is for.
    if (direction == glm::dmat3(1.0)) {
      EXPECT_GT(ties, 10);
    }
  }
}

// One outlier voxel far away, even a NODATA sentinel at -FLT_MAX, leaves every other voxel's
// normal as it was: the flat-region threshold is local to the voxel's neighbours.
TEST(Normals, AnOutlierVoxelFarAwayLeavesTheOtherNormalsAlone) {
  GridGeometry g;
  g.dims = {20, 20, 20};
  const glm::dvec3 c(9.3, 10.1, 8.7);
  std::vector<float> v(8000);
  for (int k = 0, n = 0; k < 20; ++k)
    for (int j = 0; j < 20; ++j)
      for (int i = 0; i < 20; ++i, ++n) v[size_t(n)] = float(glm::length(glm::dvec3(i, j, k) - c));
  const NormalVolume clean = NormalVolume::compute(RenderVolume(g, v));
  for (float outlier :
       {1e6f, -3.4e38f, -std::numeric_limits<float>::max(), std::numeric_limits<float>::max()}) {
    std::vector<float> w = v;
    w.back() = outlier;  // voxel (19, 19, 19)
    const NormalVolume nv = NormalVolume::compute(RenderVolume(g, w));
    int changed = 0, far = 0;
    for (int k = 0, n = 0; k < 20; ++k)
      for (int j = 0; j < 20; ++j)
        for (int i = 0; i < 20; ++i, ++n) {
          if (i >= 18 && j >= 18 && k >= 18) continue;  // the outlier's own neighbours
          ++far;
          changed += nv.at(i, j, k) != clean.at(i, j, k);
        }
    EXPECT_EQ(changed, 0) << outlier << " (of " << far << ")";
  }
}

TEST(ShadingTable, EntriesEqualDirectShadingBothSides) {
  Lighting lighting;
  lighting.lights = {{glm::normalize(glm::dvec3(0.3, -0.5, 1.0)), 0.9},
                     {glm::normalize(glm::dvec3(-0.6, 0.2, 1.0)), 0.35}};
  const glm::dvec3 view = glm::normalize(glm::dvec3(0.4, 0.7, -0.2));
  // By squaring in SIMD lanes (whole exponents, 0 and 1 included), and through std::pow; with
  // more lights than the lanes take; rebuilt whole and in parts whose ends fall mid-vector.
  for (double shininess : {1.0, 0.0, 24.0, 7.5, 10.0}) {
    lighting.shininess = shininess;
    if (shininess == 10.0)
      for (int i = 0; i < kMaxTableLights; ++i)
        lighting.lights.push_back({glm::normalize(glm::dvec3(0.1 * i, 1.0, -0.3 * i)), 0.1});
    ShadingTable table;
    table.rebuild(lighting, view);
    ShadingTable parts;
    if (parts.prepare(lighting, view))
      for (int p = 0; p < 7; ++p) parts.rebuild_part(p, 7);
    for (int code = 0; code < kNormalTableSize; ++code) {
      ASSERT_EQ(
          std::memcmp(&table[uint16_t(code)], &parts[uint16_t(code)], sizeof(ShadingTable::Entry)),
          0)
          << code;
      const glm::dvec3 n = decode_normal(uint16_t(code));
      const ShadeTerms along =
          code == kNoNormal ? shade(lighting, -view, view) : shade(lighting, n, view);
      const ShadeTerms opposite = code == kNoNormal ? along : shade(lighting, -n, view);
      ASSERT_EQ(table[uint16_t(code)].along.diffuse, along.diffuse) << code;
      ASSERT_EQ(table[uint16_t(code)].along.specular, along.specular) << code;
      ASSERT_EQ(table[uint16_t(code)].opposite.diffuse, opposite.diffuse) << code;
      ASSERT_EQ(table[uint16_t(code)].opposite.specular, opposite.specular) << code;
    }
    // Squaring agrees with pow to rounding.
    if (shininess == 24.0) {
      lighting.lights.resize(1);
      const glm::dvec3 l = -lighting.lights[0].direction;
      const glm::dvec3 h = glm::normalize(l - view);
      const ShadeTerms t = shade(lighting, h, view);  // n = h: the highlight's peak
      EXPECT_NEAR(t.specular, lighting.specular * 0.9, 1e-6);
    }
  }
}

TEST(TransferFunction, TransparentExactlyWhereEveryLookupIsZero) {
  // Opaque between 100 and 200, transparent in a gap 300..400, opaque again above 500.
  TransferFunction tf({{100.f, {1, 1, 1}, 0.f},
                       {150.f, {1, 1, 1}, 1.f},
                       {200.f, {1, 1, 1}, 0.f},
                       {300.f, {1, 1, 1}, 0.f},
                       {400.f, {1, 1, 1}, 0.f},
                       {500.f, {1, 1, 1}, 1.f}},
                      "tf");
  EXPECT_TRUE(tf.transparent_over(-1e9f, 100.f));
  EXPECT_FALSE(tf.transparent_over(-1e9f, 101.f));
  EXPECT_TRUE(tf.transparent_over(201.f, 399.f));
  EXPECT_FALSE(tf.transparent_over(199.f, 300.f));
  EXPECT_FALSE(tf.transparent_over(350.f, 1e9f));
  // Agrees with lookups on a fine sweep: no lookup inside a transparent range is non-zero.
  for (float lo = 0.f; lo < 600.f; lo += 7.3f)
    for (float hi = lo; hi < lo + 60.f; hi += 3.1f) {
      if (!tf.transparent_over(lo, hi)) continue;
      for (float v = lo; v <= hi; v += 0.25f) {
        glm::vec3 c;
        float e;
        tf.lookup(v, &c, &e);
        ASSERT_EQ(e, 0.f) << lo << ".." << hi << " at " << v;
      }
    }
}

TEST(TransferFunction, InterpolatesAndRejectsBadPoints) {
  TransferFunction tf({{0.f, {0, 0, 0}, 0.f}, {100.f, {1, 0.5f, 0}, 2.f}}, "tf");
  glm::vec3 c;
  float e;
  tf.lookup(50.f, &c, &e);
  EXPECT_NEAR(c.r, 0.5f, 1e-3);
  EXPECT_NEAR(e, 1.0f, 1e-3);
  tf.lookup(-10.f, &c, &e);
  EXPECT_EQ(e, 0.f);
  tf.lookup(1e9f, &c, &e);
  EXPECT_NEAR(e, 2.f, 1e-6);
  EXPECT_TRUE(tf.transparent_over(-50.f, 0.f));
  EXPECT_FALSE(tf.transparent_over(-50.f, 0.5f));
  EXPECT_THROW(TransferFunction({{5.f, {0, 0, 0}, 0.f}, {5.f, {0, 0, 0}, 0.f}}, "tf"), InputError);
  EXPECT_THROW(TransferFunction({{5.f, {0, 0, 0}, -1.f}}, "tf"), InputError);
}

TEST(BeamOutline, EdgesRunFromTheSourceThroughTheFieldCorners) {
  Beam b;
  b.gantry_deg = 90;
  b.x1_mm = -20;
  b.x2_mm = 30;
  const auto segs = beam_outline(b, 1200.0, {1, 1, 0}, 1.5f);
  const BeamFrame f = beam_frame(b);
  const auto corners = field_corners(b, b.sad_mm);
  int edges = 0;
  for (const auto& s : segs) {
    if (glm::length(s.a - f.source) > 1e-9) continue;
    // Every divergent edge passes through a field corner at the isocentre plane.
    for (const auto& c : corners) {
      const glm::dvec3 u = glm::normalize(s.b - s.a), v = glm::normalize(c - s.a);
      if (glm::length(u - v) < 1e-9) ++edges;
    }
  }
  EXPECT_EQ(edges, 4);
}

}  // namespace
}  // namespace vista
