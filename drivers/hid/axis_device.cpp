// Descriptor-driven decoding of joystick, gamepad and 6-DoF controller reports.
#include "drivers/hid/axis_device.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vista::hid {

const char* axis_name(Axis a) {
  static const char* names[] = {"X", "Y", "Z", "Rx", "Ry", "Rz", "Slider", "Dial", "Wheel"};
  return names[int(a)];
}

const char* device_class_name(DeviceClass c) {
  switch (c) {
    case DeviceClass::joystick:
      return "joystick";
    case DeviceClass::gamepad:
      return "gamepad";
    case DeviceClass::multi_axis:
      return "6-DoF controller";
    default:
      return "unknown";
  }
}

const char* report_status_name(ReportStatus s) {
  switch (s) {
    case ReportStatus::ok:
      return "ok";
    case ReportStatus::empty:
      return "empty report";
    case ReportStatus::unknown_report_id:
      return "unknown report ID";
    case ReportStatus::too_short:
      return "report shorter than its descriptor";
  }
  return "?";
}

SixDofMotion six_dof_motion(const AxisState& s) {
  SixDofMotion m;
  for (int k = 0; k < 3; ++k) {
    m.translation[k] = s.value[k];
    m.rotation[k] = s.value[3 + k];
  }
  return m;
}

AxisDevice::AxisDevice(ReportDescriptor descriptor, const std::string& where)
    : descriptor_(std::move(descriptor)) {
  switch (descriptor_.top_application) {
    case usage(page::generic_desktop, desktop::joystick):
      class_ = DeviceClass::joystick;
      break;
    case usage(page::generic_desktop, desktop::gamepad):
      class_ = DeviceClass::gamepad;
      break;
    case usage(page::generic_desktop, desktop::multi_axis):
      class_ = DeviceClass::multi_axis;
      break;
    default:
      class_ = DeviceClass::unknown;
  }
  const auto& fields = descriptor_.fields;
  for (int id = 0; id < 256; ++id) {
    input_bytes_[size_t(id)] = uint16_t(descriptor_.report_bytes(ReportKind::input, uint8_t(id)));
  }
  for (size_t fi = 0; fi < fields.size(); ++fi) {
    const ReportField& f = fields[fi];
    if (f.kind != ReportKind::input || f.is_constant()) continue;
    if (!f.is_variable()) {
      if (usage_page_of(f.usage_of_element(0)) == page::button ||
          (f.usage_range && usage_page_of(f.usage_min) == page::button)) {
        if (button_run_count_ < int(button_runs_.size()))
          button_runs_[button_run_count_++] = {int16_t(fi), true};
        const uint32_t top = f.usage_range ? f.usage_max : f.usages.empty() ? 0 : f.usages.back();
        button_count_ = std::max(button_count_, std::min(kMaxButtons, int(usage_id_of(top))));
      }
      continue;
    }
    bool has_buttons = false;
    for (int e = 0; e < f.count; ++e) {
      const uint32_t u = f.usage_of_element(e);
      if (usage_page_of(u) == page::generic_desktop) {
        const uint16_t id = usage_id_of(u);
        if (id >= desktop::x && id <= desktop::wheel && axes_[id - desktop::x].field < 0) {
          axes_[id - desktop::x] = {int16_t(fi), uint16_t(e)};
        } else if (id == desktop::hat_switch && hat_.field < 0) {
          hat_ = {int16_t(fi), uint16_t(e)};
        }
      } else if (usage_page_of(u) == page::button && usage_id_of(u) >= 1) {
        has_buttons = true;
        button_count_ = std::max(button_count_, std::min(kMaxButtons, int(usage_id_of(u))));
      }
    }
    if (has_buttons && button_run_count_ < int(button_runs_.size())) {
      button_runs_[button_run_count_++] = {int16_t(fi), false};
    }
  }
  bool any_axis = false;
  for (int a = 0; a < kAxisCount; ++a) {
    if (axes_[a].field < 0) continue;
    any_axis = true;
    const ReportField& f = fields[size_t(axes_[a].field)];
    calibration_[a].min = double(f.logical_min);
    calibration_[a].max = double(f.logical_max);
    calibration_[a].centre = 0.5 * (double(f.logical_min) + double(f.logical_max));
  }
  if (!any_axis && hat_.field < 0 && button_count_ == 0) {
    throw InputError(where, "the report descriptor declares no axes, hat switch or buttons");
  }
}

void AxisDevice::set_dead_zone(double fraction) {
  for (auto& c : calibration_) c.dead_zone = std::clamp(fraction, 0.0, 0.9);
}

float AxisDevice::calibrated(int axis, int64_t raw) const {
  const AxisCalibration& c = calibration_[axis];
  const double v = double(raw);
  double n;
  if (v >= c.centre)
    n = c.max > c.centre ? (v - c.centre) / (c.max - c.centre) : 0.0;
  else
    n = c.centre > c.min ? (v - c.centre) / (c.centre - c.min) : 0.0;
  n = std::clamp(n, -1.0, 1.0);
  const double dz = std::clamp(c.dead_zone, 0.0, 0.9);
  if (std::abs(n) <= dz)
    n = 0;
  else
    n = std::copysign((std::abs(n) - dz) / (1 - dz), n);
  return float(c.invert ? -n : n);
}

