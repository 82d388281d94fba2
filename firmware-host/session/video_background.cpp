// Per output pixel: the source pixel under its centre, converted.
#include "firmware-host/session/video_background.h"

#include <linux/videodev2.h>

#include "io/y4m_video.h"

namespace vista {

bool video_to_rgb(const v4l2::CaptureFormat& f, std::span<const uint8_t> pixels, RgbImage& out) {
  const uint32_t fourcc = f.fourcc;
  const int bpp = fourcc == V4L2_PIX_FMT_GREY    ? 1
                  : fourcc == V4L2_PIX_FMT_YUYV  ? 2
                  : fourcc == V4L2_PIX_FMT_RGB24 ? 3
                                                 : 0;
  if (bpp == 0 || f.width <= 0 || f.height <= 0) return false;
  const size_t stride = f.bytes_per_line > 0 ? size_t(f.bytes_per_line) : size_t(f.width * bpp);
  if (pixels.size() < stride * size_t(f.height - 1) + size_t(f.width * bpp)) return false;
  for (int y = 0; y < out.height; ++y) {
    const int sy = int((int64_t(y) * 2 + 1) * f.height / (2 * int64_t(out.height)));
    const uint8_t* row = pixels.data() + stride * size_t(sy);
    uint8_t* o = out.at(0, y);
    for (int x = 0; x < out.width; ++x, o += 3) {
      const int sx = int((int64_t(x) * 2 + 1) * f.width / (2 * int64_t(out.width)));
      if (bpp == 1) {
        o[0] = o[1] = o[2] = row[sx];
      } else if (bpp == 3) {
        o[0] = row[3 * sx], o[1] = row[3 * sx + 1], o[2] = row[3 * sx + 2];
      } else {  // Y0 U Y1 V: two pixels share their chroma
        const uint8_t* pair = row + 4 * (sx / 2);
        ycbcr_to_rgb(pair[(sx & 1) ? 2 : 0], pair[1], pair[3], o);
      }
    }
  }
  return true;
}

}  // namespace vista
