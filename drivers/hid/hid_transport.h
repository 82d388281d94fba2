// The seam between HID device classes and whatever carries their reports: hidapi (hidraw or
// libusb backend) for real devices, a replayed recording or a fake for tests.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace vista::hid {

struct HidDeviceInfo {
  std::string path;  // /dev/hidrawN (hidraw), bus-port:config.interface (libusb), or a file
  uint32_t bus = 0;  // BUS_USB = 3, BUS_BLUETOOTH = 5, as the kernel numbers them
  uint16_t vendor_id = 0, product_id = 0;
  std::string name, serial;
};

enum class HidIo : uint8_t {
  ok,       // a report was read
  timeout,  // nothing within the timeout (or nothing yet, when non-blocking)
  lost,     // the device went away (unplugged, ENODEV): reopen it when it returns
  error,    // any other failure; last_error() says what
  ended,    // a replayed recording has no more reports
};
const char* hid_io_name(HidIo s);

struct HidRead {
  HidIo status = HidIo::timeout;
  size_t size = 0;   // bytes of the report, with its ID byte when the device uses IDs
  int64_t t_ns = 0;  // monotonic arrival time (recorded time for a replay)
};

class HidTransport {
 public:
  virtual ~HidTransport() = default;
  virtual const HidDeviceInfo& info() const = 0;
  virtual std::span<const uint8_t> report_descriptor() const = 0;
  // Waits at most timeout_ms (0: poll, < 0: forever). Must not allocate once open, so device
  // threads can call it.
  virtual HidRead read(std::span<uint8_t> buffer, int timeout_ms) = 0;
  // Output and feature reports; the first byte is the report ID (0 if the device uses none).
  // Return bytes transferred or -1.
  virtual int write(std::span<const uint8_t> report) = 0;
  virtual int send_feature(std::span<const uint8_t> report) = 0;
  virtual int get_feature(std::span<uint8_t> report) = 0;
  // Human-readable reason for the last failure (not for real-time paths).
  virtual std::string last_error() const = 0;
};

}  // namespace vista::hid
