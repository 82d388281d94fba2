// vivid's loop video for the kernel tier: finding its nodes, setting the capture side to loop the
// output side at 640x480, and a writer that streams one frame into the output node repeatedly.
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace vista::kernel_tier {

constexpr int kWidth = 640, kHeight = 480;

// The vivid node with the given V4L2 capability (V4L2_CAP_VIDEO_CAPTURE or _OUTPUT); empty if none.
std::string vivid_node(uint32_t capability);
bool xioctl(int fd, unsigned long request, void* arg);
// HDMI input at the first DV timings, loop video on, no on-screen text.
bool prepare_capture(const std::string& path);
// A test frame of 640x480 in GREY or YUYV.
std::vector<uint8_t> pattern(uint32_t fourcc);

// Streams one frame over and over into vivid's output node until destroyed.
class LoopWriter {
 public:
  LoopWriter(const std::string& path, uint32_t fourcc, std::vector<uint8_t> frame);
  ~LoopWriter();

 private:
  int fd_ = -1;
  std::vector<uint8_t> frame_;
  std::vector<std::pair<void*, size_t>> maps_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace vista::kernel_tier
