// Simulated devices for sessions without hardware: a head tracker whose pose is a function of
// time and a joystick driven by a script, both emitting real HID reports (through the same
// descriptors and decoders as hardware) behind the HID transport seam.
#pragma once

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "core/pose.h"
#include "drivers/hid/axis_device.h"
#include "drivers/hid/hid_transport.h"
#include "drivers/hid/pose_tracker_report.h"
#include "mocks/hid_replay_transport.h"

namespace vista::mocks {

// A seated viewer looking at a screen: sways side to side and turns the head a little.
struct HeadMotion {
  glm::dvec3 centre{0, 0, 600};  // mm, in the tracker's frame
  double sway_mm = 40, sway_hz = 0.2;
  double yaw_deg = 15, yaw_hz = 0.1;
  double pitch_deg = 6, pitch_hz = 0.17;
};
Pose simulated_head_pose(const HeadMotion& m, double t_s);

// Joystick keyframes: "TIME control=value ..." per line, '#' comments. Controls: the axes x y
// z rx ry rz slider dial wheel (-1..1, linear between keyframes), hat (C, N, NE, E, SE, S, SW,
// W, NW; held), buttonN (0 or 1; held). Times in seconds, increasing.
struct JoystickKeyframe {
  double t_s = 0;
  std::array<float, hid::kAxisCount> axis{};
  uint32_t axes_set = 0;  // bit per axis given on this line
  int hat = -2;           // -2: not given
  uint64_t buttons = 0, buttons_set = 0;
};
struct JoystickScript {
  std::vector<JoystickKeyframe> keys;
  double duration_s() const { return keys.empty() ? 0 : keys.back().t_s; }
  // Axes in -1..1, hat and buttons, at time t (held before the first and after the last key).
  hid::AxisState at(double t_s) const;
};
// Throws InputError naming "where:line" and the token at fault.
JoystickScript parse_joystick_script(std::string_view text, const std::string& where);
JoystickScript read_joystick_script(const std::string& path);

// Reports at a fixed rate from a function of time; ends after `duration_s` (0: never).
class SimulatedHidTransport : public hid::HidTransport {
 public:
  SimulatedHidTransport(hid::HidDeviceInfo info, std::span<const uint8_t> descriptor,
                        double rate_hz, double duration_s, Pacing pacing, int64_t start_ns);
  const hid::HidDeviceInfo& info() const override { return info_; }
  std::span<const uint8_t> report_descriptor() const override { return descriptor_; }
  hid::HidRead read(std::span<uint8_t> buffer, int timeout_ms) override;
  int write(std::span<const uint8_t> r) override { return int(r.size()); }
  int send_feature(std::span<const uint8_t> r) override { return int(r.size()); }
  int get_feature(std::span<uint8_t>) override { return -1; }
  std::string last_error() const override { return "simulated device"; }

 protected:
  // The report for time t (seconds since start); returns its length.
  virtual size_t make_report(double t_s, std::span<uint8_t> out) = 0;

 private:
  hid::HidDeviceInfo info_;
  std::vector<uint8_t> descriptor_;
  double period_s_, duration_s_;
  Pacing pacing_;
  int64_t start_ns_;
  uint64_t next_ = 0;
};

// The head tracker as a pose tracker in Vista's report layout (sensor 0), at 250 Hz.
class SimulatedHeadTracker final : public SimulatedHidTransport {
 public:
  SimulatedHeadTracker(HeadMotion motion, Pacing pacing, int64_t start_ns, double duration_s = 0);

 private:
  size_t make_report(double t_s, std::span<uint8_t> out) override;
  HeadMotion motion_;
  hid::PoseTrackerDecoder codec_;
};

// The script played as an Extreme 3D Pro (its descriptor and report layout) at 125 Hz.
class ScriptedJoystick final : public SimulatedHidTransport {
 public:
  ScriptedJoystick(JoystickScript script, Pacing pacing, int64_t start_ns);

 private:
  size_t make_report(double t_s, std::span<uint8_t> out) override;
  JoystickScript script_;
  hid::AxisDevice codec_;
};

}  // namespace vista::mocks
