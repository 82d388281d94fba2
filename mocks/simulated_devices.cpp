// Simulated head tracker and scripted joystick.
#include "mocks/simulated_devices.h"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/text_fields.h"
#include "mocks/reference_descriptors.h"

namespace vista::mocks {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr const char* kAxisNames[hid::kAxisCount] = {"x",  "y",      "z",    "rx",   "ry",
                                                     "rz", "slider", "dial", "wheel"};
constexpr const char* kHatNames[9] = {"C", "N", "NE", "E", "SE", "S", "SW", "W", "NW"};

}  // namespace

Pose simulated_head_pose(const HeadMotion& m, double t) {
  Pose p;
  p.position = m.centre + glm::dvec3(m.sway_mm * std::sin(2 * kPi * m.sway_hz * t),
                                     0.25 * m.sway_mm * std::sin(4 * kPi * m.sway_hz * t), 0);
  const double yaw = m.yaw_deg * kPi / 180 * std::sin(2 * kPi * m.yaw_hz * t);
  const double pitch = m.pitch_deg * kPi / 180 * std::sin(2 * kPi * m.pitch_hz * t);
  p.orientation =
      glm::angleAxis(yaw, glm::dvec3(0, 1, 0)) * glm::angleAxis(pitch, glm::dvec3(1, 0, 0));
  return p;
}

hid::AxisState JoystickScript::at(double t) const {
  hid::AxisState s;
  if (keys.empty()) return s;
  // Held controls: the last value given at or before t.
  for (const JoystickKeyframe& k : keys) {
    if (k.t_s > t && &k != &keys.front()) break;
    if (k.hat != -2) s.hat = k.hat;
    s.buttons = (s.buttons & ~k.buttons_set) | (k.buttons & k.buttons_set);
  }
  // Axes: linear between the keyframes that set them.
  for (int a = 0; a < hid::kAxisCount; ++a) {
    const JoystickKeyframe* before = nullptr;
    const JoystickKeyframe* after = nullptr;
    for (const JoystickKeyframe& k : keys) {
      if (!(k.axes_set >> a & 1)) continue;
      if (k.t_s <= t)
        before = &k;
      else if (!after)
        after = &k;
    }
    float v = 0;
    if (before && after) {
      const double f = (t - before->t_s) / (after->t_s - before->t_s);
      v = float(before->axis[a] + (after->axis[a] - before->axis[a]) * f);
    } else if (before) {
      v = before->axis[a];
    } else if (after) {
      v = after->axis[a];
    }
    s.value[a] = v;
  }
  return s;
}

JoystickScript parse_joystick_script(std::string_view text, const std::string& where) {
  JoystickScript script;
  size_t pos = 0;
  int line_no = 0;
  while (pos <= text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(pos, end - pos));
    pos = end + 1;
    ++line_no;
    if (const size_t hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string word;
    if (!(words >> word)) continue;
    const std::string at = where + ":" + std::to_string(line_no);
    JoystickKeyframe k;
    k.t_s = parse_number(word, at + ": time");
    if (k.t_s < 0 || (!script.keys.empty() && k.t_s <= script.keys.back().t_s)) {
      throw InputError(at, "keyframe times must increase from 0 ('" + word + "')");
    }
    while (words >> word) {
      const size_t eq = word.find('=');
      if (eq == std::string::npos)
        throw InputError(at, "expected control=value, got '" + word + "'");
      const std::string name = word.substr(0, eq), value = word.substr(eq + 1);
      bool known = false;
      for (int a = 0; a < hid::kAxisCount; ++a) {
        if (name != kAxisNames[a]) continue;
        const double v = parse_number(value, at + ": " + name);
        if (v < -1 || v > 1) throw InputError(at, name + "=" + value + " is outside -1..1");
        k.axis[a] = float(v);
        k.axes_set |= 1u << a;
        known = true;
      }
      if (name == "hat") {
        for (int h = 0; h < 9; ++h) {
          if (value == kHatNames[h]) k.hat = h - 1, known = true;
        }
        if (!known) throw InputError(at, "hat=" + value + " is not one of C N NE E SE S SW W NW");
      } else if (name.rfind("button", 0) == 0) {
        int b = 0;
        const auto [p, ec] = std::from_chars(name.data() + 6, name.data() + name.size(), b);
        if (ec != std::errc() || p != name.data() + name.size() || b < 1 || b > hid::kMaxButtons) {
          throw InputError(at, "no such button '" + name + "' (button1..button64)");
        }
        if (value != "0" && value != "1")
          throw InputError(at, name + "=" + value + " must be 0 or 1");
        k.buttons_set |= 1ull << (b - 1);
        if (value == "1") k.buttons |= 1ull << (b - 1);
        known = true;
      }
      if (!known) throw InputError(at, "unknown control '" + name + "'");
    }
    script.keys.push_back(k);
  }
  if (script.keys.empty()) throw InputError(where, "the joystick script has no keyframes");
  return script;
}

