// MetaImage: PLUS sequence files with every frame and transform, plastimatch's images,
// a sidecar header over the raw CThead slices, and bad headers.
#include "io/metaimage.h"

#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "core/error.h"
#include "io/raw_slices.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

namespace fs = std::filesystem;

std::string header_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::string s(64 << 10, '\0');
  in.read(s.data(), std::streamsize(s.size()));
  s.resize(size_t(in.gcount()));
  return s.substr(0, s.find("ElementDataFile"));
}

MetaImage must_read(const fs::path& p) {
  if (!fs::exists(p)) throw std::runtime_error("missing " + p.string());
  return read_metaimage(p);
}

TEST(MetaImage, PlusSpineSequenceHasEveryFrameAndTransform) {
  const fs::path p = test::shared_data() / "us/SpinePhantomFreehand.igs.mha";
  if (!fs::exists(p)) GTEST_SKIP() << "needs ../shared/data/us";
  const MetaImage m = must_read(p);
  EXPECT_EQ(m.volume.geometry.dims, glm::ivec3(820, 616, 21));
  EXPECT_EQ(m.volume.type(), VoxelType::u8);
  ASSERT_EQ(m.header.frames.size(), 21u);
  // The transforms as the file's text states them, found independently with a regex.
  const std::string text = header_text(p);
  const std::regex re(R"(Seq_Frame(\d{4})_ProbeToTrackerTransform = ([^\n]*))");
  int checked = 0;
  for (auto it = std::sregex_iterator(text.begin(), text.end(), re); it != std::sregex_iterator();
       ++it, ++checked) {
    const int frame = std::stoi((*it)[1]);
    std::istringstream nums((*it)[2].str());
    double v[16];
    for (double& x : v) nums >> x;
    const glm::dmat4 T =
        parse_transform_field(m.header.frames.at(frame).at("ProbeToTrackerTransform"), "test");
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_EQ(T[c][r], v[r * 4 + c]);
    // A tracker's rotation is orthonormal; the translation sits in the last column.
    const glm::dmat3 R(T);
    const glm::dmat3 RtR = glm::transpose(R) * R;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) EXPECT_NEAR(RtR[a][b], a == b ? 1.0 : 0.0, 1e-3);
    EXPECT_EQ(glm::dvec4(T[0][3], T[1][3], T[2][3], T[3][3]), glm::dvec4(0, 0, 0, 1));
    EXPECT_EQ(m.header.frames.at(frame).at("ProbeToTrackerTransformStatus"), "OK");
  }
  EXPECT_EQ(checked, 21);
  // The pixels inflated from the zlib stream: a B-mode image is mostly dark, not empty.
  double sum = 0.0;
  for (size_t n = 0; n < m.volume.size(); ++n) sum += m.volume.at(int64_t(n));
  const double mean = sum / double(m.volume.size());
  EXPECT_GT(mean, 1.0);
  EXPECT_LT(mean, 128.0);
}

TEST(MetaImage, PlusInterpolationTestCountsInvalidTransforms) {
  const fs::path p = test::shared_data() / "us/TransformInterpolationTest.igs.mha";
  if (!fs::exists(p)) GTEST_SKIP() << "needs ../shared/data/us";
  const MetaImage m = must_read(p);
  const std::string text = header_text(p);
  const std::regex re(R"(Seq_Frame\d{4}_ProbeToTrackerTransformStatus = INVALID)");
  const auto expected =
      std::distance(std::sregex_iterator(text.begin(), text.end(), re), std::sregex_iterator());
  ASSERT_GT(expected, 0);
  long invalid = 0;
  for (const auto& [n, f] : m.header.frames)
    invalid += f.count("ProbeToTrackerTransformStatus") &&
               f.at("ProbeToTrackerTransformStatus") == "INVALID";
  EXPECT_EQ(invalid, expected);
  EXPECT_EQ(m.header.frames.size(), 500u);
  EXPECT_EQ(m.header.frames.at(0).at("Timestamp"), "1898165.100000");
}

TEST(MetaImage, SidecarHeaderReadsTheRawCtheadSlices) {
  const fs::path dir = test::shared_data() / "ct/cthead";
  if (!fs::exists(dir / "CThead.1")) GTEST_SKIP() << "needs ../shared/data/ct/cthead";
  test::TempDir tmp("sidecar");
  {
    std::ofstream h(tmp.path / "cthead.mhd");
    h << "ObjectType = Image\nNDims = 3\nDimSize = 256 256 113\nElementSpacing = 1 1 2\n"
         "ElementType = MET_USHORT\nBinaryDataByteOrderMSB = True\n"
         "ElementDataFile = "
      << (dir / "CThead.%d").string() << " 1 113 1\n";
  }
  const MetaImage m = read_metaimage(tmp.path / "cthead.mhd");
  RawSliceStack stack;
  stack.directory = dir;
  stack.pattern = "CThead.{}";
  stack.count = 113;
  stack.width = stack.height = 256;
  stack.big_endian = true;
  const ScalarVolume raw = read_raw_slices(stack);
  ASSERT_EQ(m.volume.size(), raw.size());
  for (size_t n = 0; n < raw.size(); n += 97)
    ASSERT_EQ(m.volume.at(int64_t(n)), raw.at(int64_t(n)));
  EXPECT_EQ(m.volume.geometry.spacing, glm::dvec3(1, 1, 2));
}

