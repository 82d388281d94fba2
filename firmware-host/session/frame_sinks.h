// Headless frame sinks for sessions that are reviewed afterwards: numbered PNG files in a
// folder, and a YUV4MPEG2 video.
#pragma once

#include <filesystem>
#include <memory>

#include "drivers/display/frame_sink.h"
#include "io/y4m_video.h"

namespace vista {

class PngSequenceSink final : public FrameSink {
 public:
  // Creates the folder; InputError naming it when it cannot.
  explicit PngSequenceSink(std::filesystem::path folder);
  void present(const RgbImage& image, uint64_t index) override;
  std::filesystem::path path_of(uint64_t index) const;

 private:
  std::filesystem::path folder_;
};

class Y4mSink final : public FrameSink {
 public:
  Y4mSink(const std::filesystem::path& path, int width, int height, int fps);
  void present(const RgbImage& image, uint64_t) override { writer_.write(image); }

 private:
  Y4mWriter writer_;
};

}  // namespace vista