JoystickScript read_joystick_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open the joystick script");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_joystick_script(ss.str(), path);
}

SimulatedHidTransport::SimulatedHidTransport(hid::HidDeviceInfo info,
                                             std::span<const uint8_t> descriptor, double rate_hz,
                                             double duration_s, Pacing pacing, int64_t start_ns)
    : info_(std::move(info)),
      descriptor_(descriptor.begin(), descriptor.end()),
      period_s_(1.0 / rate_hz),
      duration_s_(duration_s),
      pacing_(pacing),
      start_ns_(start_ns) {}

hid::HidRead SimulatedHidTransport::read(std::span<uint8_t> buffer, int timeout_ms) {
  hid::HidRead r;
  const double t = double(next_) * period_s_;
  if (duration_s_ > 0 && t > duration_s_) {
    r.status = hid::HidIo::ended;
    return r;
  }
  const int64_t due = start_ns_ + int64_t(std::llround(t * 1e9));
  if (!wait_until_due(pacing_, due, timeout_ms)) return r;  // timeout
  r.size = make_report(t, buffer);
  r.status = r.size ? hid::HidIo::ok : hid::HidIo::error;
  r.t_ns = due;
  ++next_;
  return r;
}

SimulatedHeadTracker::SimulatedHeadTracker(HeadMotion motion, Pacing pacing, int64_t start_ns,
                                           double duration_s)
    : SimulatedHidTransport(
          {"simulated:head-tracker", 0, 0x1209, 0x5650, "Vista simulated head tracker", "SIM"},
          hid::pose_tracker_report_descriptor(), 250.0, duration_s, pacing, start_ns),
      motion_(motion),
      codec_(hid::parse_report_descriptor(hid::pose_tracker_report_descriptor())) {}

size_t SimulatedHeadTracker::make_report(double t_s, std::span<uint8_t> out) {
  hid::PoseReport r;
  r.sensor = 0;
  r.device_time_us = uint32_t(uint64_t(std::llround(t_s * 1e6)));
  r.pose = simulated_head_pose(motion_, t_s);
  return codec_.encode(r, true, out);
}

ScriptedJoystick::ScriptedJoystick(JoystickScript script, Pacing pacing, int64_t start_ns)
    : SimulatedHidTransport({"simulated:joystick", 0, 0x046D, 0xC215,
                             "Vista scripted joystick (Extreme 3D Pro layout)", "SIM"},
                            extreme_3d_pro_descriptor(), 125.0, script.duration_s() + 0.25, pacing,
                            start_ns),
      script_(std::move(script)),
      codec_(hid::parse_report_descriptor(extreme_3d_pro_descriptor())) {}

size_t ScriptedJoystick::make_report(double t_s, std::span<uint8_t> out) {
  hid::AxisState s = script_.at(t_s);
  // -1..1 back to the stick's logical units through its default calibration.
  for (int a = 0; a < hid::kAxisCount; ++a) {
    if (!codec_.has_axis(hid::Axis(a))) continue;
    const hid::AxisCalibration& c = codec_.calibration(hid::Axis(a));
    const double v = s.value[a];
    s.raw[a] = int32_t(std::lround(v >= 0 ? c.centre + v * (c.max - c.centre)
                                          : c.centre + v * (c.centre - c.min)));
  }
  return codec_.encode(s, 0, out);
}

}  // namespace vista::mocks
