// A captured video frame as the RGB background of a see-through frame, scaled (nearest) to
// the output: GREY, YUYV (BT.601 studio range, as V4L2 defines it) and RGB24.
#pragma once

#include <cstdint>
#include <span>

#include "core/image.h"
#include "drivers/v4l2/v4l2_capture.h"

namespace vista {

// False (out untouched) for another pixel format or too few bytes. Never allocates.
bool video_to_rgb(const v4l2::CaptureFormat& format, std::span<const uint8_t> pixels,
                  RgbImage& out);

}  // namespace vista