ReportStatus AxisDevice::decode(std::span<const uint8_t> report, int64_t t_ns,
                                AxisState* state) const {
  const ReportView view = split_report(report, descriptor_.uses_report_ids);
  if (!view.ok) return ReportStatus::empty;
  const size_t need = input_bytes_[view.report_id];
  if (need == 0) return ReportStatus::unknown_report_id;
  if (view.data.size() < need) return ReportStatus::too_short;
  const auto& fields = descriptor_.fields;
  for (int a = 0; a < kAxisCount; ++a) {
    if (axes_[a].field < 0) continue;
    const ReportField& f = fields[size_t(axes_[a].field)];
    if (f.report_id != view.report_id) continue;
    int64_t v;
    if (!field_value(view.data, f, axes_[a].element, &v)) continue;
    if (v < f.logical_min || v > f.logical_max) {
      if (f.flags & flag::null_state) continue;  // "no data": keep the last value
      ++state->out_of_range;
      v = std::clamp(v, f.logical_min, f.logical_max);
    }
    state->raw[a] = int32_t(v);
    state->value[a] = calibrated(a, v);
  }
  if (hat_.field >= 0 && fields[size_t(hat_.field)].report_id == view.report_id) {
    const ReportField& f = fields[size_t(hat_.field)];
    int64_t v;
    if (field_value(view.data, f, hat_.element, &v)) {
      const int64_t positions = f.logical_max - f.logical_min + 1;
      if (v < f.logical_min || v > f.logical_max || positions <= 0)
        state->hat = -1;
      else
        state->hat = int((v - f.logical_min) * 8 / positions);
    }
  }
  bool buttons_here = false;
  uint64_t buttons = 0;
  for (int r = 0; r < button_run_count_; ++r) {
    const ReportField& f = fields[size_t(button_runs_[r].field)];
    if (f.report_id != view.report_id) continue;
    buttons_here = true;
    for (int e = 0; e < f.count; ++e) {
      int64_t v;
      if (!field_value(view.data, f, e, &v)) break;
      uint32_t u;
      if (button_runs_[r].array) {
        u = f.usage_of_array_value(v);
      } else {
        u = v != 0 ? f.usage_of_element(e) : 0;
      }
      const int id = usage_id_of(u);
      if (usage_page_of(u) == page::button && id >= 1 && id <= kMaxButtons) {
        buttons |= 1ull << (id - 1);
      }
    }
  }
  if (buttons_here) state->buttons = buttons;
  state->t_ns = t_ns;
  ++state->reports;
  return ReportStatus::ok;
}

size_t AxisDevice::encode(const AxisState& state, uint8_t report_id, std::span<uint8_t> out) const {
  const size_t data_bytes = input_bytes_[report_id];
  const size_t prefix = descriptor_.uses_report_ids ? 1 : 0;
  if (data_bytes == 0 || out.size() < data_bytes + prefix) return 0;
  std::fill(out.begin(), out.begin() + std::ptrdiff_t(data_bytes + prefix), uint8_t(0));
  if (prefix) out[0] = report_id;
  const auto data = out.subspan(prefix, data_bytes);
  const auto& fields = descriptor_.fields;
  for (int a = 0; a < kAxisCount; ++a) {
    if (axes_[a].field < 0 || fields[size_t(axes_[a].field)].report_id != report_id) continue;
    put_field_value(data, fields[size_t(axes_[a].field)], axes_[a].element, state.raw[a]);
  }
  if (hat_.field >= 0 && fields[size_t(hat_.field)].report_id == report_id) {
    const ReportField& f = fields[size_t(hat_.field)];
    const int64_t positions = f.logical_max - f.logical_min + 1;
    const int64_t v = state.hat < 0 ? f.logical_max + 1 : f.logical_min + state.hat * positions / 8;
    put_field_value(data, f, hat_.element, v);
  }
  for (int r = 0; r < button_run_count_; ++r) {
    const ReportField& f = fields[size_t(button_runs_[r].field)];
    if (f.report_id != report_id) continue;
    if (button_runs_[r].array) {
      int slot = 0;
      for (int b = 0; b < kMaxButtons && slot < f.count; ++b) {
        if (!((state.buttons >> b) & 1)) continue;
        int64_t v;
        if (f.array_value_of_usage(usage(page::button, uint16_t(b + 1)), &v))
          put_field_value(data, f, slot++, v);
      }
    } else {
      for (int e = 0; e < f.count; ++e) {
        const uint32_t u = f.usage_of_element(e);
        const int id = usage_id_of(u);
        if (usage_page_of(u) == page::button && id >= 1 && id <= kMaxButtons) {
          put_field_value(data, f, e, (state.buttons >> (id - 1)) & 1);
        }
      }
    }
  }
  return data_bytes + prefix;
}

}  // namespace vista::hid
