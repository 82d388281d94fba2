// The analytic beam dose and the head phantom against their defining properties.
#include "sim/dose/analytic_beam_dose.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sim/phantom/head_phantom.h"
#include "tests/support/test_volumes.h"

namespace vista {
namespace {

// A water cube: 300 mm, value 1 inside.
RenderVolume water(double spacing) {
  return test::sampled_volume(test::cube_grid(int(300 / spacing) + 1, spacing, glm::dvec3(-150.0)),
                              [](const glm::dvec3&) { return 1.0; });
}

TEST(AnalyticDose, PrescriptionAtIsocentreAndFieldEdgesAtHalf) {
  const RenderVolume w = water(5.0);
  Beam b;
  b.gantry_deg = 0;  // from anterior (-y): depth grows with y from the surface at y = -150
  b.x1_mm = -50;
  b.x2_mm = 50;
  b.y1_mm = -30;
  b.y2_mm = 30;
  const ScalarVolume dose = analytic_beam_dose({b}, w, 0.5, 5.0, 2.0);
  const RenderVolume d(dose);
  float v;
  ASSERT_TRUE(d.sample({0, 0, 0}, &v));
  EXPECT_NEAR(v, 2.0f, 1e-3);
  // At the isocentre plane the jaw edge (x = 50) sits at half the central value.
  float edge;
  ASSERT_TRUE(d.sample({50, 0, 0}, &edge));
  EXPECT_NEAR(edge / v, 0.5, 0.03);
  ASSERT_TRUE(d.sample({0, 0, 30}, &edge));
  EXPECT_NEAR(edge / v, 0.5, 0.03);
  // Far outside the field there is (almost) nothing.
  ASSERT_TRUE(d.sample({100, 0, 0}, &edge));
  EXPECT_LT(edge / v, 0.01);
  // Depth dose: build-up to a maximum near 16 mm, then attenuation.
  float shallow, peak, deep;
  ASSERT_TRUE(d.sample({0, -150 + 2.5, 0}, &shallow));
  ASSERT_TRUE(d.sample({0, -150 + 15, 0}, &peak));
  ASSERT_TRUE(d.sample({0, -150 + 200, 0}, &deep));
  EXPECT_LT(shallow, 0.8f * peak);
  EXPECT_LT(deep, peak);
}

TEST(AnalyticDose, NoTissueAtIsocentreIsAnError) {
  const RenderVolume air = test::sampled_volume(test::cube_grid(11, 10.0, glm::dvec3(-50.0)),
                                                [](const glm::dvec3&) { return 0.0; });
  EXPECT_THROW(analytic_beam_dose({Beam{}}, air, 0.5, 10.0, 60.0), InputError);
  EXPECT_THROW(analytic_beam_dose({}, air, 0.5, 10.0, 60.0), InputError);
}

TEST(HeadPhantom, TissuesAndLabelsWhereTheyWereDrawn) {
  const Phantom ph = make_head_phantom(4.0);
  const RenderVolume ct(ph.ct);
  float v;
  ASSERT_TRUE(ct.sample({0, 0, 0}, &v));  // brain
  EXPECT_NEAR(v, 1024 + 30, 2);
  ASSERT_TRUE(ct.sample({0, 0, 105}, &v));  // skull vertex
  EXPECT_GT(v, kCtBone - 400);
  ASSERT_TRUE(ct.sample({88, 0, 0}, &v));  // outside the head
  EXPECT_NEAR(v, kCtAir, 1);
  const glm::dvec3 ijk = ph.ct.geometry.index_from_patient(ph.tumour_centre);
  const auto& g = ph.ct.geometry;
  const size_t n =
      size_t(std::lround(ijk.x) + g.dims.x * (std::lround(ijk.y) + g.dims.y * std::lround(ijk.z)));
  int tumour_bit = -1;
  for (size_t k = 0; k < ph.structures.size(); ++k)
    if (ph.structures[k].name == "Tumour") tumour_bit = int(k);
  ASSERT_GE(tumour_bit, 0);
  EXPECT_TRUE(ph.labels.bits[n] & (1u << tumour_bit));
}

}  // namespace
}  // namespace vista
