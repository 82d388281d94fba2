// RT Plan: the dicompyler breast plan read exactly, checked against dcmdump's own reading.
#include "io/dicom/rt_plan.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/dicom/dicom_item.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

std::filesystem::path plan_path() {
  return test::shared_data() / "rt/dicompyler/rtplan.dcm";
}

class DicompylerPlan : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(plan_path()))
      GTEST_SKIP() << "needs ../shared/data/rt/dicompyler (not found)";
    plan = read_rt_plan(DicomFile::open(plan_path()));
  }
  RtPlan plan;
};

TEST_F(DicompylerPlan, FourBeamsAsTheDataReadmeDescribes) {
  ASSERT_EQ(plan.beams.size(), 4u);
  const double gantry[4] = {327, 0, 56, 150};
  const double energy[4] = {10, 6, 6, 10};
  const double mu[4] = {97, 87, 89, 94};
  const size_t points[4] = {92, 94, 103, 95};
  for (size_t b = 0; b < 4; ++b) {
    const RtBeam& beam = plan.beams[b];
    EXPECT_EQ(beam.radiation_type, "PHOTON");
    EXPECT_EQ(beam.sad_mm, 1000.0);
    EXPECT_EQ(beam.control_points.size(), points[b]);
    EXPECT_EQ(beam.control_points[0].gantry_deg, gantry[b]);
    EXPECT_EQ(beam.control_points[0].energy_mv, energy[b]);
    ASSERT_TRUE(beam.meterset_mu.has_value());
    EXPECT_EQ(*beam.meterset_mu, mu[b]);
    EXPECT_EQ(beam.control_points[0].mlc.pairs, 60);
    EXPECT_TRUE(beam.control_points[0].mlc.moves_along_x);
    EXPECT_EQ(beam.limiting_devices, (std::vector<std::string>{"ASYMX", "ASYMY", "MLCX"}));
    // Later points state only the leaves; angles, energy and jaws are inherited.
    for (const RtControlPoint& cp : beam.control_points) {
      EXPECT_EQ(cp.gantry_deg, gantry[b]);
      EXPECT_EQ(cp.energy_mv, energy[b]);
      EXPECT_TRUE(cp.has_x_jaws && cp.has_y_jaws);
    }
    EXPECT_DOUBLE_EQ(beam.control_points.back().cumulative_meterset_weight,
                     beam.final_cumulative_meterset_weight);
  }
}

TEST_F(DicompylerPlan, EveryJawAndLeafPositionEqualsDcmdumps) {
  if (!test::have_program("dcmdump")) GTEST_SKIP() << "dcmdump (Debian's dcmtk) not installed";
  // dcmdump lists LeafJawPositions in file order: the first control point of each beam gives
  // ASYMX, ASYMY and MLCX; the later ones MLCX only (as this plan is written).
  const auto dumped = test::dcmdump_numbers(plan_path(), "300a,011c");
  std::vector<std::vector<double>> ours;
  for (const RtBeam& beam : plan.beams)
    for (size_t k = 0; k < beam.control_points.size(); ++k) {
      const RtControlPoint& cp = beam.control_points[k];
      if (k == 0) {
        ours.push_back({cp.x1_mm, cp.x2_mm});
        ours.push_back({cp.y1_mm, cp.y2_mm});
      }
      std::vector<double> leaves(cp.mlc.bank_a_mm.begin(), cp.mlc.bank_a_mm.begin() + cp.mlc.pairs);
      leaves.insert(leaves.end(), cp.mlc.bank_b_mm.begin(),
                    cp.mlc.bank_b_mm.begin() + cp.mlc.pairs);
      ours.push_back(leaves);
    }
  ASSERT_EQ(ours.size(), dumped.size());
  for (size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], dumped[i]) << "occurrence " << i;

  const auto bounds = test::dcmdump_numbers(plan_path(), "300a,00be");
  ASSERT_EQ(bounds.size(), 4u);
  for (size_t b = 0; b < 4; ++b) {
    const LeafBank& m = plan.beams[b].control_points[0].mlc;
    EXPECT_EQ(std::vector<double>(m.boundaries_mm.begin(), m.boundaries_mm.begin() + 61),
              bounds[b]);
  }
  const auto iso = test::dcmdump_numbers(plan_path(), "300a,012c");
  ASSERT_EQ(iso.size(), 4u);
  for (size_t b = 0; b < 4; ++b)
    EXPECT_EQ(plan.beams[b].control_points.back().isocentre,
              glm::dvec3(iso[b][0], iso[b][1], iso[b][2]));
}

TEST_F(DicompylerPlan, BeamGeometryFollowsIec61217) {
  // Beam "4 AP" (gantry 0) comes from anterior: its axis points posterior (+y in LPS).
  const Beam ap = beam_at(plan.beams[1]);
  const BeamFrame f = beam_frame(ap);
  EXPECT_NEAR(f.axis.y, 1.0, 1e-9);
  EXPECT_NEAR(glm::distance(f.source, ap.isocentre), 1000.0, 1e-9);
  EXPECT_EQ(ap.x1_mm, plan.beams[1].control_points[0].x1_mm);
  EXPECT_EQ(ap.y2_mm, plan.beams[1].control_points[0].y2_mm);
  EXPECT_EQ(ap.weight, 87.0);
  EXPECT_EQ(ap.mlc.pairs, 60);
  // Gantry 56: the source on the patient's left (+x in LPS), anterior (-y).
  const BeamFrame lao = beam_frame(beam_at(plan.beams[2]));
  EXPECT_LT(lao.axis.x, 0.0);
  EXPECT_GT(lao.axis.y, 0.0);
  EXPECT_THROW(beam_at(plan.beams[0], 1000), InputError);
}

TEST(RtPlan, OnlyHeadFirstSupineIsPlaced) {
  RtBeam b;
  b.number = 3;
  b.name = "lat";
  b.patient_position = "FFS";
  b.control_points.resize(1);
  b.control_points[0].has_x_jaws = b.control_points[0].has_y_jaws = true;
  try {
    beam_at(b);
    FAIL() << "an FFS beam was placed with the HFS mapping";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("FFS"), std::string::npos) << e.what();
  }
  b.patient_position = "HFS";
  EXPECT_NO_THROW(beam_at(b));
}

TEST(RtPlan, MlcOnlyFieldTakesTheOpenLeafExtent) {
  RtBeam b;
  RtControlPoint cp;
  cp.has_y_jaws = true;
  cp.y1_mm = -30;
  cp.y2_mm = 30;
  cp.mlc.pairs = 3;
  cp.mlc.boundaries_mm = {-15, -5, 5, 15};
  cp.mlc.bank_a_mm = {-10, -20, 0};
  cp.mlc.bank_b_mm = {10, 25, 0};  // the third pair is closed
  b.control_points = {cp};
  const Beam beam = beam_at(b);
  EXPECT_EQ(beam.x1_mm, -20.0);
  EXPECT_EQ(beam.x2_mm, 25.0);
  EXPECT_EQ(beam.y1_mm, -30.0);
  cp.has_y_jaws = false;
  b.control_points = {cp};
  EXPECT_EQ(beam_at(b).y1_mm, -15.0);
  EXPECT_EQ(beam_at(b).y2_mm, 5.0);     // the closed pair does not count
  cp.mlc.bank_b_mm = cp.mlc.bank_a_mm;  // every leaf closed, no jaws: no field
  b.control_points = {cp};
  EXPECT_THROW(beam_at(b), InputError);
}

}  // namespace
}  // namespace vista
