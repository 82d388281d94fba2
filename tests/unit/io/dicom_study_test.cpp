// A complete DICOM-RT study written by plastimatch at test time (CT series, RTSTRUCT, RTDOSE,
// plus its own MetaImage copies): loaded, registered, and compared voxel by voxel.
#include "io/dicom/dicom_study.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <map>
#include <random>

#include "core/error.h"
#include "io/dicom/dicom_item.h"
#include "io/dicom/rt_dose.h"
#include "io/metaimage.h"
#include "render/contour_raster.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

namespace fs = std::filesystem;

// plastimatch synth --pattern lung: a body, lungs and a tumour, with a dose box around the
// tumour; the same study also as MetaImage files (CT, structure bits, dose).
struct SynthStudy {
  test::TempDir dir;
  fs::path dicom;
  explicit SynthStudy(const std::string& name, const std::string& extra = "")
      : dir(name), dicom(dir.path / "dicom") {
    const std::string cmd =
        "cd '" + dir.path.string() +
        "' && plastimatch synth --pattern lung --dim '56 48 30' --spacing '9 10 6' "
        "--origin '-250 -240 -87' --lung-tumor-pos '10 0 20' --dose-center '10 0 20' "
        "--dose-size '40 40 40' --output-type short --output-dicom dicom --output ct.mha "
        "--output-ss-img ss.mha --output-ss-list ss.txt --output-dose-img dose.mha " +
        extra + " > synth.log 2>&1";
    ok = std::system(cmd.c_str()) == 0;
  }
  bool ok = false;
  fs::path file_starting(const std::string& prefix) const {
    for (const auto& e : fs::directory_iterator(dicom))
      if (e.path().filename().string().rfind(prefix, 0) == 0) return e.path();
    return {};
  }
};

#define NEED_PLASTIMATCH()                \
  if (!test::have_program("plastimatch")) \
  GTEST_SKIP() << "plastimatch (Debian's plastimatch) not installed: scripts/setup.sh"

void expect_same_placement(const GridGeometry& a, const GridGeometry& b, double tol) {
  EXPECT_EQ(a.dims, b.dims);
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(a.spacing[k], b.spacing[k], tol);
    EXPECT_NEAR(a.origin[k], b.origin[k], tol);
    for (int r = 0; r < 3; ++r) EXPECT_NEAR(a.direction[k][r], b.direction[k][r], tol);
  }
}

