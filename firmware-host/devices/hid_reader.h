// One device thread per HID device: opens it (retrying while it is absent), reads its reports
// with their arrival times into a sink that decodes them into the real-time primitives, marks
// the device lost when it vanishes and picks it up again when it returns. The session never
// waits on it.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <thread>

#include "drivers/hid/hid_transport.h"
#include "drivers/usb/hotplug_source.h"

namespace vista::devices {

enum class DeviceState : uint8_t { absent, running, lost, ended };
const char* device_state_name(DeviceState s);

// Decodes one device's reports. opened() runs on the reader thread each time the device is
// (re)opened and may allocate (it builds decoders from the descriptor); report() and tick() run
// in the steady state and must not allocate, lock or block.
class HidReportSink {
 public:
  virtual ~HidReportSink() = default;
  virtual void opened(hid::HidTransport& t) = 0;
  virtual void report(std::span<const uint8_t> bytes, int64_t t_ns) = 0;
  virtual void tick(hid::HidTransport&, int64_t /*now_ns*/) {}
  virtual void closed() {}
  // Malformed reports dropped so far, and what was wrong with the last (a static string).
  virtual uint64_t bad_reports() const { return 0; }
  virtual const char* last_problem() const { return ""; }
};

struct HidReaderOptions {
  std::string name;  // for messages: "joystick", "head tracker"
  // Opens the device; throws InputError while it is absent.
  std::function<std::unique_ptr<hid::HidTransport>()> open;
  int retry_ms = 500;        // between attempts to open an absent or lost device
  int read_timeout_ms = 20;  // also the tick period
  bool quiet = false;        // no messages on stderr (tests)
  // When given, an arrival cuts the wait short, so a replugged device is back at once (the
  // source is this reader's alone: it consumes the events).
  usb::HotplugSource* hotplug = nullptr;
};

struct HidReaderCounters {
  std::atomic<uint64_t> reports{0}, losses{0}, opens{0}, failed_opens{0};
};

class HidReader {
 public:
  HidReader(HidReaderOptions options, HidReportSink& sink);
  ~HidReader();  // stops the thread
  void start();
  void stop();
  DeviceState state() const { return state_.load(std::memory_order_acquire); }
  const HidReaderCounters& counters() const { return counters_; }
  const std::string& name() const { return options_.name; }

 private:
  void run();
  void wait_for_device();  // up to retry_ms, less when a hotplug arrival comes
  void say(const std::string& message) const;
  // At most once a second, without allocating: "NAME: PATH: N malformed reports dropped (why)".
  void note_bad_reports(const hid::HidTransport& t, int64_t now_ns);

  HidReaderOptions options_;
  HidReportSink& sink_;
  std::atomic<DeviceState> state_{DeviceState::absent};
  std::atomic<bool> stop_{false};
  HidReaderCounters counters_;
  uint64_t bad_logged_ = 0;
  int64_t bad_logged_at_ = 0;
  std::thread thread_;
};

}  // namespace vista::devices
