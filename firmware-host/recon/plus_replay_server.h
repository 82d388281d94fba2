// A recorded sweep played to OpenIGTLink clients as a PlusServer sends it (PLUS's own replay
// of a sequence file, for sessions and tests without a PlusServer): per tracked frame an IMAGE
// "Image_Reference" of MF-oriented 8-bit pixels with ImageToReference embedded about the image
// centre, or an IMAGE and the tools' TRANSFORMs, all stamped with the frame's recorded time,
// at the recorded pace. One client at a time; each new client gets the sweep from its start.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <vector>

#include "firmware-host/dose_link/dose_server.h"
#include "firmware-host/dose_link/keep_connected.h"
#include "firmware-host/recon/ultrasound_setup.h"
#include "io/niu/tcp_socket.h"

namespace vista {

struct PlusReplaySettings {
  net::Endpoint listen;  // loopback:18944 unless asked otherwise; port 0 picks a free one
  bool embedded_pose = true;
  std::string image_device = "Image_Reference";
  uint16_t version = 1;  // PlusServer's default header
  double speed = 1.0;    // 2: twice the recorded pace
  bool loop = false;     // start the sweep again after its last frame
  LinkLog log;
};

class PlusReplayServer {
 public:
  // `setup` names the recording (its sequence), the calibration and the tools. Binds now
  // (InputError when the address cannot be bound).
  PlusReplayServer(const UltrasoundSetup& setup, PlusReplaySettings settings);
  ~PlusReplayServer();
  void start();
  void stop();  // for good: the listening socket closes with the last client
  uint16_t port() const { return port_; }
  uint64_t frames_sent() const { return frames_sent_.load(); }
  uint64_t clients() const { return clients_.load(); }
  bool sweep_done() const { return sweep_done_.load(); }  // the last frame went to a client

 private:
  void run();
  bool play(net::Socket& client);  // false when the client went away
  bool send_all(net::Socket& client, std::span<const uint8_t> bytes);

  UltrasoundSetup setup_;
  PlusReplaySettings settings_;
  net::Socket listener_;
  uint16_t port_ = 0;
  std::vector<uint8_t> message_;
  std::atomic<uint64_t> frames_sent_{0}, clients_{0};
  std::atomic<bool> sweep_done_{false};
  LinkThread thread_;  // last: stopped before the rest is destroyed
};

}  // namespace vista