void study_agrees_with_plastimatchs_own_images(const SynthStudy& s, bool axial) {
  const DicomStudy study = scan_dicom(s.dicom);
  ASSERT_EQ(study.series.size(), 1u);
  ASSERT_EQ(study.structure_sets.size(), 1u);
  ASSERT_EQ(study.doses.size(), 1u);
  EXPECT_TRUE(study.problems.empty()) << study.problems[0];
  EXPECT_TRUE(study.skipped.empty()) << study.skipped[0];
  const ImageSeries& ct = *study.primary_series();
  EXPECT_EQ(ct.slices.size(), 30u);

  // CT: the same placement and the same Hounsfield units as plastimatch's MetaImage.
  const MetaImage ct_mha = read_metaimage(s.dir.path / "ct.mha");
  expect_same_placement(ct.geometry, ct_mha.volume.geometry, 1e-5);
  const ScalarVolume hu = load_series_voxels(ct);
  ASSERT_EQ(hu.size(), ct_mha.volume.size());
  size_t differ = 0;
  for (size_t n = 0; n < hu.size(); ++n)
    differ += hu.at(int64_t(n)) != ct_mha.volume.at(int64_t(n));
  EXPECT_EQ(differ, 0u);

  // Dose: on the CT's grid, equal to plastimatch's float dose to within the stored precision.
  const RtDose dose = read_rt_dose(DicomFile::open(study.doses[0].path));
  EXPECT_EQ(dose.units, "GY");
  EXPECT_EQ(dose.frame_of_reference_uid, ct.frame_of_reference_uid);
  const MetaImage dose_mha = read_metaimage(s.dir.path / "dose.mha");
  expect_same_placement(dose.dose.geometry, dose_mha.volume.geometry, 1e-4);
  float max_err = 0.0f, peak = -1.0f;
  for (size_t n = 0; n < dose.dose.size(); ++n) {
    max_err =
        std::max(max_err, std::abs(dose.dose.at(int64_t(n)) - dose_mha.volume.at(int64_t(n))));
    peak = std::max(peak, dose.dose.at(int64_t(n)));
  }
  // DoseGridScaling is a decimal string of about 6 digits: relative error 1e-5 at most.
  EXPECT_LE(max_err, 1e-5f * peak + float(dose.grid_scaling));
  // The high-dose region lies where plastimatch put it: the centroid of the voxels at 99 % of
  // the maximum, in patient space, from its float image and from the DICOM grid.
  auto high_dose_centroid = [](const ScalarVolume& v) {
    float top = 0.0f;
    for (size_t n = 0; n < v.size(); ++n) top = std::max(top, v.at(int64_t(n)));
    glm::dvec3 sum(0.0);
    size_t count = 0;
    const glm::ivec3 d = v.geometry.dims;
    for (size_t n = 0; n < v.size(); ++n)
      if (v.at(int64_t(n)) >= 0.99f * top) {
        const glm::ivec3 ijk(int(n % size_t(d.x)), int(n / size_t(d.x) % size_t(d.y)),
                             int(n / size_t(d.x * d.y)));
        sum += v.geometry.patient_from_index(glm::dvec3(ijk));
        ++count;
      }
    return sum / double(count);
  };
  EXPECT_LT(glm::distance(high_dose_centroid(dose.dose), high_dose_centroid(dose_mha.volume)), 0.5);
  EXPECT_NEAR(peak, 15.0f, 0.01f);  // plastimatch's dose plateau

  // Structures: each ROI rasterised onto the CT grid overlaps plastimatch's own voxelisation.
  // plastimatch 1.9.4 writes the contours of a rotated grid as if it were not rotated (its
  // own structure image and its contours disagree there), so only axial grids compare.
  if (!axial) return;
  // plastimatch's structure image: bit r of each voxel's bytes (several uchar channels).
  const std::vector<uint8_t> ss_bytes = read_whole_file(s.dir.path / "ss.mha", 1u << 30);
  const MetaImageHeader ss_header = parse_metaimage_header(ss_bytes, "ss.mha");
  ASSERT_EQ(ss_header.type, SampleType::u8);
  const size_t channels = size_t(ss_header.channels);
  auto ss_bit = [&](size_t voxel, size_t r) {
    return (ss_bytes[ss_header.data_offset + voxel * channels + r / 8] >> (r % 8)) & 1u;
  };
  const RtStructureSet& rtss = study.structure_sets[0].second;
  // ss.txt: "bit|r g b|name" per structure. (The grid is wider than plastimatch's body: a
  // region touching the grid's edge loses its outer contour in plastimatch's export.)
  std::map<std::string, size_t> bit_of;
  {
    std::ifstream list(s.dir.path / "ss.txt");
    std::string line;
    while (std::getline(list, line))
      bit_of[line.substr(line.rfind('|') + 1)] = size_t(std::stoi(line.substr(0, line.find('|'))));
  }
  ASSERT_EQ(rtss.rois.size(), 3u);
  LabelVolume labels;
  labels.geometry = ct.geometry;
  labels.bits.assign(size_t(ct.geometry.voxel_count()), 0u);
  for (size_t r = 0; r < rtss.rois.size(); ++r) {
    std::vector<std::vector<glm::dvec3>> contours;
    for (const RoiContour& c : rtss.rois[r].contours) contours.push_back(c.points);
    const ContourRasterReport rep = rasterise_contours(contours, int(r), labels);
    size_t ours = 0, theirs = 0, both = 0;
    for (size_t n = 0; n < labels.bits.size(); ++n) {
      const bool a = (labels.bits[n] >> r) & 1u;
      const bool b = ss_bit(n, bit_of.at(rtss.rois[r].name));
      ours += a, theirs += b, both += a && b;
    }
    const double dice = 2.0 * double(both) / double(ours + theirs);
    EXPECT_GT(dice, 0.9) << rtss.rois[r].name << ": " << ours << " vs " << theirs;
    EXPECT_GT(rep.voxels, 0u);
  }
}

