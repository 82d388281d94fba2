// RT Dose placement and scaling: plastimatch's dose file, edited by dcmodify into the other
// forms DICOM allows (absolute or reversed frame offsets, uneven frames, units) and into errors.
#include "io/dicom/rt_dose.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/dicom/dicom_item.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

namespace fs = std::filesystem;

class PlastimatchDose : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!test::have_program("plastimatch") || !test::have_program("dcmodify"))
      GTEST_SKIP() << "needs plastimatch and dcmodify (scripts/setup.sh installs them)";
    const std::string cmd = "cd '" + dir.path.string() +
                            "' && plastimatch synth --pattern lung --dim '20 16 6' --spacing "
                            "'10 10 5' --origin '-100 -80 -12' --output-dicom d > log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    for (const auto& e : fs::directory_iterator(dir.path / "d"))
      if (e.path().filename().string().rfind("dose", 0) == 0) dose = e.path();
    ASSERT_FALSE(dose.empty());
    original = read_rt_dose(DicomFile::open(dose));
  }
  void modify(const std::string& args) {
    ASSERT_EQ(
        std::system(("dcmodify -nb " + args + " '" + dose.string() + "' > /dev/null 2>&1").c_str()),
        0);
  }
  std::string error() {
    try {
      read_rt_dose(DicomFile::open(dose));
    } catch (const InputError& e) {
      return e.what();
    }
    return "(accepted)";
  }
  test::TempDir dir{"rtdose"};
  fs::path dose;
  RtDose original;
};

TEST_F(PlastimatchDose, PlacedOnItsFramesAndScaled) {
  const GridGeometry& g = original.dose.geometry;
  EXPECT_EQ(g.dims, glm::ivec3(20, 16, 6));
  EXPECT_EQ(g.spacing, glm::dvec3(10, 10, 5));
  EXPECT_EQ(g.origin, glm::dvec3(-100, -80, -12));
  EXPECT_EQ(original.units, "GY");
  EXPECT_EQ(original.summation_type, "PLAN");
  EXPECT_GT(original.grid_scaling, 0.0);
}

TEST_F(PlastimatchDose, AbsoluteFrameOffsetsPlaceItTheSame) {
  modify("-m '(3004,000c)=-12\\-7\\-2\\3\\8\\13'");
  const RtDose d = read_rt_dose(DicomFile::open(dose));
  EXPECT_EQ(d.dose.geometry.origin, original.dose.geometry.origin);
  EXPECT_EQ(d.dose.geometry.spacing, original.dose.geometry.spacing);
}

TEST_F(PlastimatchDose, FramesAgainstTheNormalRunTheGridDownwards) {
  modify("-m '(3004,000c)=0\\-5\\-10\\-15\\-20\\-25'");
  const RtDose d = read_rt_dose(DicomFile::open(dose));
  for (int k = 0; k < 6; ++k)
    EXPECT_DOUBLE_EQ(d.dose.geometry.patient_from_index({0, 0, k}).z, -12.0 - 5.0 * k);
  EXPECT_NO_THROW(d.dose.geometry.validate("test"));
  // The same voxels, frame by frame, as before.
  for (size_t n = 0; n < d.dose.size(); ++n)
    ASSERT_EQ(d.dose.at(int64_t(n)), original.dose.at(int64_t(n)));
}

TEST_F(PlastimatchDose, UnevenFramesAreRefusedOrResampled) {
  modify("-m '(3004,000c)=0\\5\\10\\20\\25\\30'");
  EXPECT_NE(error().find("(3004,000c) GridFrameOffsetVector"), std::string::npos) << error();
  EXPECT_NE(error().find("uneven"), std::string::npos);
  const RtDose d = read_rt_dose(DicomFile::open(dose), UnevenSpacing::resample);
  EXPECT_EQ(d.dose.geometry.dims.z, 7);  // 0..30 at 5 mm
  const size_t plane = 20 * 16;
  for (size_t i = 0; i < plane; ++i)  // the missing frame at 15 mm: halfway between 10 and 20
    EXPECT_FLOAT_EQ(d.dose.at(int64_t(3 * plane + i)),
                    0.5f * (original.dose.at(int64_t(2 * plane + i)) +
                            original.dose.at(int64_t(3 * plane + i))));
}

TEST_F(PlastimatchDose, UnitsAndMandatoryAttributes) {
  modify("-m '(3004,0002)=RELATIVE'");
  EXPECT_EQ(read_rt_dose(DicomFile::open(dose)).units, "RELATIVE");
  modify("-m '(3004,0002)=CGY'");
  EXPECT_NE(error().find("(3004,0002) DoseUnits: 'CGY'"), std::string::npos) << error();
  modify("-m '(3004,0002)=GY' -e '(3004,000e)'");
  EXPECT_NE(error().find("(3004,000e) DoseGridScaling: missing"), std::string::npos) << error();
  modify("-i '(3004,000e)=0.001' -m '(3004,000c)=0\\5'");
  EXPECT_NE(error().find("has 2 values; expected 6"), std::string::npos) << error();
}

}  // namespace
}  // namespace vista
