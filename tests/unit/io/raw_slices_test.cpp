// Raw slice stacks: the real CThead archive and synthetic byte-order round trips.
#include "io/raw_slices.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "io/data_directory.h"
#include "io/png_file.h"

namespace vista {
namespace {

std::filesystem::path temp_dir(const std::string& name) {
  auto d =
      std::filesystem::temp_directory_path() / ("vista_test_" + name + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d;
}

TEST(RawSlices, BigAndLittleEndianRoundTrip) {
  const auto dir = temp_dir("raw");
  for (bool big : {false, true}) {
    for (int n = 0; n < 3; ++n) {
      std::ofstream f(dir / ("s" + std::to_string(n + 5) + ".raw"), std::ios::binary);
      for (int i = 0; i < 4 * 2; ++i) {
        const uint16_t v = uint16_t(1000 * n + i * 3 + 1);
        const unsigned char b[2] = {big ? uint8_t(v >> 8) : uint8_t(v & 0xff),
                                    big ? uint8_t(v & 0xff) : uint8_t(v >> 8)};
        f.write(reinterpret_cast<const char*>(b), 2);
      }
    }
    RawSliceStack s;
    s.directory = dir;
    s.pattern = "s{}.raw";
    s.first = 5;
    s.count = 3;
    s.width = 4;
    s.height = 2;
    s.big_endian = big;
    const ScalarVolume v = read_raw_slices(s);
    EXPECT_EQ(v.geometry.dims, glm::ivec3(4, 2, 3));
    EXPECT_EQ(v.at(0), 1.0f);
    EXPECT_EQ(v.at(8 + 3), 1000.0f + 9 + 1);
    EXPECT_EQ(v.at(23), 2000.0f + 21 + 1);
  }
  std::filesystem::remove_all(dir);
}

// A stack s1.raw, s2.raw, ... in `dir` of `count` slices of width x height.
RawSliceStack numbered_stack(const std::filesystem::path& dir, int count, int width, int height) {
  RawSliceStack s;
  s.directory = dir;
  s.pattern = "s{}.raw";
  s.count = count;
  s.width = width;
  s.height = height;
  return s;
}

// The InputError reading `s` throws (a test failure if it reads).
InputError read_error(const RawSliceStack& s) {
  try {
    read_raw_slices(s);
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "read without an error";
  return InputError("", "");
}

TEST(RawSlices, MissingOrShortSliceNamesTheFile) {
  const auto dir = temp_dir("short");
  { std::ofstream(dir / "s1.raw", std::ios::binary) << std::string(16, 'x'); }
  { std::ofstream(dir / "s2.raw", std::ios::binary) << std::string(15, 'x'); }
  const RawSliceStack s = numbered_stack(dir, 3, 4, 2);
  const InputError short_slice = read_error(s);
  EXPECT_NE(short_slice.where().find("s2.raw"), std::string::npos) << short_slice.what();
  EXPECT_NE(std::string(short_slice.what()).find("15 bytes"), std::string::npos);
  { std::ofstream(dir / "s2.raw", std::ios::binary) << std::string(16, 'x'); }
  const InputError missing = read_error(s);
  EXPECT_NE(missing.where().find("s3.raw"), std::string::npos) << missing.what();
  std::filesystem::remove_all(dir);
}

// A stack declaring far more than memory holds, whose files are not there, is refused for the
// missing file before anything is allocated for it (allocating first would throw bad_alloc,
// not name the file).
TEST(RawSlices, AHugeStackWithMissingFilesIsRefusedBeforeItIsAllocated) {
  const auto dir = temp_dir("huge");
  RawSliceStack s = numbered_stack(dir, 100000, 100000, 100000);
  s.type = VoxelType::f32;
  const InputError e = read_error(s);
  EXPECT_NE(e.where().find("s1.raw"), std::string::npos) << e.what();
  std::filesystem::remove_all(dir);
}

// The real CT from UNC (Stanford archive), decoded against facts read off the files by an
// independent reader (Python's struct module): slice 50's range is 0..2846.
TEST(RawSlices, RealCtHead) {
  const auto data = find_data_directory(VISTA_SOURCE_DIR);
  if (!data || !std::filesystem::exists(*data / "ct/cthead/CThead.1"))
    GTEST_SKIP() << "shared data not found (../shared/data or $VISTA_DATA_DIR)";
  RawSliceStack s;
  s.directory = *data / "ct/cthead";
  s.pattern = "CThead.{}";
  s.count = 113;
  s.width = s.height = 256;
  s.big_endian = true;
  s.geometry.spacing = {1.0, 1.0, 2.0};
  const ScalarVolume v = read_raw_slices(s);
  EXPECT_EQ(v.geometry.dims, glm::ivec3(256, 256, 113));
  float lo = 1e9f, hi = -1e9f;
  for (int64_t i = 0; i < 65536; ++i) {
    lo = std::min(lo, v.at(49 * 65536 + i));
    hi = std::max(hi, v.at(49 * 65536 + i));
  }
  EXPECT_EQ(lo, 0.0f);
  EXPECT_EQ(hi, 2846.0f);
}

TEST(PngFile, RoundTripAndErrors) {
  RgbImage img(7, 5);
  for (size_t i = 0; i < img.rgb.size(); ++i) img.rgb[i] = uint8_t(i * 37);
  const auto path = temp_dir("png") / "x.png";
  write_png(path, img);
  const RgbImage back = read_png(path);
  EXPECT_EQ(back.width, 7);
  EXPECT_EQ(back.height, 5);
  EXPECT_EQ(back.rgb, img.rgb);
  { std::ofstream(path, std::ios::binary) << "not a png"; }
  EXPECT_THROW(read_png(path), InputError);
  EXPECT_THROW(write_png("/nonexistent/dir/x.png", img), InputError);
  std::filesystem::remove_all(path.parent_path());
}

// The fast setting is lossless too; a larger image, so the filter and level matter.
TEST(PngFile, FastCompressionRoundTrips) {
  RgbImage img(160, 90);
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      for (int c = 0; c < 3; ++c) img.at(x, y)[c] = uint8_t((x * (c + 1) + y * y) & 255);
  const auto path = temp_dir("png_fast") / "x.png";
  write_png(path, img, PngCompression::fast);
  EXPECT_EQ(read_png(path).rgb, img.rgb);
  std::filesystem::remove_all(path.parent_path());
}

// Bytes are buffered until the file closes: a full disk fails there, and must not pass as
// written (it did: the close was unchecked).
TEST(PngFile, AFullDiskIsAnError) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full on this machine";
  const RgbImage img(32, 24);
  EXPECT_THROW(write_png("/dev/full", img), InputError);
  EXPECT_THROW(write_png("/dev/full", img, PngCompression::fast), InputError);
}

}  // namespace
}  // namespace vista
