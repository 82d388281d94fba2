// What a HID device is: the prober table of named reference devices by vendor and product id,
// and a classification from the report descriptor for everything else.
#pragma once

#include <cstdint>
#include <span>
#include <string>

namespace vista::hid {

enum class DeviceKind : uint8_t { unknown, joystick, gamepad, six_dof, imu_tracker, pose_tracker };
const char* device_kind_name(DeviceKind k);

struct KnownDevice {
  uint16_t vendor_id, product_id;
  const char* name;
  DeviceKind kind;
};
// The named devices (docs/devices.md); null when the ids are not in the table.
const KnownDevice* find_known_device(uint16_t vendor_id, uint16_t product_id);
std::span<const KnownDevice> known_devices();

// From the descriptor: Joystick / Game Pad / Multi-axis application collections, Vista's pose
// tracker layout, or a DK1-style IMU tracker (vendor page, 61-byte input report 1).
DeviceKind classify_descriptor(std::span<const uint8_t> descriptor);

// The table's kind when the ids are known, else the descriptor's.
DeviceKind device_kind(uint16_t vendor_id, uint16_t product_id, std::span<const uint8_t> descriptor);

}  // namespace vista::hid
