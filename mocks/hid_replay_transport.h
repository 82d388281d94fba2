// A recorded HID device played back through the HID transport seam, with the recording's own
// timing or as fast as possible, plus injected faults (unplug) for tests.
#pragma once

#include <array>
#include <cstdint>

#include "drivers/hid/hid_transport.h"
#include "io/hid_recording.h"

namespace vista::mocks {

enum class Pacing : uint8_t {
  recorded,  // each report is returned no earlier than its recorded time after start
  fastest,   // at once, stamped with its recorded time after start (deterministic tests)
};

// With recorded pacing, sleeps until due_ns and returns true, or, when that lies beyond the
// timeout (ms; < 0: none), sleeps the timeout out and returns false. Fastest: true at once.
bool wait_until_due(Pacing pacing, int64_t due_ns, int timeout_ms);

class HidReplayTransport final : public hid::HidTransport {
 public:
  // Plays the events of device `device` of `recording`; time 0 of the recording is start_ns.
  HidReplayTransport(const HidRecording& recording, int device, Pacing pacing, int64_t start_ns);

  const hid::HidDeviceInfo& info() const override { return info_; }
  std::span<const uint8_t> report_descriptor() const override {
    return recording_.devices[size_t(device_)].descriptor;
  }
  hid::HidRead read(std::span<uint8_t> buffer, int timeout_ms) override;
  int write(std::span<const uint8_t> report) override;
  int send_feature(std::span<const uint8_t> report) override;
  int get_feature(std::span<uint8_t> report) override;
  std::string last_error() const override;

  // Fault injection: after `reports` more reports the device reads as lost, until replug().
  void unplug_after(size_t reports) { unplug_at_ = next_ + reports; }
  void replug() {
    unplug_at_ = SIZE_MAX;
    lost_ = false;
  }
  size_t reports_played() const { return played_; }
  size_t features_sent() const { return features_sent_; }
  std::span<const uint8_t> last_feature() const {
    return {last_feature_.data(), last_feature_size_};
  }

 private:
  const HidRecording& recording_;
  int device_;
  Pacing pacing_;
  int64_t start_ns_;
  hid::HidDeviceInfo info_;
  size_t next_ = 0, played_ = 0;
  size_t unplug_at_ = SIZE_MAX;
  bool lost_ = false;
  size_t features_sent_ = 0;
  std::array<uint8_t, 64> last_feature_{};
  size_t last_feature_size_ = 0;
};

}  // namespace vista::mocks
