// Kernel tier, USB: an Extreme 3D Pro gadget (its real ids and descriptor) on dummy_hcd is seen
// to arrive and leave through the kernel's uevents, found and read through hidapi's libusb
// backend (its report descriptor fetched with our GET_DESCRIPTOR) and through hidraw with the
// kernel's own Logitech driver bound; unplugged mid-read it reads as lost, and replugged it is
// read again. Runs inside the qemu guest (run_kernel_tier.sh); skips elsewhere.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <thread>

#include "drivers/hid/axis_device.h"
#include "drivers/hid/hid_devices.h"
#include "drivers/usb/hotplug_source.h"
#include "mocks/reference_descriptors.h"
#include "tests/kernel/kernel_tier.h"
#include "tests/kernel/usb_gadget.h"

namespace vista::kernel_tier {
namespace {

using hid::Axis;
using usb::HotplugEvent;

#define REQUIRE_GADGET() VISTA_REQUIRE_KERNEL_DEVICE(UsbHidGadget::available(), "a USB gadget UDC")

// Waits for a hotplug event of the given kind and node.
bool wait_for(usb::HotplugSource& s, HotplugEvent::Kind kind, HotplugEvent::Node node,
              HotplugEvent* got) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (std::chrono::steady_clock::now() < until) {
    if (s.next(got, 200) && got->kind == kind && got->node == node) return true;
  }
  return false;
}

std::string libusb_path_of(uint16_t vid, uint16_t pid) {
  for (int k = 0; k < 100; ++k) {
    const auto found = hid::enumerate_hid(hid::HidBackend::libusb, vid, pid);
    if (!found.empty()) return found.front().info.path;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  return {};
}

std::array<uint8_t, 7> stick_report(const hid::AxisDevice& dev, int k) {
  hid::AxisState s;
  s.raw[int(Axis::x)] = (k * 97) % 1024;
  s.raw[int(Axis::y)] = 1023 - (k * 31) % 1024;
  s.raw[int(Axis::rz)] = (k * 7) % 256;
  s.raw[int(Axis::slider)] = 255 - k;
  s.hat = k % 9 - 1;
  s.buttons = uint64_t(1) << (k % 12);
  std::array<uint8_t, 7> r{};
  dev.encode(s, 0, r);
  return r;
}

TEST(KernelUsb, GadgetArrivesReadsThroughLibusbAndHidrawAndLeaves) {
  REQUIRE_GADGET();
  const hid::AxisDevice dev(hid::parse_report_descriptor(mocks::extreme_3d_pro_descriptor()));
  auto hotplug = usb::open_uevent_hotplug();
  UsbHidGadget gadget(0x046D, 0xC215, mocks::extreme_3d_pro_descriptor(), 7);
  gadget.plug();

  HotplugEvent e;
  ASSERT_TRUE(wait_for(*hotplug, HotplugEvent::Kind::arrived, HotplugEvent::Node::usb_device, &e));
  EXPECT_EQ(e.vendor_id, 0x046D);
  EXPECT_EQ(e.product_id, 0xC215);
  EXPECT_STREQ(e.name, "1-1");
  // usbhid with the kernel's Logitech driver makes a hidraw node for it.
  ASSERT_TRUE(wait_for(*hotplug, HotplugEvent::Kind::arrived, HotplugEvent::Node::hidraw, &e));
  const std::string hidraw = std::string("/dev/") + e.name;

  // libusb backend: the report descriptor comes over the control pipe.
  const std::string path = libusb_path_of(0x046D, 0xC215);
  ASSERT_EQ(path, "1-1:1.0");
  {
    auto t = hid::open_hid(hid::HidBackend::libusb, path);
    const auto want = mocks::extreme_3d_pro_descriptor();
    const auto got = t->report_descriptor();
    ASSERT_TRUE(std::equal(want.begin(), want.end(), got.begin(), got.end()));
    std::atomic<bool> sent{false};
    std::thread writer([&] {
      for (int k = 0; k < 10; ++k) sent = gadget.send(stick_report(dev, k));
    });
    for (int k = 0; k < 10; ++k) {
      uint8_t buf[64];
      const hid::HidRead r = t->read(buf, 3000);
      ASSERT_EQ(r.status, hid::HidIo::ok) << "report " << k;
      const auto want_report = stick_report(dev, k);
      ASSERT_EQ(std::vector<uint8_t>(buf, buf + r.size),
                std::vector<uint8_t>(want_report.begin(), want_report.end()));
    }
    writer.join();
  }

  // hidraw with hid-logitech bound again after libusb let go of the interface.
  for (int k = 0; k < 100 && access(hidraw.c_str(), F_OK) != 0; ++k)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  std::string node;
  for (const auto& h : hid::enumerate_hid(hid::HidBackend::hidraw, 0x046D, 0xC215))
    node = h.info.path;
  ASSERT_FALSE(node.empty());
  auto raw = hid::open_hid(hid::HidBackend::hidraw, node);
  std::thread writer([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the reader's fd is open first
    for (int k = 20; k < 25; ++k) gadget.send(stick_report(dev, k));
  });
  hid::AxisState s;
  for (int k = 20; k < 25; ++k) {
    uint8_t buf[64];
    const hid::HidRead r = raw->read(buf, 3000);
    ASSERT_EQ(r.status, hid::HidIo::ok);
    ASSERT_EQ(dev.decode(std::span(buf, r.size), r.t_ns, &s), hid::ReportStatus::ok);
    EXPECT_EQ(s.raw[int(Axis::x)], (k * 97) % 1024);
    EXPECT_EQ(s.buttons, uint64_t(1) << (k % 12));
  }
  writer.join();

  // Unplugged mid-read: lost, and the kernel says it left.
  std::thread unplug([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    gadget.unplug();
  });
  hid::HidRead r;
  for (int k = 0; k < 50; ++k) {
    uint8_t buf[64];
    r = raw->read(buf, 100);
    if (r.status != hid::HidIo::timeout) break;
  }
  unplug.join();
  EXPECT_EQ(r.status, hid::HidIo::lost);
  ASSERT_TRUE(wait_for(*hotplug, HotplugEvent::Kind::left, HotplugEvent::Node::usb_device, &e));
  EXPECT_EQ(e.vendor_id, 0x046D);
  raw.reset();

  // Plugged back: it arrives again and reads again.
  gadget.plug();
  ASSERT_TRUE(wait_for(*hotplug, HotplugEvent::Kind::arrived, HotplugEvent::Node::usb_device, &e));
  const std::string again = libusb_path_of(0x046D, 0xC215);
  ASSERT_FALSE(again.empty());
  auto t = hid::open_hid(hid::HidBackend::libusb, again);
  std::thread w([&] { gadget.send(stick_report(dev, 3)); });
  uint8_t buf[64];
  const hid::HidRead back = t->read(buf, 3000);
  w.join();
  ASSERT_EQ(back.status, hid::HidIo::ok);
  EXPECT_EQ(buf[0], stick_report(dev, 3)[0]);
}

TEST(KernelUsb, LibusbHotplugEnumeratesPresentDevices) {
  REQUIRE_GADGET();
  auto uevents = usb::open_uevent_hotplug();
  UsbHidGadget gadget(0x1209, 0x0002, mocks::space_navigator_descriptor(), 7);
  gadget.plug();
  HotplugEvent e;
  ASSERT_TRUE(wait_for(*uevents, HotplugEvent::Kind::arrived, HotplugEvent::Node::usb_device, &e));
  // Debian's libusb learns of later arrivals from udevd, which the guest does not run (see
  // shared/notes/kernel-tier.md); devices present at registration are reported at once.
  auto hotplug = usb::open_libusb_hotplug();
  bool seen = false;
  for (int k = 0; k < 20 && !seen; ++k) {
    seen = hotplug->next(&e, 100) && e.vendor_id == 0x1209 && e.product_id == 0x0002;
  }
  EXPECT_TRUE(seen);
  EXPECT_EQ(e.kind, HotplugEvent::Kind::arrived);
  EXPECT_STREQ(e.name, "1-1");
}

}  // namespace
}  // namespace vista::kernel_tier
