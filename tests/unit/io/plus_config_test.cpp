// PLUS device-set configuration files: the toolkit's own sample configurations, and errors
// that name the line and attribute.
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/data_directory.h"
#include "io/plus_config.h"
#include "tests/support/shared_sequences.h"

namespace vista {
namespace {

TEST(PlusConfig, SpinePhantomReconstructionOnly) {
  const auto path =
      test::shared_us_file("PlusDeviceSet_SpinePhantomFreehandReconstructionOnly.xml");
  if (path.empty() || !std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found";
  const PlusConfig c = read_plus_config(path);
  ASSERT_EQ(c.transforms.size(), 2u);
  const glm::dmat4* m = c.transform("Image", "Probe");
  ASSERT_NE(m, nullptr);
  // Row 0 of the file's matrix is "-0.00157821 0.0785919 -0.00803285 15.3978" (row-major
  // text, GLM stores columns).
  EXPECT_DOUBLE_EQ((*m)[0][0], -0.00157821);
  EXPECT_DOUBLE_EQ((*m)[1][0], 0.0785919);
  EXPECT_DOUBLE_EQ((*m)[3][0], 15.3978);
  EXPECT_DOUBLE_EQ((*m)[3][2], -8.63446);
  EXPECT_EQ(c.transform("Probe", "Image"), nullptr);
  ASSERT_TRUE(c.reconstruction);
  const PlusVolumeReconstruction& v = *c.reconstruction;
  EXPECT_EQ(v.output_spacing, glm::dvec3(0.5));
  EXPECT_EQ(v.clip_size, glm::ivec2(820, 616));
  EXPECT_EQ(v.interpolation, "LINEAR");
  EXPECT_EQ(v.compounding, "MEAN");
  EXPECT_TRUE(v.fill_holes);
  ASSERT_EQ(v.hole_filling.size(), 1u);
  EXPECT_EQ(v.hole_filling[0].type, "STICK");
  EXPECT_EQ(v.hole_filling[0].stick_length_limit, 9);
  EXPECT_FALSE(v.fan);
  EXPECT_EQ(v.image_frame, "Image");
  EXPECT_EQ(v.reference_frame, "Reference");
}

TEST(PlusConfig, NwirePhantomClipRectangle) {
  const auto path =
      test::shared_us_file("PlusDeviceSet_NwirePhantomFreehand_vtkVolumeReconstructorTest2.xml");
  if (path.empty() || !std::filesystem::exists(path)) GTEST_SKIP() << "shared data not found";
  const PlusConfig c = read_plus_config(path);
  ASSERT_TRUE(c.reconstruction);
  EXPECT_EQ(c.reconstruction->clip_origin, glm::ivec2(167, 62));
  EXPECT_EQ(c.reconstruction->clip_size, glm::ivec2(495, 488));
  EXPECT_FALSE(c.reconstruction->fill_holes);
  ASSERT_NE(c.transform("Phantom", "Reference"), nullptr);
}

std::string error_of(const std::string& xml) {
  try {
    parse_plus_config(xml, "test.xml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(PlusConfig, ErrorsNameTheLineAndTheAttribute) {
  EXPECT_NE(error_of("<PlusConfiguration><Oops></PlusConfiguration>").find("test.xml:1"),
            std::string::npos);
  EXPECT_NE(error_of("<Other/>").find("PlusConfiguration"), std::string::npos);
  const std::string bad_matrix =
      "<PlusConfiguration>\n<CoordinateDefinitions>\n"
      "<Transform From=\"Image\" To=\"Probe\" Matrix=\"1 0 0\"/>\n"
      "</CoordinateDefinitions></PlusConfiguration>";
  const std::string e = error_of(bad_matrix);
  EXPECT_NE(e.find("test.xml:3: Transform Matrix"), std::string::npos) << e;
  EXPECT_NE(e.find("16 numbers"), std::string::npos) << e;
  const std::string nan_matrix =
      "<PlusConfiguration><CoordinateDefinitions>"
      "<Transform From=\"Image\" To=\"Probe\" Matrix=\"1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 nan\"/>"
      "</CoordinateDefinitions></PlusConfiguration>";
  EXPECT_NE(error_of(nan_matrix).find("finite"), std::string::npos);
  EXPECT_NE(error_of("<PlusConfiguration>\n\n<VolumeReconstruction Interpolation=\"CUBIC\" "
                     "OutputSpacing=\"1 1 1\"/></PlusConfiguration>")
                .find("test.xml:3: VolumeReconstruction Interpolation"),
            std::string::npos);
  EXPECT_NE(error_of("<PlusConfiguration><VolumeReconstruction/></PlusConfiguration>")
                .find("OutputSpacing: is required"),
            std::string::npos);
  EXPECT_NE(error_of("<PlusConfiguration><VolumeReconstruction OutputSpacing=\"1 1 1\" "
                     "FillHoles=\"ON\"/></PlusConfiguration>")
                .find("no HoleFillingElement"),
            std::string::npos);
  EXPECT_NE(error_of("<PlusConfiguration><VolumeReconstruction OutputSpacing=\"1 0 1\"/>"
                     "</PlusConfiguration>")
                .find("positive"),
            std::string::npos);
}

}  // namespace
}  // namespace vista
