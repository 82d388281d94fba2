// Video backgrounds: each pixel format converts to the RGB a viewer expects, lines are read
// with their padding, scaling picks the pixel under each output pixel's centre, and a short
// buffer is refused.
#include "firmware-host/session/video_background.h"

#include <gtest/gtest.h>
#include <linux/videodev2.h>

namespace vista {
namespace {

TEST(VideoBackground, GreyYuyvAndRgbConvert) {
  RgbImage out(2, 1);
  v4l2::CaptureFormat grey{V4L2_PIX_FMT_GREY, 2, 1, 4, 4, 0};  // 2 bytes of padding per line
  const uint8_t g[4] = {10, 200, 99, 99};
  ASSERT_TRUE(video_to_rgb(grey, g, out));
  EXPECT_EQ(out.at(0, 0)[0], 10);
  EXPECT_EQ(out.at(1, 0)[2], 200);
  // YUYV: Y0 U Y1 V, studio range: Y 235 with neutral chroma is white, Y 16 black.
  v4l2::CaptureFormat yuyv{V4L2_PIX_FMT_YUYV, 2, 1, 4, 4, 0};
  const uint8_t y[4] = {235, 128, 16, 128};
  ASSERT_TRUE(video_to_rgb(yuyv, y, out));
  EXPECT_EQ(out.at(0, 0)[1], 255);
  EXPECT_EQ(out.at(1, 0)[1], 0);
  v4l2::CaptureFormat rgb{V4L2_PIX_FMT_RGB24, 2, 1, 6, 6, 0};
  const uint8_t c[6] = {1, 2, 3, 4, 5, 6};
  ASSERT_TRUE(video_to_rgb(rgb, c, out));
  EXPECT_EQ(out.at(1, 0)[0], 4);
  EXPECT_EQ(out.at(1, 0)[2], 6);
}

TEST(VideoBackground, ScalesByNearestAndRefusesWhatItCannotRead) {
  v4l2::CaptureFormat grey{V4L2_PIX_FMT_GREY, 2, 2, 2, 4, 0};
  const uint8_t g[4] = {1, 2, 3, 4};
  RgbImage out(4, 4);
  ASSERT_TRUE(video_to_rgb(grey, g, out));
  EXPECT_EQ(out.at(0, 0)[0], 1);
  EXPECT_EQ(out.at(1, 1)[0], 1);
  EXPECT_EQ(out.at(2, 1)[0], 2);
  EXPECT_EQ(out.at(3, 3)[0], 4);
  EXPECT_FALSE(video_to_rgb(grey, std::span(g, 3), out));  // one byte short
  v4l2::CaptureFormat mjpeg{V4L2_PIX_FMT_MJPEG, 2, 2, 0, 4, 0};
  EXPECT_FALSE(video_to_rgb(mjpeg, g, out));
}

}  // namespace
}  // namespace vista
