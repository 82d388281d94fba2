// A USB HID gadget made through configfs on dummy_hcd, for the kernel tier: a real USB device
// on a virtual host controller, so usbhid, libusb and hotplug see a true USB arrival.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace vista::kernel_tier {

class UsbHidGadget {
 public:
  // Throws std::runtime_error if configfs or the dummy UDC is missing.
  UsbHidGadget(uint16_t vendor, uint16_t product, std::span<const uint8_t> descriptor,
               int report_length);
  ~UsbHidGadget();
  UsbHidGadget(const UsbHidGadget&) = delete;
  UsbHidGadget& operator=(const UsbHidGadget&) = delete;

  void plug();    // bind to the UDC: the device appears on the host
  void unplug();  // unbind: it disappears
  // Sends an input report to the host (blocks until the host has polled the previous one).
  bool send(std::span<const uint8_t> report);

  static bool available();

 private:
  std::string dir_, udc_;
  int hidg_fd_ = -1;
};

}  // namespace vista::kernel_tier
