// A HID device made in the kernel through /dev/uhid, for the kernel tier: the kernel's HID core
// and hidraw see a real device with the given descriptor, and reports written here reach
// whoever reads its hidraw node. Feature requests are answered from a pump thread.
#pragma once

#include <atomic>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <thread>
#include <vector>

namespace vista::kernel_tier {

// The /dev/hidrawN node of the HID device with this name (HID_NAME), or empty.
std::string find_hidraw_by_name(const std::string& name);

class UhidDevice {
 public:
  // Throws std::runtime_error if /dev/uhid cannot be opened or the device not created.
  UhidDevice(const std::string& name, uint16_t vendor, uint16_t product,
             std::span<const uint8_t> descriptor);
  ~UhidDevice();
  UhidDevice(const UhidDevice&) = delete;
  UhidDevice& operator=(const UhidDevice&) = delete;

  // The /dev/hidrawN node the kernel made for it (waits up to timeout_ms; empty if none).
  std::string wait_for_hidraw(int timeout_ms) const;
  // Waits until someone opens the hidraw node (the kernel only delivers input then).
  bool wait_open(int timeout_ms) const;
  void send_input(std::span<const uint8_t> report);
  void destroy();  // as if unplugged

  // Feature reports the host sent (SET_REPORT), each with its report ID first.
  std::vector<std::vector<uint8_t>> features_received() const;

 private:
  void pump();
  int fd_ = -1;
  std::string name_;
  std::atomic<bool> open_{false}, stop_{false};
  std::thread pump_;
  mutable std::mutex mutex_;
  std::vector<std::vector<uint8_t>> features_;
};

}  // namespace vista::kernel_tier
