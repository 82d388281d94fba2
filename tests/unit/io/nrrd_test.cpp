// NRRD: plastimatch's gzip NRRD equals its MetaImage; raw data, RAS to LPS, and bad headers.
#include "io/nrrd.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/metaimage.h"
#include "tests/support/dicom_tools.h"

namespace vista {
namespace {

std::span<const uint8_t> bytes_of(const std::string& s) {
  return {reinterpret_cast<const uint8_t*>(s.data()), s.size()};
}

TEST(Nrrd, PlastimatchsGzipNrrdEqualsItsMetaImage) {
  if (!test::have_program("plastimatch")) GTEST_SKIP() << "plastimatch not installed";
  for (const std::string dc : {"identity", "rotated-2"}) {
    test::TempDir dir("nrrd_" + dc);
    const std::string cmd = "cd '" + dir.path.string() +
                            "' && plastimatch synth --pattern sphere --dim '20 18 16' "
                            "--spacing '2 3 4' --origin '-10 5 30' --output-type short "
                            "--direction-cosines " +
                            dc +
                            " --output a.mha > log 2>&1 && "
                            "plastimatch convert --input a.mha --output-img a.nrrd >> log 2>&1";
    ASSERT_EQ(std::system(cmd.c_str()), 0);
    const MetaImage m = read_metaimage(dir.path / "a.mha");
    const Nrrd n = read_nrrd(dir.path / "a.nrrd");
    EXPECT_EQ(n.header.encoding, "gzip");
    const GridGeometry &a = m.volume.geometry, &b = n.volume.geometry;
    EXPECT_EQ(a.dims, b.dims);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.spacing[k], b.spacing[k], 1e-6);
      EXPECT_NEAR(a.origin[k], b.origin[k], 1e-6);
      for (int r = 0; r < 3; ++r) EXPECT_NEAR(a.direction[k][r], b.direction[k][r], 1e-6);
    }
    ASSERT_EQ(m.volume.size(), n.volume.size());
    for (size_t v = 0; v < m.volume.size(); ++v)
      ASSERT_EQ(m.volume.at(int64_t(v)), n.volume.at(int64_t(v)));
  }
}

TEST(Nrrd, RawBigEndianInRasSpaceBecomesLps) {
  std::string s =
      "NRRD0004\n# made by hand\ntype: ushort\ndimension: 3\nspace: right-anterior-superior\n"
      "sizes: 2 1 2\nspace directions: (2,0,0) (0,3,0) (0,0,4)\nendian: big\nencoding: raw\n"
      "space origin: (10,20,30)\nmeta:=value\n\n";
  s += std::string("\x01\x02\x00\x03\x00\x00\xff\xff", 8);
  const Nrrd n = parse_nrrd(bytes_of(s), "", "hand.nrrd");
  EXPECT_EQ(n.volume.geometry.origin, glm::dvec3(-10, -20, 30));
  EXPECT_EQ(n.volume.geometry.direction[0], glm::dvec3(-1, 0, 0));
  EXPECT_EQ(n.volume.geometry.spacing, glm::dvec3(2, 3, 4));
  EXPECT_EQ(n.volume.at(0), 258.0f);
  EXPECT_EQ(n.volume.at(1), 3.0f);
  EXPECT_EQ(n.volume.at(3), 65535.0f);
  EXPECT_EQ(n.header.fields.back().first, "meta");
}

std::string error_of(const std::string& s) {
  try {
    parse_nrrd(bytes_of(s), "", "bad.nrrd");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(accepted)";
}

TEST(Nrrd, BadHeadersAreRefusedWithTheLineAndField) {
  EXPECT_NE(error_of("P5\n").find("magic"), std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: short\ndimension: 3\nsizes: 2 2\n\n").find("sizes"),
            std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: quaternion\n\n").find("bad.nrrd:2"), std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: float\ndimension: 3\nsizes: 4000 4000 4000\n\n").find("MiB"),
            std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: bzip2\n\n")
                .find("bzip2"),
            std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\n\nabc").find("8 samples"),
            std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\nencoding: gzip\n\nabc")
                .find("corrupt"),
            std::string::npos);
  EXPECT_NE(error_of("NRRD0004\ntype: uchar\ndimension: 3\nsizes: 2 2 2\n"
                     "space directions: (1,0) (0,1,0) (0,0,1)\n\n12345678")
                .find("3 components"),
            std::string::npos);
}

}  // namespace
}  // namespace vista
