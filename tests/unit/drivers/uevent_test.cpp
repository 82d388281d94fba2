// Kernel uevent messages, as the kernel broadcasts them for a USB device and a hidraw node,
// parse into the fields hotplug needs; udevd's own messages and junk are refused.
#include <gtest/gtest.h>

#include <string>

#include "drivers/usb/uevent.h"

namespace vista::usb {
namespace {

std::string message(std::initializer_list<const char*> parts) {
  std::string m;
  for (const char* p : parts) {
    m += p;
    m += '\0';
  }
  return m;
}

TEST(Uevent, UsbDeviceArrival) {
  const std::string m =
      message({"add@/devices/platform/dummy_hcd.0/usb1/1-1", "ACTION=add",
               "DEVPATH=/devices/platform/dummy_hcd.0/usb1/1-1", "SUBSYSTEM=usb", "MAJOR=189",
               "MINOR=1", "DEVNAME=bus/usb/001/002", "DEVTYPE=usb_device", "PRODUCT=46d/c215/100",
               "TYPE=0/0/0", "BUSNUM=001", "DEVNUM=002", "SEQNUM=1234"});
  Uevent u;
  ASSERT_TRUE(parse_uevent(m, &u));
  EXPECT_EQ(u.action, UeventAction::add);
  EXPECT_TRUE(u.is_usb_device());
  EXPECT_EQ(u.vendor_id, 0x046D);
  EXPECT_EQ(u.product_id, 0xC215);
  EXPECT_EQ(u.busnum, 1);
  EXPECT_EQ(u.devnum, 2);
  EXPECT_EQ(u.devname, "bus/usb/001/002");
  EXPECT_EQ(u.devpath.substr(u.devpath.rfind('/') + 1), "1-1");
}

TEST(Uevent, HidrawRemovalAndInterfaceEvents) {
  // Uevent's fields view the message, so each message outlives its use.
  Uevent u;
  const std::string removal =
      message({"remove@/devices/virtual/misc/uhid/0003:1209:C215.0001/hidraw/hidraw0",
               "ACTION=remove", "SUBSYSTEM=hidraw", "DEVNAME=hidraw0"});
  ASSERT_TRUE(parse_uevent(removal, &u));
  EXPECT_EQ(u.action, UeventAction::remove);
  EXPECT_EQ(u.subsystem, "hidraw");
  EXPECT_EQ(u.devname, "hidraw0");
  EXPECT_FALSE(u.is_usb_device());
  const std::string bind = message({"bind@/devices/x/1-1/1-1:1.0", "ACTION=bind", "SUBSYSTEM=usb",
                                    "DEVTYPE=usb_interface", "PRODUCT=46d/zz/1"});
  ASSERT_TRUE(parse_uevent(bind, &u));
  EXPECT_EQ(u.action, UeventAction::bind);
  EXPECT_FALSE(u.is_usb_device());
  EXPECT_EQ(u.product_id, 0);  // malformed hex reads as 0
}

TEST(Uevent, RefusesUdevAndJunk) {
  Uevent u;
  EXPECT_FALSE(parse_uevent(std::string("libudev\0\xfe\xed\xca\xfe", 12), &u));
  EXPECT_FALSE(parse_uevent(std::string("no at sign"), &u));
  EXPECT_FALSE(parse_uevent(std::string("@nothing"), &u));
  EXPECT_FALSE(parse_uevent(std::string(), &u));
}

}  // namespace
}  // namespace vista::usb
