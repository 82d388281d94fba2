// The steering functions: every control ends in steer(), the one place with units and limits.
#include "firmware-host/session/steering.h"

#include <algorithm>
#include <cmath>
#include <glm/gtx/rotate_vector.hpp>

namespace vista {
namespace {

constexpr double kMaxElevationDeg = 85.0;

double elevation_deg(const OrbitView& v) {
  return glm::degrees(std::asin(std::clamp(glm::dot(v.from_target, v.up), -1.0, 1.0)));
}

double wrap_degrees(double a) {
  a = std::fmod(a, 360.0);
  return a < 0.0 ? a + 360.0 : a;
}

// Opens or closes a jaw pair symmetrically about its centre, within the limits.
bool widen(double& lo, double& hi, double amount, const SteeringLimits& l) {
  const double centre = 0.5 * (lo + hi);
  const double width = std::clamp(hi - lo + amount, l.min_field_mm, l.max_field_mm);
  const double nlo = std::max(centre - 0.5 * width, -l.max_jaw_mm);
  const double nhi = std::min(centre + 0.5 * width, l.max_jaw_mm);
  if (nlo == lo && nhi == hi) return false;
  lo = nlo;
  hi = nhi;
  return true;
}

bool scale_by(double& v, double efolds, const SteeringLimits& l) {
  const double n = std::clamp(v * std::exp(efolds), l.min_scale, l.max_scale);
  if (n == v) return false;
  v = n;
  return true;
}

double axis_value(const hid::AxisState& s, int axis) {
  if (axis < hid::kAxisCount) return s.value[size_t(axis)];
  if (s.hat < 0) return 0.0;
  // Hat position in eighths clockwise from up: x = sin, y = cos, rounded to -1, 0, 1.
  const double a = s.hat * (M_PI / 4.0);
  const double v = axis == hid::kAxisCount ? std::sin(a) : std::cos(a);
  return std::abs(v) < 0.3 ? 0.0 : (v > 0 ? 1.0 : -1.0);
}

}  // namespace

glm::dvec3 OrbitView::eye() const {
  glm::dvec3 right0 = glm::cross(from_target, up);
  // Looking straight along the up axis: any horizontal axis will do for pitch.
  if (glm::length(right0) < 1e-9) right0 = glm::cross(from_target, glm::dvec3(1, 0, 0));
  if (glm::length(right0) < 1e-9) right0 = glm::cross(from_target, glm::dvec3(0, 1, 0));
  right0 = glm::normalize(right0);
  const double el = elevation_deg(*this);
  const double pitch = std::clamp(pitch_deg, -kMaxElevationDeg - el, kMaxElevationDeg - el);
  glm::dvec3 d = glm::rotate(from_target, glm::radians(pitch), right0);  // + raises the eye
  d = glm::rotate(d, glm::radians(yaw_deg), up);
  return target + distance_mm * d;
}

Camera orbit_camera(const OrbitView& v, int width, int height) {
  if (v.projection == Camera::Projection::orthographic)
    return orthographic_camera(v.eye(), v.target, v.up,
                               v.height_mm * v.distance_mm / v.base_distance_mm, width, height);
  return perspective_camera(v.eye(), v.target, v.up, v.fov_deg, width, height);
}

SteeringState initial_steering(const SceneDescription& scene, const std::vector<Beam>& beams) {
  SteeringState s;
  s.beam_count = int(std::min<size_t>(beams.size(), kMaxSessionBeams));
  for (int b = 0; b < s.beam_count; ++b) s.beams[size_t(b)] = beams[size_t(b)];
  const CameraDescription& c = scene.camera;
  OrbitView& o = s.orbit;
  o.target = c.target;
  const glm::dvec3 d = c.eye - c.target;
  o.distance_mm = o.base_distance_mm = glm::length(d);
  o.from_target = d / o.distance_mm;
  o.up = glm::normalize(c.up);  // elevation is measured against the scene's own up axis
  o.fov_deg = c.fov_deg;
  o.projection = c.projection;
  o.height_mm = c.height_mm;
  s.mode = scene.mode;
  s.cut_plane_visible = scene.cut_plane.has_value();
  return s;
}

double steer_value(const SteeringState& s, SteerTarget t) {
  const Beam* b = s.beam_count > 0 ? &s.beams[size_t(s.selected_beam)] : nullptr;
  switch (t) {
    case SteerTarget::beam_gantry:
      return b ? b->gantry_deg : 0.0;
    case SteerTarget::beam_collimator:
      return b ? b->collimator_deg : 0.0;
    case SteerTarget::beam_field_x:
      return b ? b->x2_mm - b->x1_mm : 0.0;
    case SteerTarget::beam_field_y:
      return b ? b->y2_mm - b->y1_mm : 0.0;
    case SteerTarget::beam_field:
      return b ? 0.5 * (b->x2_mm - b->x1_mm + b->y2_mm - b->y1_mm) : 0.0;
    case SteerTarget::beam_iso_x:
      return b ? b->isocentre.x : 0.0;
    case SteerTarget::beam_iso_y:
      return b ? b->isocentre.y : 0.0;
    case SteerTarget::beam_iso_z:
      return b ? b->isocentre.z : 0.0;
    case SteerTarget::beam_weight:
      return b ? b->weight : 0.0;
    case SteerTarget::cut_plane_offset:
      return s.cut_offset_mm;
    case SteerTarget::camera_yaw:
      return s.orbit.yaw_deg;
    case SteerTarget::camera_pitch:
      return s.orbit.pitch_deg;
    case SteerTarget::camera_zoom:
      return s.orbit.distance_mm;
    case SteerTarget::dose_isovalue:
      return s.iso_scale;
    case SteerTarget::contour_scale:
      return s.contour_scale;
    case SteerTarget::none:
      break;
  }
  return 0.0;
}

bool steer(SteerTarget t, double amount, SteeringState& s, const SteeringLimits& l) {
  if (amount == 0.0 || !std::isfinite(amount)) return false;
  bool changed = false;
  Beam* b = s.beam_count > 0 ? &s.beams[size_t(s.selected_beam)] : nullptr;
  auto move = [&](double& v, double n) {
    if (n == v) return;
    v = n;
    changed = true;
  };
  switch (t) {
    case SteerTarget::beam_gantry:
      if (b) move(b->gantry_deg, wrap_degrees(b->gantry_deg + amount));
      break;
    case SteerTarget::beam_collimator:
      if (b) move(b->collimator_deg, wrap_degrees(b->collimator_deg + amount));
      break;
    case SteerTarget::beam_field_x:
      if (b) changed = widen(b->x1_mm, b->x2_mm, amount, l);
      break;
    case SteerTarget::beam_field_y:
      if (b) changed = widen(b->y1_mm, b->y2_mm, amount, l);
      break;
    case SteerTarget::beam_field:
      if (b) {
        changed = widen(b->x1_mm, b->x2_mm, amount, l);
        changed = widen(b->y1_mm, b->y2_mm, amount, l) || changed;
      }
      break;
    case SteerTarget::beam_iso_x:
      if (b) move(b->isocentre.x, b->isocentre.x + amount);
      break;
    case SteerTarget::beam_iso_y:
      if (b) move(b->isocentre.y, b->isocentre.y + amount);
      break;
    case SteerTarget::beam_iso_z:
      if (b) move(b->isocentre.z, b->isocentre.z + amount);
      break;
    case SteerTarget::beam_weight:
      if (b) move(b->weight, std::clamp(b->weight + amount, 0.0, l.max_weight));
      break;
    case SteerTarget::cut_plane_offset:
      move(s.cut_offset_mm,
           std::clamp(s.cut_offset_mm + amount, -l.max_cut_offset_mm, l.max_cut_offset_mm));
      break;
    case SteerTarget::camera_yaw:
      move(s.orbit.yaw_deg, wrap_degrees(s.orbit.yaw_deg + amount));
      break;
    case SteerTarget::camera_pitch: {
      const double el = elevation_deg(s.orbit);
      move(s.orbit.pitch_deg,
           std::clamp(s.orbit.pitch_deg + amount, -kMaxElevationDeg - el, kMaxElevationDeg - el));
      break;
    }
    case SteerTarget::camera_zoom:
      move(s.orbit.distance_mm, std::clamp(s.orbit.distance_mm * std::exp(amount),
                                           l.min_distance_mm, l.max_distance_mm));
      break;
    case SteerTarget::dose_isovalue:
      changed = scale_by(s.iso_scale, amount, l);
      break;
    case SteerTarget::contour_scale:
      changed = scale_by(s.contour_scale, amount, l);
      break;
    case SteerTarget::none:
      break;
  }
  if (changed) ++s.version;
  return changed;
}

bool set_value(SteerTarget t, double value, SteeringState& s, const SteeringLimits& l) {
  if (!std::isfinite(value)) return false;
  const double now = steer_value(s, t);
  const bool efolds = t == SteerTarget::camera_zoom || t == SteerTarget::dose_isovalue ||
                      t == SteerTarget::contour_scale;
  if (efolds) return value > 0.0 && now > 0.0 && steer(t, std::log(value / now), s, l);
  return steer(t, value - now, s, l);
}

bool apply_action(SteerAction a, SteeringState& s, const SteeringState& initial) {
  switch (a) {
    case SteerAction::next_beam:
    case SteerAction::previous_beam:
      if (s.beam_count < 2) return false;
      s.selected_beam =
          (s.selected_beam + (a == SteerAction::next_beam ? 1 : s.beam_count - 1)) % s.beam_count;
      break;
    case SteerAction::next_mode:
      s.mode = RenderMode((int(s.mode) + 1) % 4);
      break;
    case SteerAction::reset_view:
      s.orbit = initial.orbit;
      s.cut_offset_mm = initial.cut_offset_mm;
      s.cut_tilt = initial.cut_tilt;
      s.iso_scale = initial.iso_scale;
      s.contour_scale = initial.contour_scale;
      break;
    case SteerAction::toggle_cut_plane:
      if (!initial.cut_plane_visible) return false;  // the scene has none
      s.cut_plane_visible = !s.cut_plane_visible;
      break;
    case SteerAction::none:
      return false;
  }
  ++s.version;
  return true;
}

bool apply_joystick(const ControlsDescription& c, const hid::AxisState& now,
                    uint64_t previous_buttons, double dt_s, SteeringState& s,
                    const SteeringState& initial, const SteeringLimits& limits) {
  bool changed = false;
  for (const AxisBinding& b : c.axes)
    changed = steer(b.target, b.rate * axis_value(now, b.axis) * dt_s, s, limits) || changed;
  const uint64_t pressed = now.buttons & ~previous_buttons;
  for (const ButtonBinding& b : c.buttons)
    if (pressed >> (b.button - 1) & 1u) changed = apply_action(b.action, s, initial) || changed;
  if (changed) s.input_t_ns = now.t_ns;
  return changed;
}

bool apply_six_dof(const ControlsDescription& c, const hid::SixDofMotion& m, double dt_s,
                   SteeringState& s, const SteeringLimits& limits) {
  const double mm = c.six_dof_mm_per_s * dt_s, deg = c.six_dof_deg_per_s * dt_s;
  bool changed = false;
  if (c.six_dof == ControlsDescription::SixDof::camera) {
    // Pushing the cap (+z: a SpaceNavigator reports down as positive) moves the camera in,
    // twist (rotation z) yaws, tilt (rotation x) pitches.
    changed = steer(SteerTarget::camera_zoom,
                    -mm * m.translation[2] / std::max(s.orbit.distance_mm, 1.0), s, limits);
    changed = steer(SteerTarget::camera_yaw, deg * m.rotation[2], s, limits) || changed;
    changed = steer(SteerTarget::camera_pitch, deg * m.rotation[0], s, limits) || changed;
  } else if (c.six_dof == ControlsDescription::SixDof::cut_plane) {
    changed = steer(SteerTarget::cut_plane_offset, mm * m.translation[2], s, limits);
    const glm::dvec3 w = glm::radians(deg) * glm::dvec3(m.rotation[0], m.rotation[1], 0.0);
    const double angle = glm::length(w);
    if (angle > 0.0) {
      s.cut_tilt = glm::normalize(glm::angleAxis(angle, w / angle) * s.cut_tilt);
      ++s.version;
      changed = true;
    }
  }
  return changed;
}

bool beam_differs(const Beam& a, const Beam& b) {
  return a.isocentre != b.isocentre || a.gantry_deg != b.gantry_deg ||
         a.collimator_deg != b.collimator_deg || a.couch_deg != b.couch_deg || a.x1_mm != b.x1_mm ||
         a.x2_mm != b.x2_mm || a.y1_mm != b.y1_mm || a.y2_mm != b.y2_mm || a.weight != b.weight;
}

}  // namespace vista
