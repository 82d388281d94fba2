// `vista record`: a live session's HID traffic in hid-recorder format and its video frames,
// with the probe's pose at each frame's time, as a PLUS sequence, for replay through the mocks.
#pragma once

#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "drivers/hid/hid_devices.h"
#include "drivers/v4l2/v4l2_system.h"

namespace vista {

struct RecordOptions {
  std::vector<std::string> hid_paths;  // every HID device to record
  hid::HidBackend backend = hid::HidBackend::hidraw;
  std::string video;          // a V4L2 capture node, or empty
  std::string probe_tracker;  // one of hid_paths: a pose tracker whose sensor gives ProbeToTracker
  int probe_sensor = 0;
  double seconds = 10;
  std::filesystem::path output;  // directory: devices.hid, video.igs.mha
  size_t max_events = 200000;    // per device, preallocated
  size_t max_frames = 600;
  // Seams, for the kernel tier and tests.
  v4l2::V4l2System* v4l2 = nullptr;  // null: the kernel
  std::function<std::unique_ptr<hid::HidTransport>(const std::string&)> open_hid;  // null: open_hid
  std::function<void(const std::string&)> progress;                                // null: stderr
};

struct RecordSummary {
  std::vector<size_t> events;  // per HID device
  size_t frames = 0, dropped_frames = 0, frames_without_pose = 0;
  std::filesystem::path hid_file, video_file;  // empty when not written
};

// Throws InputError naming the device that cannot be opened; once recording, a device that goes
// away is noted and its events so far are kept.
RecordSummary record_session(const RecordOptions& options);

}  // namespace vista