TEST(MetaImage, WrittenVolumesReadBackExactly) {
  test::TempDir dir("mha_write");
  ScalarVolume v;
  v.geometry.dims = {3, 4, 5};
  v.geometry.spacing = {0.5, 2, 3};
  v.geometry.origin = {-7, 8.25, 1e-3};
  v.geometry.direction = glm::dmat3(glm::dvec3(0, 1, 0), glm::dvec3(-1, 0, 0), glm::dvec3(0, 0, 1));
  std::vector<float> f(60);
  for (size_t n = 0; n < f.size(); ++n) f[n] = float(n) * 0.37f - 5.0f;
  v.voxels = f;
  for (bool compress : {false, true}) {
    write_metaimage(dir.path / "v.mha", v, compress);
    const MetaImage m = read_metaimage(dir.path / "v.mha");
    EXPECT_EQ(m.volume.geometry.dims, v.geometry.dims);
    EXPECT_EQ(m.volume.geometry.origin, v.geometry.origin);
    EXPECT_EQ(m.volume.geometry.spacing, v.geometry.spacing);
    EXPECT_EQ(m.volume.geometry.direction, v.geometry.direction);
    for (size_t n = 0; n < f.size(); ++n) ASSERT_EQ(m.volume.at(int64_t(n)), f[n]);
    EXPECT_EQ(m.header.compressed, compress);
  }
  if (test::have_program("plastimatch")) {
    // Another program's reader (ITK inside plastimatch) agrees about the placement: its
    // direction matrix, printed row by row, has our axis directions as its columns.
    const std::string out =
        test::run_program("plastimatch header '" + (dir.path / "v.mha").string() + "' 2>&1");
    EXPECT_NE(out.find("Origin = -7.0000 8.2500 0.0010"), std::string::npos) << out;
    EXPECT_NE(out.find("Spacing = 0.5000 2.0000 3.0000"), std::string::npos) << out;
    EXPECT_NE(
        out.find("Direction = 0.0000 -1.0000 0.0000 1.0000 0.0000 0.0000 0.0000 0.0000 1.0000"),
        std::string::npos)
        << out;
  }
}

TEST(MetaImage, RowsOfTransformMatrixAreTheAxisDirections) {
  // ITK writes TransformMatrix row by row, each row the patient direction of one axis.
  const std::string text =
      "NDims = 3\nDimSize = 2 2 2\nTransformMatrix = 0 1 0 -1 0 0 0 0 1\nOffset = 1 2 3\n"
      "ElementSpacing = 2 3 4\nElementType = MET_SHORT\nElementDataFile = LOCAL\n" +
      std::string(16, '\x01');
  const MetaImage m = parse_metaimage(
      std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), "", "t.mha");
  EXPECT_EQ(m.volume.geometry.direction[0], glm::dvec3(0, 1, 0));
  EXPECT_EQ(m.volume.geometry.direction[1], glm::dvec3(-1, 0, 0));
  EXPECT_EQ(m.volume.geometry.patient_from_index({1, 0, 0}), glm::dvec3(1, 4, 3));
  EXPECT_EQ(m.volume.at(0), 257.0f);  // little-endian 0x0101
}

std::string error_of(const std::string& text) {
  try {
    parse_metaimage(std::span(reinterpret_cast<const uint8_t*>(text.data()), text.size()), "",
                    "bad.mha");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(MetaImage, BadHeadersAreRefusedWithTheLineAndField) {
  const std::string ok_head = "NDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n";
  EXPECT_NE(
      error_of(ok_head + "ElementDataFile = LOCAL\n" + std::string(10, 'x')).find("64 samples"),
      std::string::npos);  // truncated data
  EXPECT_NE(error_of("NDims = 3\nDimSize = 4 4\nElementType = MET_UCHAR\nElementDataFile = LOCAL\n")
                .find("DimSize"),
            std::string::npos);
  EXPECT_NE(error_of("NDims = 3\nDimSize = 4 4 x\nElementDataFile = LOCAL\n").find("bad.mha:2"),
            std::string::npos);
  EXPECT_NE(error_of(ok_head).find("ElementDataFile"), std::string::npos);
  EXPECT_NE(error_of("NDims = 3\nDimSize = 100000 100000 100000\nElementType = MET_FLOAT\n"
                     "ElementDataFile = LOCAL\n")
                .find("MiB"),
            std::string::npos);  // absurd size, refused before allocating
  // A few compressed bytes claiming a gigabyte: refused before inflating.
  EXPECT_NE(error_of("NDims = 3\nDimSize = 1024 1024 1024\nElementType = MET_UCHAR\n"
                     "CompressedData = True\nElementDataFile = LOCAL\nabc")
                .find("cannot hold"),
            std::string::npos);
  EXPECT_NE(error_of("NDims = 3\nDimSize = 2 2 2\nElementType = MET_FLOAT\n"
                     "ElementDataFile = LOCAL\n" +
                     std::string("\x00\x00\xc0\x7f", 4) + std::string(28, '\0'))
                .find("not a finite number"),
            std::string::npos);  // a NaN voxel
  EXPECT_NE(error_of(ok_head + "ElementDataFile = x.%s 1 3\n").find("%d"), std::string::npos);
}

}  // namespace
}  // namespace vista