TEST(DicomStudy, AxialPlastimatchStudyAgreesWithItsOwnImages) {
  NEED_PLASTIMATCH();
  SynthStudy s("axial");
  ASSERT_TRUE(s.ok);
  study_agrees_with_plastimatchs_own_images(s, true);
}

TEST(DicomStudy, ObliqueStudyKeepsItsOrientation) {
  NEED_PLASTIMATCH();
  SynthStudy s("oblique", "--direction-cosines rotated-1");
  ASSERT_TRUE(s.ok);
  study_agrees_with_plastimatchs_own_images(s, false);
  const DicomStudy study = scan_dicom(s.dicom);
  EXPECT_TRUE(study.primary_series()->oblique);
}

TEST(DicomStudy, SortedByPositionNotByFileNameOrInstanceNumber) {
  NEED_PLASTIMATCH();
  if (!test::have_program("dcmodify")) GTEST_SKIP() << "dcmodify (Debian's dcmtk) not installed";
  SynthStudy s("shuffled");
  ASSERT_TRUE(s.ok);
  const ScalarVolume before = load_series_voxels(*scan_dicom(s.dicom).primary_series());
  // New names in a random order and instance numbers that contradict the positions.
  std::vector<fs::path> images;
  for (const auto& e : fs::directory_iterator(s.dicom))
    if (e.path().filename().string().rfind("image", 0) == 0) images.push_back(e.path());
  std::mt19937 rng(7);
  std::shuffle(images.begin(), images.end(), rng);
  for (size_t n = 0; n < images.size(); ++n) {
    const fs::path renamed = s.dicom / ("x" + std::to_string(n) + ".dcm");
    fs::rename(images[n], renamed);
    ASSERT_EQ(std::system(("dcmodify -nb -m '(0020,0013)=" + std::to_string(images.size() - n) +
                           "' '" + renamed.string() + "' > /dev/null 2>&1")
                              .c_str()),
              0);
  }
  const ScalarVolume after = load_series_voxels(*scan_dicom(s.dicom).primary_series());
  ASSERT_EQ(after.size(), before.size());
  size_t differ = 0;
  for (size_t n = 0; n < after.size(); ++n) differ += after.at(int64_t(n)) != before.at(int64_t(n));
  EXPECT_EQ(differ, 0u);
}

TEST(DicomStudy, MissingSliceIsRefusedOrResampled) {
  NEED_PLASTIMATCH();
  SynthStudy s("gap");
  ASSERT_TRUE(s.ok);
  const ScalarVolume full = load_series_voxels(*scan_dicom(s.dicom).primary_series());
  fs::remove(s.file_starting("image0010"));
  try {
    scan_dicom(s.dicom);
    FAIL() << "a series with a missing slice was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("uneven"), std::string::npos) << e.what();
  }
  StudyOptions resample;
  resample.uneven = UnevenSpacing::resample;
  const DicomStudy study = scan_dicom(s.dicom, resample);
  const ImageSeries& ct = *study.primary_series();
  EXPECT_TRUE(ct.uneven);
  EXPECT_EQ(ct.geometry.dims.z, 30);
  EXPECT_DOUBLE_EQ(ct.geometry.spacing.z, 6.0);
  const ScalarVolume v = load_series_voxels(ct);
  // The lost slice is the mean of its neighbours; the others are as acquired.
  const size_t plane = size_t(ct.geometry.dims.x * ct.geometry.dims.y);
  for (size_t n = 0; n < plane; ++n) {
    EXPECT_EQ(v.at(int64_t(9 * plane + n)), full.at(int64_t(9 * plane + n)));
    EXPECT_FLOAT_EQ(v.at(int64_t(10 * plane + n)),
                    0.5f * (full.at(int64_t(9 * plane + n)) + full.at(int64_t(11 * plane + n))));
  }
}

