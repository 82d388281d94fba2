// YUV4MPEG2: frames written come back within the rounding of 8-bit BT.601, headers other
// programs write parse, and malformed files fail with the byte offset.
#include "io/y4m_video.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <random>

#include "core/error.h"

namespace vista {
namespace {

std::vector<uint8_t> bytes_of(const std::string& s) {
  return {s.begin(), s.end()};
}

TEST(Y4m, PrimariesConvertToTheirBt601StudioValues) {
  uint8_t y, cb, cr;
  const uint8_t white[3] = {255, 255, 255}, black[3] = {0, 0, 0}, red[3] = {255, 0, 0};
  rgb_to_ycbcr(white, &y, &cb, &cr);
  EXPECT_EQ(y, 235);
  EXPECT_EQ(cb, 128);
  EXPECT_EQ(cr, 128);
  rgb_to_ycbcr(black, &y, &cb, &cr);
  EXPECT_EQ(y, 16);
  rgb_to_ycbcr(red, &y, &cb, &cr);  // ITU-R BT.601: red is Y 81, Cb 90, Cr 240
  EXPECT_EQ(y, 81);
  EXPECT_EQ(cb, 90);
  EXPECT_EQ(cr, 240);
}

TEST(Y4m, WrittenFramesReadBackWithinRounding) {
  const auto path = std::filesystem::temp_directory_path() / "vista_y4m_test.y4m";
  std::mt19937 rng(3);
  std::vector<RgbImage> frames;
  {
    Y4mWriter w(path, 17, 9, 25);
    for (int f = 0; f < 3; ++f) {
      RgbImage img(17, 9);
      for (auto& b : img.rgb) b = uint8_t(rng() % 256);
      w.write(img);
      frames.push_back(img);
    }
    EXPECT_EQ(w.frames(), 3);
    EXPECT_THROW(w.write(RgbImage(16, 9)), InputError);
  }
  const Y4mVideo v = read_y4m(path);
  EXPECT_EQ(v.width, 17);
  EXPECT_EQ(v.height, 9);
  EXPECT_EQ(v.fps_num, 25);
  EXPECT_EQ(v.chroma, "444");
  ASSERT_EQ(v.frames.size(), 3u);
  int worst = 0;
  for (size_t f = 0; f < 3; ++f)
    for (size_t i = 0; i < frames[f].rgb.size(); ++i)
      worst = std::max(worst, std::abs(int(frames[f].rgb[i]) - int(v.frames[f].rgb[i])));
  // Studio range keeps 220 of 256 luma steps: a round trip is off by at most a few levels
  // (saturated colours outside the YCbCr gamut clip more).
  EXPECT_LE(worst, 6);
  std::filesystem::remove(path);
}

TEST(Y4m, Reads420AsFfmpegWritesIt) {
  // ffmpeg -pix_fmt yuv420p: a 4x2 grey frame, chroma one sample per 2x2 block.
  std::string f = "YUV4MPEG2 W4 H2 F30000:1001 Ip A1:1 C420jpeg XYSCSS=420JPEG\nFRAME\n";
  f += std::string(8, char(126)) + std::string(2, char(128)) + std::string(2, char(128));
  const Y4mVideo v = parse_y4m(bytes_of(f), "grey.y4m");
  EXPECT_EQ(v.fps_num, 30000);
  EXPECT_EQ(v.fps_den, 1001);
  ASSERT_EQ(v.frames.size(), 1u);
  for (uint8_t b : v.frames[0].rgb) EXPECT_NEAR(int(b), 128, 1);
}

TEST(Y4m, MalformedFilesFailWithTheOffset) {
  auto fails = [](const std::string& text, const std::string& needle) {
    try {
      parse_y4m(bytes_of(text), "bad.y4m");
      ADD_FAILURE() << "accepted: " << text.substr(0, 60);
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  fails("RIFF", "not a YUV4MPEG2");
  fails("YUV4MPEG2 W4 H2", "not terminated");
  fails("YUV4MPEG2 W0 H2\n", "width and height");
  fails("YUV4MPEG2 W4 H2 It\n", "interlaced");
  fails("YUV4MPEG2 W4 H2 C422\n", "chroma 422");
  fails("YUV4MPEG2 W4 H2 F0:1\n", "frame rate");
  fails("YUV4MPEG2 W4 H2 C444\nFRAME\nabc", "frame 0 is truncated");
  fails("YUV4MPEG2 W4 H2 C444\nFRAMX\n", "byte 21: expected FRAME");
}

}  // namespace
}  // namespace vista
