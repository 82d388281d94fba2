// The prober table and descriptor classification.
#include "drivers/hid/known_devices.h"

#include "core/error.h"
#include "drivers/hid/imu_tracker_packet.h"
#include "drivers/hid/pose_tracker_report.h"
#include "drivers/hid/report_descriptor.h"

namespace vista::hid {
namespace {

constexpr KnownDevice kKnown[] = {
    {0x046D, 0xC215, "Logitech Extreme 3D Pro", DeviceKind::joystick},
    {0x046D, 0xC626, "3Dconnexion SpaceNavigator", DeviceKind::six_dof},
    {0x256F, 0xC635, "3Dconnexion SpaceMouse Compact", DeviceKind::six_dof},
    {0x2833, 0x0001, "Oculus Rift DK1 tracker", DeviceKind::imu_tracker},
    {0x1209, 0x5650, "Vista pose tracker (reference layout, pid.codes test id)", DeviceKind::pose_tracker},
};

}  // namespace

const char* device_kind_name(DeviceKind k) {
  switch (k) {
    case DeviceKind::joystick: return "joystick";
    case DeviceKind::gamepad: return "gamepad";
    case DeviceKind::six_dof: return "6-DoF controller";
    case DeviceKind::imu_tracker: return "IMU head tracker";
    case DeviceKind::pose_tracker: return "pose tracker";
    default: return "other";
  }
}

const KnownDevice* find_known_device(uint16_t vendor_id, uint16_t product_id) {
  for (const KnownDevice& d : kKnown) {
    if (d.vendor_id == vendor_id && d.product_id == product_id) return &d;
  }
  return nullptr;
}

std::span<const KnownDevice> known_devices() { return kKnown; }

DeviceKind classify_descriptor(std::span<const uint8_t> bytes) {
  ReportDescriptor d;
  try {
    d = parse_report_descriptor(bytes);
  } catch (const InputError&) {
    return DeviceKind::unknown;
  }
  switch (d.top_application) {
    case usage(page::generic_desktop, desktop::joystick): return DeviceKind::joystick;
    case usage(page::generic_desktop, desktop::gamepad): return DeviceKind::gamepad;
    case usage(page::generic_desktop, desktop::multi_axis): return DeviceKind::six_dof;
    default: break;
  }
  try {
    PoseTrackerDecoder probe(d);
    return DeviceKind::pose_tracker;
  } catch (const InputError&) {
  }
  if (usage_page_of(d.top_application) >= page::vendor_first &&
      d.report_bytes(ReportKind::input, kImuSensorReportId) + 1 == kImuSensorReportSize) {
    return DeviceKind::imu_tracker;
  }
  return DeviceKind::unknown;
}

DeviceKind device_kind(uint16_t vendor_id, uint16_t product_id, std::span<const uint8_t> descriptor) {
  if (const KnownDevice* k = find_known_device(vendor_id, product_id)) return k->kind;
  return classify_descriptor(descriptor);
}

}  // namespace vista::hid
