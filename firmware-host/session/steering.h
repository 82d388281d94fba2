// What an interactive session steers (beams, camera orbit, cut plane, dose levels, mode) and
// the pure functions the joystick, 6-DoF controller, keys and control panel apply to it.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>
#include <vector>

#include "core/beam_geometry.h"
#include "drivers/hid/axis_device.h"
#include "io/scene_description.h"
#include "render/camera.h"

namespace vista {

inline constexpr int kMaxSessionBeams = 16;

// The camera as an orbit about a target: the scene camera's direction from the target turned
// by yaw about the scene's up axis, then raised by pitch, at a distance.
struct OrbitView {
  glm::dvec3 target{0.0}, up{0.0, 0.0, 1.0};
  glm::dvec3 from_target{0.0, -1.0, 0.0};  // unit, target -> eye at yaw = pitch = 0
  double yaw_deg = 0, pitch_deg = 0, distance_mm = 600;
  double fov_deg = 30;
  Camera::Projection projection = Camera::Projection::perspective;
  double height_mm = 300;  // orthographic: the image height at the scene's distance
  double base_distance_mm = 600;
  glm::dvec3 eye() const;
};
Camera orbit_camera(const OrbitView& v, int width, int height);

// A plain value (fixed capacity, no allocation when copied between preallocated slots).
struct SteeringState {
  uint64_t version = 0;  // bumped by every change
  int beam_count = 0, selected_beam = 0;
  std::array<Beam, kMaxSessionBeams> beams{};
  OrbitView orbit;
  bool cut_plane_visible = true;
  double cut_offset_mm = 0;                 // along the scene plane's normal
  glm::dquat cut_tilt{1, 0, 0, 0};          // applied to the scene plane's normal about its point
  double iso_scale = 1, contour_scale = 1;  // multiply the scene's dose values
  RenderMode mode = RenderMode::isosurface;
  int64_t input_t_ns = 0;  // device time of the newest input that changed the state
};

struct SteeringLimits {
  double min_field_mm = 10, max_field_mm = 400;  // jaw opening per axis
  double max_jaw_mm = 200;                       // any jaw from the central axis
  double max_cut_offset_mm = 200;                // from the scene's plane point
  double min_distance_mm = 50, max_distance_mm = 10000;
  double min_scale = 0.05, max_scale = 4;  // iso_scale and contour_scale
  double max_weight = 1e6;
};

SteeringState initial_steering(const SceneDescription& scene, const std::vector<Beam>& beams);

// The current value of a target (beam targets: the selected beam's), in its units; for the
// e-fold targets the scale itself.
double steer_value(const SteeringState& s, SteerTarget t);
// Moves a target by `amount` of its units (e-folds for zoom and scales), clamped to the
// limits; true when the state changed.
bool steer(SteerTarget t, double amount, SteeringState& s, const SteeringLimits& limits);
// Sets a target to a value (the control panel), as steer() by the difference.
bool set_value(SteerTarget t, double value, SteeringState& s, const SteeringLimits& limits);
bool apply_action(SteerAction a, SteeringState& s, const SteeringState& initial);

// Joystick: each bound axis moves its target at rate x deflection x dt; the hat reads as two
// axes (9: x, right positive; 10: y, up positive); buttons act when pressed (not held).
bool apply_joystick(const ControlsDescription& c, const hid::AxisState& now,
                    uint64_t previous_buttons, double dt_s, SteeringState& s,
                    const SteeringState& initial, const SteeringLimits& limits);
// 6-DoF controller: translation and rotation rates, -1..1 per axis.
bool apply_six_dof(const ControlsDescription& c, const hid::SixDofMotion& m, double dt_s,
                   SteeringState& s, const SteeringLimits& limits);

// Whether beam b differs from what the dose engine was last sent (geometry, jaws, weight).
bool beam_differs(const Beam& a, const Beam& b);

// Decides when beam edits go to the dose engine: at most rate_hz, and no more than
// max_in_flight sent and not yet reported in a revision.
class EditPacer {
 public:
  EditPacer(double rate_hz, int max_in_flight)
      : period_ns_(int64_t(1e9 / rate_hz)), max_in_flight_(uint32_t(max_in_flight)) {}
  bool may_send(int64_t now_ns, uint32_t newest_sent, uint32_t newest_done) const {
    return now_ns - last_ns_ >= period_ns_ && newest_sent - newest_done < max_in_flight_;
  }
  void sent(int64_t now_ns) { last_ns_ = now_ns; }

 private:
  int64_t period_ns_;
  uint32_t max_in_flight_;
  int64_t last_ns_ = INT64_MIN / 2;
};

}  // namespace vista
