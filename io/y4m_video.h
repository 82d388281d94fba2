// YUV4MPEG2 (.y4m) video, the uncompressed format ffmpeg, mpv and x264 read: headless
// sessions are written as 4:4:4 BT.601 studio-range frames and read back for review and tests.
#pragma once

#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/image.h"

namespace vista {

class Y4mWriter {
 public:
  // Creates the file and writes its header; InputError naming the path when it cannot.
  Y4mWriter(const std::filesystem::path& path, int width, int height, int fps_num, int fps_den = 1);
  ~Y4mWriter();
  Y4mWriter(const Y4mWriter&) = delete;
  Y4mWriter& operator=(const Y4mWriter&) = delete;

  // The image must have the video's size. InputError on a short write (disk full).
  void write(const RgbImage& image);
  int frames() const { return frames_; }

 private:
  std::filesystem::path path_;
  std::FILE* file_ = nullptr;
  int width_, height_, frames_ = 0;
  std::vector<uint8_t> planes_;
};

struct Y4mVideo {
  int width = 0, height = 0, fps_num = 0, fps_den = 1;
  std::string chroma = "420jpeg";  // as the header states it (the format's default)
  std::vector<RgbImage> frames;
};
// Reads 4:4:4 and 4:2:0 (any siting, chroma taken per 2x2 block) 8-bit video. InputError
// naming `where` and the byte offset for anything malformed or truncated.
Y4mVideo parse_y4m(std::span<const uint8_t> bytes, const std::string& where);
Y4mVideo read_y4m(const std::filesystem::path& path);

// The BT.601 studio-range conversions both directions use.
void rgb_to_ycbcr(const uint8_t* rgb, uint8_t* y, uint8_t* cb, uint8_t* cr);
void ycbcr_to_rgb(uint8_t y, uint8_t cb, uint8_t cr, uint8_t* rgb);

}  // namespace vista
