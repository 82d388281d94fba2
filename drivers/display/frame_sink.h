// Where an interactive session's finished frames go: a window, a PNG sequence, a video file,
// a test's memory. Sinks run on the display thread, which may allocate and block.
#pragma once

#include <cstdint>

#include "core/image.h"

namespace vista {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  // `index` counts frames from 0 (frame-sequential stereo: eyes alternate).
  virtual void present(const RgbImage& image, uint64_t index) = 0;
};

}  // namespace vista
