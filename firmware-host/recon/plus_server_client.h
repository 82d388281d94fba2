// Tracked ultrasound from a PlusServer (or any OpenIGTLink sender) over TCP: IMAGE messages
// with the frame's ImageToReference embedded (PLUS's EmbeddedTransformToFrame="Reference"),
// or IMAGEs whose poses come from TRANSFORM messages (e.g. "ProbeToReference") written into
// pose histories for the reconstruction to interpolate. A device thread connects (and
// reconnects), reassembles messages in one fixed buffer and copies each frame into one of a
// fixed set of slots, so nothing allocates after start-up.
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <string>
#include <thread>
#include <vector>

#include "core/rt/pose_history.h"
#include "core/rt/spsc_ring.h"
#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/dose_link/keep_connected.h"
#include "firmware-host/recon/ultrasound_frames.h"
#include "io/niu/igtl_stream.h"
#include "io/niu/tcp_socket.h"

namespace vista {

struct PlusServerSettings {
  net::Endpoint server;
  std::string image_device;  // the IMAGE device to take (PLUS: "Image_Reference"); empty: any
  // true: each IMAGE's matrix is ImageToReference. false: the frame's pose comes from the
  // TRANSFORMs named below, interpolated at its time (the IMAGE matrix is ignored).
  bool embedded_pose = true;
  std::string probe_transform = "ProbeToTracker", reference_transform = "ReferenceToTracker";
  size_t max_frame_bytes = size_t(2048) * 2048;  // larger frames are skipped and counted
  int connect_timeout_ms = 1000;
  int reconnect_ms = 250;
  LinkLog log;
  // Called on the thread with ("plus server", true) once a connection's first frame is through
  // (start-up over) and with false as that connection ends, as the session's threads do.
  std::function<void(const char*, bool)> hook;
};

struct PlusServerStats {
  std::atomic<bool> connected{false};
  std::atomic<uint64_t> connects{0}, dropped_connections{0}, images{0}, transforms{0},
      bad_messages{0}, ignored_messages{0}, wrong_format{0}, too_large{0}, dropped_full{0},
      poses_rejected{0};
};

class PlusServerClient final : public UltrasoundFrameSource {
 public:
  // `probe` and `reference` receive the TRANSFORMs when the pose is not embedded (reference
  // may be null: the probe's transform is already to the reference frame).
  PlusServerClient(PlusServerSettings settings, rt::PoseHistory* probe, rt::PoseHistory* reference);
  ~PlusServerClient() override;
  void start() override;
  void stop() override;
  bool next(UltrasoundFrame* f) override;
  void release(const UltrasoundFrame& f) override;
  uint64_t frames() const override { return stats_.images.load(); }
  uint64_t dropped() const override { return stats_.dropped_full.load(); }
  const PlusServerStats& stats() const { return stats_; }

 private:
  static constexpr uint32_t kSlots = 8;  // six waiting for a slow consumer, one held, one filling
  struct Slot {
    std::vector<uint8_t> pixels;
    UltrasoundFrame frame;
  };
  void run();
  const char* session(net::Socket& s);
  void handle(const igtl::Message& m);
  int64_t local_ns(uint64_t igtl_timestamp, int64_t received_ns);
  void log(const std::string& m) const;

  PlusServerSettings settings_;
  rt::PoseHistory* probe_;
  rt::PoseHistory* reference_;
  igtl::MessageReader reader_;
  std::array<Slot, kSlots> slots_;
  std::array<uint32_t, kSlots> free_{};  // device thread only
  uint32_t free_count_ = 0;
  rt::SpscRing<uint32_t, 16> ready_, returned_;
  bool steady_ = false;  // device thread only
  int end_errno_ = 0;
  igtl::Status end_status_ = igtl::Status::ok;
  bool have_offset_ = false;  // the sender's clock against ours, set per connection
  int64_t offset_ns_ = 0;
  PlusServerStats stats_;
  LinkThread link_;  // last: stopped before the rest is destroyed
};

}  // namespace vista
