// The key table and the mouse mapping.
#include "firmware-host/session/window_controls.h"

namespace vista {
namespace {

constexpr ControlCommand act(SteerAction a) {
  return {ControlCommand::Kind::action, SteerTarget::none, a, 0};
}
constexpr ControlCommand nudge(SteerTarget t, double v) {
  return {ControlCommand::Kind::steer, t, SteerAction::none, v};
}

}  // namespace

const std::array<KeyBinding, 15>& key_bindings() {
  static const std::array<KeyBinding, 15> keys = {{
      {'n', act(SteerAction::next_beam), "next beam"},
      {'b', act(SteerAction::previous_beam), "previous beam"},
      {'g', nudge(SteerTarget::beam_gantry, 5), "gantry +5 deg"},
      {'h', nudge(SteerTarget::beam_gantry, -5), "gantry -5 deg"},
      {'k', nudge(SteerTarget::beam_collimator, 5), "collimator +5 deg"},
      {'l', nudge(SteerTarget::beam_collimator, -5), "collimator -5 deg"},
      {'w', nudge(SteerTarget::beam_field, 5), "field +5 mm"},
      {'s', nudge(SteerTarget::beam_field, -5), "field -5 mm"},
      {'u', nudge(SteerTarget::cut_plane_offset, 5), "cut plane +5 mm"},
      {'d', nudge(SteerTarget::cut_plane_offset, -5), "cut plane -5 mm"},
      {'i', nudge(SteerTarget::dose_isovalue, 0.05), "dose isovalues +5 %"},
      {'o', nudge(SteerTarget::dose_isovalue, -0.05), "dose isovalues -5 %"},
      {'m', act(SteerAction::next_mode), "rendering mode"},
      {'c', act(SteerAction::toggle_cut_plane), "cut plane on/off"},
      {'r', act(SteerAction::reset_view), "reset view"},
  }};
  return keys;
}

int window_commands(const WindowInput& in, std::array<ControlCommand, 4>& out) {
  int n = 0;
  if (in.drag_x != 0) out[size_t(n++)] = nudge(SteerTarget::camera_yaw, -0.3 * in.drag_x);
  if (in.drag_y != 0) out[size_t(n++)] = nudge(SteerTarget::camera_pitch, 0.3 * in.drag_y);
  if (in.wheel != 0) out[size_t(n++)] = nudge(SteerTarget::camera_zoom, -0.1 * in.wheel);
  for (const KeyBinding& k : key_bindings())
    if (in.key == k.key) out[size_t(n++)] = k.command;
  return n;
}

}  // namespace vista