TEST(DicomStudy, SeveralSeriesAreToldApartAndMismatchesReported) {
  NEED_PLASTIMATCH();
  if (!test::have_program("dcmodify")) GTEST_SKIP() << "dcmodify (Debian's dcmtk) not installed";
  SynthStudy a("two_a"), b("two_b", "--dim '20 20 10'");
  ASSERT_TRUE(a.ok && b.ok);
  for (const auto& e : fs::directory_iterator(b.dicom))
    if (e.path().filename().string().rfind("image", 0) == 0)
      fs::copy_file(e.path(), a.dicom / ("b_" + e.path().filename().string()));
  // The structure set now claims another frame of reference.
  const fs::path rtss = a.file_starting("rtss");
  ASSERT_EQ(std::system(("dcmodify -nb -m '(3006,0010)[0].(0020,0052)=1.2.3.4' '" + rtss.string() +
                         "' > /dev/null 2>&1")
                            .c_str()),
            0);
  const DicomStudy study = scan_dicom(a.dicom);
  ASSERT_EQ(study.series.size(), 2u);
  EXPECT_EQ(study.primary_series()->slices.size(), 30u);  // the one the contours were drawn on
  ASSERT_FALSE(study.notes.empty());
  EXPECT_NE(study.notes[0].find("several image series"), std::string::npos);
  bool reported = false;
  for (const std::string& p : study.problems)
    reported =
        reported || (p.find("rtss") != std::string::npos && p.find("1.2.3.4") != std::string::npos);
  EXPECT_TRUE(reported);
}

TEST(DicomStudy, BadFilesGetErrorsNamingFileAndAttribute) {
  NEED_PLASTIMATCH();
  if (!test::have_program("dcmodify")) GTEST_SKIP() << "dcmodify (Debian's dcmtk) not installed";
  SynthStudy s("bad");
  ASSERT_TRUE(s.ok);
  const DicomStudy good = scan_dicom(s.dicom);
  const ScalarVolume ct = load_series_voxels(*good.primary_series());

  auto message = [](auto&& f) -> std::string {
    try {
      f();
    } catch (const InputError& e) {
      return e.what();
    }
    return "(no error)";
  };
  // A truncated dose file.
  const fs::path dose = s.file_starting("dose");
  const fs::path cut = s.dir.path / "cut_dose.dcm";
  fs::copy_file(dose, cut);
  fs::resize_file(cut, fs::file_size(dose) / 2);
  std::string m = message([&] { read_rt_dose(DicomFile::open(cut)); });
  EXPECT_NE(m.find("cut_dose.dcm"), std::string::npos) << m;

  // A header claiming a million frames.
  const fs::path huge = s.dir.path / "huge_dose.dcm";
  fs::copy_file(dose, huge);
  ASSERT_EQ(
      std::system(("dcmodify -nb -m '(0028,0008)=1000000' '" + huge.string() + "' > /dev/null 2>&1")
                      .c_str()),
      0);
  m = message([&] { read_rt_dose(DicomFile::open(huge)); });
  EXPECT_NE(m.find("huge_dose.dcm"), std::string::npos) << m;
  // Refused from the header, before any pixel memory is taken.
  EXPECT_TRUE(m.find("NumberOfFrames") != std::string::npos ||
              m.find("GridFrameOffsetVector") != std::string::npos)
      << m;

  // A missing mandatory attribute, and a file that is not DICOM at all.
  const fs::path slice = s.file_starting("image0003");
  ASSERT_EQ(
      std::system(
          ("dcmodify -nb -e '(0020,0032)' '" + slice.string() + "' > /dev/null 2>&1").c_str()),
      0);
  { std::ofstream(s.dicom / "notes.txt") << "not an image\n"; }
  const DicomStudy bad = scan_dicom(s.dicom, {UnevenSpacing::resample, ""});
  bool named = false, text = false;
  for (const std::string& k : bad.skipped) {
    named = named || (k.find("image0003") != std::string::npos &&
                      k.find("ImagePositionPatient") != std::string::npos);
    text = text || k.find("notes.txt") != std::string::npos;
  }
  EXPECT_TRUE(named && text);
  // What was loaded before is untouched.
  EXPECT_EQ(ct.size(), size_t(56 * 48 * 30));
  EXPECT_EQ(good.primary_series()->slices.size(), 30u);
}

}  // namespace
}  // namespace vista
