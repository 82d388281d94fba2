// RT Structure Set: the dicompyler ROIs read exactly and rasterised onto its CT slice.
#include "io/dicom/rt_structure_set.h"

#include <gtest/gtest.h>

#include "io/dicom/dicom_item.h"
#include "io/dicom/image_series.h"
#include "render/contour_raster.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

std::filesystem::path dicompyler() {
  return test::shared_data() / "rt/dicompyler";
}

double shoelace_area(const std::vector<glm::dvec3>& p) {
  double a = 0.0;
  for (size_t k = 0; k < p.size(); ++k) {
    const glm::dvec3 &u = p[k], &v = p[(k + 1) % p.size()];
    a += u.x * v.y - v.x * u.y;
  }
  return std::abs(0.5 * a);
}

class DicompylerStructures : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!std::filesystem::exists(dicompyler() / "rtss.dcm"))
      GTEST_SKIP() << "needs ../shared/data/rt/dicompyler (not found)";
    ss = read_rt_structure_set(DicomFile::open(dicompyler() / "rtss.dcm"));
  }
  RtStructureSet ss;
};

TEST_F(DicompylerStructures, TenRoisWithTheirNamesColoursAndContours) {
  ASSERT_EQ(ss.rois.size(), 10u);
  EXPECT_EQ(ss.rois[0].name, "BODY");
  bool heart = false;
  for (const Roi& r : ss.rois) heart = heart || r.name == "Heart";
  EXPECT_TRUE(heart);
  EXPECT_EQ(ss.frame_of_reference_uid, "2.16.840.1.113662.2.12.0.3057.1241703565.36");
  if (!test::have_program("dcmdump")) GTEST_SKIP() << "dcmdump (Debian's dcmtk) not installed";
  EXPECT_EQ(test::dcmdump_strings(dicompyler() / "rtss.dcm", "3006,0026").size(), 10u);
  // Every coordinate of every contour, in file order, as dcmdump reads them.
  const auto dumped = test::dcmdump_numbers(dicompyler() / "rtss.dcm", "3006,0050");
  std::vector<std::vector<double>> ours;
  // ROIContourSequence order may differ from StructureSetROISequence order; dcmdump follows
  // the file, so compare as the file orders the contours (by the ROI they refer to).
  // ReferencedROINumber appears in ROIContourSequence (one per ROIDisplayColor) and then in
  // RTROIObservationsSequence; the first ones are the contours' owners.
  auto refs = test::dcmdump_numbers(dicompyler() / "rtss.dcm", "3006,0084");
  const auto colours = test::dcmdump_numbers(dicompyler() / "rtss.dcm", "3006,002a");
  ASSERT_LE(colours.size(), refs.size());
  refs.resize(colours.size());
  for (const auto& ref : refs)
    for (const Roi& r : ss.rois)
      if (r.number == int(ref[0]))
        for (const RoiContour& c : r.contours) {
          std::vector<double> v;
          for (const glm::dvec3& p : c.points) v.insert(v.end(), {p.x, p.y, p.z});
          ours.push_back(v);
        }
  ASSERT_EQ(ours.size(), dumped.size());
  for (size_t i = 0; i < ours.size(); ++i) ASSERT_EQ(ours[i], dumped[i]) << "contour " << i;
  for (size_t k = 0; k < refs.size() && k < colours.size(); ++k)
    for (const Roi& r : ss.rois) {
      if (r.number != int(refs[k][0])) continue;
      EXPECT_EQ(glm::ivec3(r.color * 255.0f + 0.5f),
                glm::ivec3(glm::dvec3(colours[k][0], colours[k][1], colours[k][2])));
    }
}

TEST_F(DicompylerStructures, RasterisedOnTheCtSliceWhereTheyWereDrawn) {
  const ImageSeries ct =
      arrange_series({read_image_header(DicomFile::open(dicompyler() / "ct.0.dcm"))});
  EXPECT_EQ(ct.geometry.dims, glm::ivec3(512, 512, 1));
  EXPECT_EQ(ct.geometry.origin, glm::dvec3(-275, -524, 168.5593));
  EXPECT_NEAR(ct.geometry.spacing.x, 1.074219, 1e-12);
  EXPECT_EQ(ct.geometry.spacing.z, 3.0);  // SliceThickness, for a single slice
  const ScalarVolume hu = load_series_voxels(ct);

  LabelVolume labels;
  labels.geometry = ct.geometry;
  labels.bits.assign(size_t(ct.geometry.voxel_count()), 0u);
  int rois_on_slice = 0;
  for (size_t r = 0; r < ss.rois.size(); ++r) {
    std::vector<std::vector<glm::dvec3>> on_slice;
    double area = 0.0, perimeter = 0.0;
    for (const RoiContour& c : ss.rois[r].contours)
      if (std::abs(c.points[0].z - 168.5593) < 0.5) {
        on_slice.push_back(c.points);
        area += shoelace_area(c.points);
        for (size_t k = 0; k < c.points.size(); ++k)
          perimeter += glm::distance(c.points[k], c.points[(k + 1) % c.points.size()]);
      }
    if (on_slice.empty()) continue;
    ++rois_on_slice;
    const ContourRasterReport rep = rasterise_contours(on_slice, int(r), labels);
    EXPECT_EQ(rep.slices_filled, 1);
    // Voxel centres inside a polygon cover its area to within half a pixel along the edge
    // (these contours do not overlap themselves).
    const double pixel = ct.geometry.spacing.x * ct.geometry.spacing.y;
    EXPECT_NEAR(double(rep.voxels) * pixel, area, 0.5 * perimeter * ct.geometry.spacing.x + pixel)
        << ss.rois[r].name;
  }
  EXPECT_GE(rois_on_slice, 1);
  // The CT agrees with the body contour the planning system drew on it: tissue inside, air
  // outside.
  double inside_sum = 0.0, outside_sum = 0.0;
  size_t inside_n = 0, outside_n = 0;
  for (size_t n = 0; n < labels.bits.size(); ++n)
    if (labels.bits[n] & 1u)
      inside_sum += hu.at(int64_t(n)), ++inside_n;
    else
      outside_sum += hu.at(int64_t(n)), ++outside_n;
  ASSERT_GT(inside_n, 10000u);
  EXPECT_GT(inside_sum / double(inside_n), -300.0);
  EXPECT_LT(outside_sum / double(outside_n), -700.0);
}

}  // namespace
}  // namespace vista
