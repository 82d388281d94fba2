// PLUS sequence files from the PLUS toolkit's own sample data, checked against facts read off
// the files by an independent reader (Python's zlib and a text search): frame count and size,
// pixel sums, the first transform and timestamps, the INVALID status; and a write/read round trip.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numeric>

#include "io/data_directory.h"
#include "io/plus_sequence.h"
#include "tests/support/shared_sequences.h"

namespace vista {
namespace {

#define REQUIRE_FILE(p)                         \
  if (p.empty() || !std::filesystem::exists(p)) \
  GTEST_SKIP() << "shared data not found (../shared/data or $VISTA_DATA_DIR)"

TEST(PlusSequence, SpinePhantomFreehand) {
  const auto path = test::shared_us_file("SpinePhantomFreehand.igs.mha");
  REQUIRE_FILE(path);
  const PlusSequence s = read_plus_sequence(path);
  EXPECT_EQ(s.width, 820);
  EXPECT_EQ(s.height, 616);
  ASSERT_EQ(s.frames.size(), 21u);
  EXPECT_EQ(s.image_orientation, "MFA");
  const auto f0 = s.frame_pixels(0), f20 = s.frame_pixels(20);
  EXPECT_EQ(std::accumulate(f0.begin(), f0.end(), uint64_t(0)), 18036414u);
  EXPECT_EQ(std::accumulate(f20.begin(), f20.end(), uint64_t(0)), 17810681u);
  EXPECT_DOUBLE_EQ(s.frames[0].timestamp_s, 215.102186);
  EXPECT_DOUBLE_EQ(s.frames[1].timestamp_s, 215.190114);
  ASSERT_EQ(s.frames[0].transforms.count("ProbeToTracker"), 1u);
  const PlusTransform& t = s.frames[0].transforms.at("ProbeToTracker");
  EXPECT_TRUE(t.valid);
  EXPECT_DOUBLE_EQ(t.matrix[3][0], 172.641);  // row 0, column 3
  EXPECT_DOUBLE_EQ(t.matrix[3][1], -98.0022);
  EXPECT_DOUBLE_EQ(t.matrix[1][0], 0.951424);    // row 0, column 1
  EXPECT_EQ(s.frames[0].transforms.size(), 3u);  // Probe, Reference, Stylus
}

TEST(PlusSequence, InvalidTransformsAreKeptAndFlagged) {
  const auto path = test::shared_us_file("TransformInterpolationTest.igs.mha");
  REQUIRE_FILE(path);
  const PlusSequence s = read_plus_sequence(path);
  ASSERT_EQ(s.frames.size(), 500u);
  // ProbeToTracker has a status per frame (one INVALID); ReferenceToTracker has none, which
  // PLUS reads as OK.
  int invalid = 0, ok = 0;
  for (const PlusFrame& f : s.frames) (f.transforms.at("ProbeToTracker").valid ? ok : invalid)++;
  EXPECT_EQ(invalid, 1);
  EXPECT_EQ(ok, 499);
  for (const PlusFrame& f : s.frames) EXPECT_TRUE(f.transforms.at("ReferenceToTracker").valid);
}

TEST(PlusSequence, WriteThenReadIsIdentical) {
  PlusSequence s;
  s.width = 3;
  s.height = 2;
  s.image_orientation = "MF";
  s.pixels = {1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12};
  s.frames.resize(2);
  s.frames[0].timestamp_s = 1.25;
  s.frames[1].timestamp_s = 1.375;
  s.frames[1].image_valid = false;
  PlusTransform t;
  t.matrix[3][0] = 10.5;
  t.matrix[0][1] = 0.001;  // shear is kept as written
  s.frames[0].transforms["ProbeToTracker"] = t;
  t.valid = false;
  s.frames[1].transforms["ProbeToTracker"] = t;
  const auto path = std::filesystem::temp_directory_path() / "vista_plus_roundtrip.igs.mha";
  write_plus_sequence(path, s);
  const PlusSequence b = read_plus_sequence(path);
  std::filesystem::remove(path);
  EXPECT_EQ(b.pixels, s.pixels);
  EXPECT_EQ(b.image_orientation, "MF");
  ASSERT_EQ(b.frames.size(), 2u);
  EXPECT_DOUBLE_EQ(b.frames[1].timestamp_s, 1.375);
  EXPECT_FALSE(b.frames[1].image_valid);
  EXPECT_TRUE(b.frames[0].transforms.at("ProbeToTracker").valid);
  EXPECT_FALSE(b.frames[1].transforms.at("ProbeToTracker").valid);
  EXPECT_DOUBLE_EQ(b.frames[0].transforms.at("ProbeToTracker").matrix[3][0], 10.5);
  EXPECT_DOUBLE_EQ(b.frames[0].transforms.at("ProbeToTracker").matrix[0][1], 0.001);
}

}  // namespace
}  // namespace vista
