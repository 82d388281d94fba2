// Joysticks, gamepads and 6-DoF controllers of any layout: the descriptor says where each axis,
// hat switch and button lives; reports decode into one calibrated state without allocating.
#pragma once

#include <array>
#include <cstdint>
#include <span>
#include <string>

#include "drivers/hid/report_descriptor.h"

namespace vista::hid {

// The Generic Desktop axes, in usage order (X = 0x30 ... Wheel = 0x38).
enum class Axis : uint8_t { x, y, z, rx, ry, rz, slider, dial, wheel };
constexpr int kAxisCount = 9;
constexpr int kMaxButtons = 64;
const char* axis_name(Axis a);

enum class DeviceClass : uint8_t { unknown, joystick, gamepad, multi_axis };
const char* device_class_name(DeviceClass c);

// Logical units as the device reports them. Values between centre - dead_zone*(centre-min)
// and centre + dead_zone*(max-centre) read 0; the rest is rescaled so the output is continuous.
struct AxisCalibration {
  double min = 0, centre = 0, max = 0;
  double dead_zone = 0;  // fraction of each half-range, 0..0.9
  bool invert = false;
};

enum class ReportStatus : uint8_t {
  ok,
  empty,              // zero-length report
  unknown_report_id,  // no input fields for this ID
  too_short,          // fewer bytes than the descriptor's report
};
const char* report_status_name(ReportStatus s);

struct AxisState {
  int64_t t_ns = 0;                       // when the last report arrived
  std::array<float, kAxisCount> value{};  // calibrated, -1..1
  std::array<int32_t, kAxisCount> raw{};  // logical units as reported
  int hat = -1;                           // -1 centred, else 0 = up, clockwise in eighths
  uint64_t buttons = 0;                   // bit k = button k+1
  uint32_t reports = 0;                   // reports decoded
  uint32_t out_of_range = 0;              // values outside the logical range (clamped)
};

// A 6-DoF controller's view of the state: translation X, Y, Z and rotation Rx, Ry, Rz.
struct SixDofMotion {
  std::array<float, 3> translation{}, rotation{};
};
SixDofMotion six_dof_motion(const AxisState& s);

class AxisDevice {
 public:
  // Throws InputError (with `where`) if the descriptor has no axis, hat or button inputs.
  explicit AxisDevice(ReportDescriptor descriptor, const std::string& where = "HID device");

  DeviceClass device_class() const { return class_; }
  bool has_axis(Axis a) const { return axes_[int(a)].field >= 0; }
  bool has_hat() const { return hat_.field >= 0; }
  int button_count() const { return button_count_; }
  const ReportDescriptor& descriptor() const { return descriptor_; }
  const AxisCalibration& calibration(Axis a) const { return calibration_[int(a)]; }
  // Defaults come from the logical range (centre at its midpoint, no dead zone).
  void set_calibration(Axis a, const AxisCalibration& c) { calibration_[int(a)] = c; }
  void set_dead_zone(double fraction);  // every centred axis

  // Updates only the controls this report carries; nothing changes when the status is not ok.
  // Allocation-free: safe on a device thread.
  ReportStatus decode(std::span<const uint8_t> report, int64_t t_ns, AxisState* state) const;

  // Encodes a state into an input report with the given ID (fakes, uhid tests); returns its
  // length including the ID byte when IDs are used, 0 if the buffer is too small.
  size_t encode(const AxisState& state, uint8_t report_id, std::span<uint8_t> out) const;

 private:
  struct Slot {
    int16_t field = -1;
    uint16_t element = 0;
  };
  struct ButtonRun {
    int16_t field = -1;
    bool array = false;
  };
  float calibrated(int axis, int64_t raw) const;

  ReportDescriptor descriptor_;
  DeviceClass class_ = DeviceClass::unknown;
  std::array<Slot, kAxisCount> axes_{};
  Slot hat_{};
  std::array<ButtonRun, 16> button_runs_{};
  int button_run_count_ = 0;
  int button_count_ = 0;
  std::array<AxisCalibration, kAxisCount> calibration_{};
  // Input report data sizes by report ID, from the descriptor once rather than per report.
  std::array<uint16_t, 256> input_bytes_{};
};

}  // namespace vista::hid
