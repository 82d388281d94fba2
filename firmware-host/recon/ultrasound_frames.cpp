// A grabber's held frames, described for the reconstruction.
#include "firmware-host/recon/ultrasound_frames.h"

#include <linux/videodev2.h>

namespace vista {

bool VideoFrames::next(UltrasoundFrame* f) {
  v4l2::CapturedFrame c;
  if (!video_->next(&c)) return false;
  if (c.buffer < 0 || size_t(c.buffer) >= kHeld) {  // no driver grants more than 32 buffers
    video_->release(c);
    return false;
  }
  held_[size_t(c.buffer)] = c;
  const v4l2::CaptureFormat fmt = video_->format();
  *f = UltrasoundFrame{};
  f->pixels = video_->pixels(c);
  f->bytes_per_line = size_t(std::max(fmt.bytes_per_line, 0));
  f->width = fmt.width;
  f->height = fmt.height;
  f->grey8 = fmt.fourcc == V4L2_PIX_FMT_GREY && fmt.width > 0 && fmt.height > 0 &&
             f->pixels.size() >= f->bytes_per_line * size_t(fmt.height - 1) + size_t(fmt.width);
  f->t_ns = c.t_ns;
  f->token = uint32_t(c.buffer);
  return true;
}

void VideoFrames::release(const UltrasoundFrame& f) {
  video_->release(held_[f.token]);
}

}  // namespace vista
