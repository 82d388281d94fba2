// configfs USB HID gadgets (Documentation/usb/gadget_hid.rst, gadget_configfs.rst).
#include "tests/kernel/usb_gadget.h"

#include <fcntl.h>
#include <poll.h>
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <thread>

namespace vista::kernel_tier {
namespace {

namespace fs = std::filesystem;
constexpr const char* kConfigfs = "/sys/kernel/config/usb_gadget";

void put(const fs::path& p, const std::string& value) {
  std::ofstream f(p);
  f << value;
  f.close();
  if (!f) throw std::runtime_error("configfs write failed: " + p.string());
}

std::string hex(unsigned v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04x", v);
  return b;
}

}  // namespace

bool UsbHidGadget::available() {
  std::error_code ec;
  return fs::exists(kConfigfs, ec) && fs::exists("/sys/class/udc", ec) &&
         !fs::is_empty("/sys/class/udc", ec);
}

UsbHidGadget::UsbHidGadget(uint16_t vendor, uint16_t product, std::span<const uint8_t> descriptor,
                           int report_length) {
  if (!available()) throw std::runtime_error("no configfs usb_gadget or UDC");
  for (const auto& e : fs::directory_iterator("/sys/class/udc"))
    udc_ = e.path().filename().string();
  dir_ = std::string(kConfigfs) + "/vista";
  const fs::path g = dir_;
  fs::create_directory(g);
  put(g / "idVendor", hex(vendor));
  put(g / "idProduct", hex(product));
  put(g / "bcdUSB", "0x0200");
  put(g / "bcdDevice", "0x0100");
  fs::create_directories(g / "strings/0x409");
  put(g / "strings/0x409/manufacturer", "Vista kernel tier");
  put(g / "strings/0x409/product", "gadget joystick");
  put(g / "strings/0x409/serialnumber", "KT0001");
  fs::create_directories(g / "configs/c.1/strings/0x409");
  put(g / "configs/c.1/MaxPower", "100");
  put(g / "configs/c.1/strings/0x409/configuration", "hid");
  fs::create_directory(g / "functions/hid.usb0");
  put(g / "functions/hid.usb0/protocol", "0");
  put(g / "functions/hid.usb0/subclass", "0");
  put(g / "functions/hid.usb0/report_length", std::to_string(report_length));
  {
    std::ofstream f(g / "functions/hid.usb0/report_desc", std::ios::binary);
    f.write(reinterpret_cast<const char*>(descriptor.data()), std::streamsize(descriptor.size()));
  }
  fs::create_symlink(g / "functions/hid.usb0", g / "configs/c.1/hid.usb0");
}

UsbHidGadget::~UsbHidGadget() {
  if (hidg_fd_ >= 0) ::close(hidg_fd_);
  std::error_code ec;
  const fs::path g = dir_;
  put(g / "UDC", "\n");
  fs::remove(g / "configs/c.1/hid.usb0", ec);
  fs::remove(g / "configs/c.1/strings/0x409", ec);
  fs::remove(g / "configs/c.1", ec);
  fs::remove(g / "functions/hid.usb0", ec);
  fs::remove(g / "strings/0x409", ec);
  fs::remove(g, ec);
}

void UsbHidGadget::plug() {
  put(fs::path(dir_) / "UDC", udc_);
  for (int k = 0; k < 200 && hidg_fd_ < 0; ++k) {
    hidg_fd_ = ::open("/dev/hidg0", O_RDWR | O_CLOEXEC);
    if (hidg_fd_ < 0) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (hidg_fd_ < 0) throw std::runtime_error("/dev/hidg0 did not appear");
}

void UsbHidGadget::unplug() {
  if (hidg_fd_ >= 0) ::close(hidg_fd_);
  hidg_fd_ = -1;
  put(fs::path(dir_) / "UDC", "\n");
}

bool UsbHidGadget::send(std::span<const uint8_t> report) {
  return hidg_fd_ >= 0 && ::write(hidg_fd_, report.data(), report.size()) == ssize_t(report.size());
}

}  // namespace vista::kernel_tier
