// Stereo composition: each eye lands where its layout puts it, and nowhere else.
#include "render/stereo_layout.h"

#include <gtest/gtest.h>

namespace vista {
namespace {

RgbImage filled(int w, int h, uint8_t r, uint8_t g, uint8_t b) {
  RgbImage img(w, h);
  for (size_t i = 0; i < img.rgb.size(); i += 3)
    img.rgb[i] = r, img.rgb[i + 1] = g, img.rgb[i + 2] = b;
  return img;
}

TEST(StereoLayout, EyeSizesAndCounts) {
  EXPECT_EQ(eye_image_size(StereoLayout::side_by_side, 960, 480), glm::ivec2(480, 480));
  EXPECT_EQ(eye_image_size(StereoLayout::top_bottom, 960, 480), glm::ivec2(960, 240));
  EXPECT_EQ(eye_image_size(StereoLayout::anaglyph, 960, 480), glm::ivec2(960, 480));
  EXPECT_EQ(eyes_per_frame(StereoLayout::mono), 1);
  EXPECT_EQ(eyes_per_frame(StereoLayout::frame_sequential), 1);
  EXPECT_EQ(eyes_per_frame(StereoLayout::side_by_side), 2);
}

TEST(StereoLayout, SideBySideAndTopBottomPlaceEachEye) {
  RgbImage out(8, 4);
  compose_eye(StereoLayout::side_by_side, 0, filled(4, 4, 10, 0, 0), out);
  compose_eye(StereoLayout::side_by_side, 1, filled(4, 4, 20, 0, 0), out);
  for (int y = 0; y < 4; ++y)
    for (int x = 0; x < 8; ++x) EXPECT_EQ(out.at(x, y)[0], x < 4 ? 10 : 20) << x << "," << y;
  RgbImage tb(4, 4);
  compose_eye(StereoLayout::top_bottom, 0, filled(4, 2, 1, 0, 0), tb);
  compose_eye(StereoLayout::top_bottom, 1, filled(4, 2, 2, 0, 0), tb);
  for (int y = 0; y < 4; ++y) EXPECT_EQ(tb.at(3, y)[0], y < 2 ? 1 : 2);
}

TEST(StereoLayout, AnaglyphTakesRedFromTheLeftAndCyanFromTheRight) {
  RgbImage out(3, 2);
  compose_eye(StereoLayout::anaglyph, 0, filled(3, 2, 200, 1, 2), out);
  compose_eye(StereoLayout::anaglyph, 1, filled(3, 2, 3, 100, 50), out);
  const uint8_t* p = out.at(2, 1);
  EXPECT_EQ(p[0], 200);
  EXPECT_EQ(p[1], 100);
  EXPECT_EQ(p[2], 50);
}

}  // namespace
}  // namespace vista
