// Image series arrangement from slice headers: order along the normal, spacing, tilt, and
// the series that cannot be one volume.
#include "io/dicom/image_series.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"

namespace vista {
namespace {

ImageSliceHeader slice(const glm::dvec3& position, const std::string& name) {
  ImageSliceHeader h;
  h.path = name;
  h.series_uid = "1.2.3";
  h.frame_of_reference_uid = "9.9";
  h.modality = "CT";
  h.position = position;
  h.rows = 4;
  h.columns = 5;
  h.row_spacing = 0.8;
  h.column_spacing = 0.7;
  h.bits_allocated = h.bits_stored = 16;
  return h;
}

std::string error_of(std::vector<ImageSliceHeader> h) {
  try {
    arrange_series(std::move(h));
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(ImageSeries, SortedAlongTheNormalWhateverTheFileOrder) {
  // Feet-first: positions run down in z; files listed in a scrambled order.
  std::vector<ImageSliceHeader> h = {slice({0, 0, -5}, "c"), slice({0, 0, 5}, "a"),
                                     slice({0, 0, 0}, "b"), slice({0, 0, -10}, "d")};
  h[0].instance_number = 1;  // instance numbers that contradict the positions
  const ImageSeries s = arrange_series(h);
  EXPECT_EQ(s.slices.front().path, "d");
  EXPECT_EQ(s.slices.back().path, "a");
  EXPECT_EQ(s.geometry.origin, glm::dvec3(0, 0, -10));
  EXPECT_EQ(s.geometry.spacing, glm::dvec3(0.7, 0.8, 5.0));
  EXPECT_EQ(s.geometry.dims, glm::ivec3(5, 4, 4));
  EXPECT_FALSE(s.oblique || s.sheared || s.uneven);
}

TEST(ImageSeries, ObliqueOrientationIsKeptAsTheGridsDirection) {
  const double c = std::cos(0.3), sn = std::sin(0.3);
  std::vector<ImageSliceHeader> h;
  for (int k = 0; k < 3; ++k) {
    auto s = slice({0, 0, 0}, std::to_string(k));
    s.row_direction = {c, sn, 0};
    s.column_direction = {0, 0, -1};  // a coronal-ish oblique image
    s.position = glm::cross(s.row_direction, s.column_direction) * (2.5 * k);
    h.push_back(s);
  }
  const ImageSeries s = arrange_series(h);
  EXPECT_TRUE(s.oblique);
  EXPECT_NEAR(
      glm::length(s.geometry.direction[2] - glm::cross(h[0].row_direction, h[0].column_direction)),
      0.0, 1e-12);
  EXPECT_NEAR(s.geometry.spacing.z, 2.5, 1e-12);
  EXPECT_NO_THROW(s.geometry.validate("test"));
}

TEST(ImageSeries, GantryTiltIsReportedAndKeptAsAShear) {
  // A 15 degree gantry tilt: the image plane is tilted, but the table (and so each slice)
  // steps 3 mm straight along z, off the planes' normal.
  const double tilt = 15.0 * M_PI / 180.0;
  std::vector<ImageSliceHeader> h;
  for (int k = 0; k < 4; ++k) {
    auto s = slice({0, 0, 3.0 * k}, std::to_string(k));
    s.column_direction = {0, std::cos(tilt), -std::sin(tilt)};
    s.gantry_tilt_deg = 15.0;
    h.push_back(s);
  }
  const ImageSeries s = arrange_series(h);
  EXPECT_TRUE(s.sheared);
  EXPECT_EQ(s.gantry_tilt_deg, 15.0);
  ASSERT_GE(s.notes.size(), 2u);
  // Every slice lands where its header says.
  for (int k = 0; k < 4; ++k)
    EXPECT_NEAR(glm::distance(s.geometry.patient_from_index({0, 0, k}), h[size_t(k)].position), 0.0,
                1e-9);
  EXPECT_NEAR(glm::distance(s.geometry.patient_from_index({0, 2, 1}),
                            h[1].position + 2.0 * 0.8 * h[1].column_direction),
              0.0, 1e-9);
}

TEST(ImageSeries, UnevenGapsAreRefusedOrResampledAtTheSmallestGap) {
  std::vector<ImageSliceHeader> h = {slice({0, 0, 0}, "a"), slice({0, 0, 2}, "b"),
                                     slice({0, 0, 6}, "c")};
  EXPECT_NE(error_of(h).find("uneven: 2 mm to 4 mm"), std::string::npos) << error_of(h);
  const ImageSeries s = arrange_series(h, UnevenSpacing::resample);
  EXPECT_TRUE(s.uneven);
  EXPECT_EQ(s.geometry.dims.z, 4);
  EXPECT_EQ(s.geometry.spacing.z, 2.0);
  // Rounding in the last decimals of the positions is not unevenness.
  h[2].position.z = 4.0004;
  EXPECT_NO_THROW(arrange_series(h));
}

TEST(ImageSeries, WhatCannotBeOneVolumeIsRefusedNamingTheFile) {
  std::vector<ImageSliceHeader> h = {slice({0, 0, 0}, "a.dcm"), slice({0, 0, 1}, "b.dcm")};
  auto other_series = h;
  other_series[1].series_uid = "7.7";
  EXPECT_NE(error_of(other_series).find("b.dcm: belongs to series 7.7"), std::string::npos);
  auto duplicate = h;
  duplicate[1].position = duplicate[0].position;
  EXPECT_NE(error_of(duplicate).find("same position"), std::string::npos);
  auto turned = h;
  turned[1].row_direction = {0, 1, 0};
  turned[1].column_direction = {1, 0, 0};
  EXPECT_NE(error_of(turned).find("b.dcm: (0020,0037) ImageOrientationPatient"), std::string::npos);
  auto resized = h;
  resized[1].rows = 8;
  EXPECT_NE(error_of(resized).find("b.dcm: (0028,0010) Rows"), std::string::npos);
  auto respaced = h;
  respaced[1].row_spacing = 0.9;
  EXPECT_NE(error_of(respaced).find("PixelSpacing"), std::string::npos);
  auto off_line = h;
  off_line.push_back(slice({4, 0, 2}, "c.dcm"));
  off_line.push_back(slice({0, 0, 3}, "d.dcm"));
  EXPECT_NE(error_of(off_line).find("c.dcm"), std::string::npos) << error_of(off_line);
  auto huge = h;
  huge[0].rows = huge[1].rows = 65535;
  huge[0].columns = huge[1].columns = 65535;
  EXPECT_NE(error_of(huge).find("MiB"), std::string::npos);
}

TEST(ImageSeries, PixelsDecodeBySignBitsAndRescale) {
  // 12 bits stored in 16, signed: 0x0FFF is -1; the unused high bits are ignored.
  const uint8_t b[6] = {0xff, 0x0f, 0x00, 0x08, 0x34, 0xf2};
  float out[3];
  decode_pixels(b, 3, 16, 12, true, 2.0, -1024.0, out);
  EXPECT_EQ(out[0], -1.0f * 2 - 1024);
  EXPECT_EQ(out[1], -2048.0f * 2 - 1024);
  EXPECT_EQ(out[2], float(0x234) * 2 - 1024);
  const uint8_t u[4] = {0x01, 0x00, 0x00, 0x80};
  decode_pixels(u, 1, 32, 32, false, 1.0, 0.0, out);
  EXPECT_EQ(out[0], 2147483649.0f);
}

}  // namespace
}  // namespace vista
