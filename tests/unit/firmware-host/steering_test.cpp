// Steering: each control moves its target by rate x deflection x time, within the limits;
// buttons act once per press; the orbit keeps its distance and stays off the poles; beam edits
// are paced.
#include "firmware-host/session/steering.h"

#include <gtest/gtest.h>

#include "firmware-host/session/window_controls.h"

namespace vista {
namespace {

SceneDescription scene_with_beams() {
  SceneDescription d;
  d.camera.eye = {0, -500, 0};
  d.camera.target = {0, 0, 0};
  d.camera.up = {0, 0, 1};
  d.cut_plane = CutPlaneDescription{};
  return d;
}

std::vector<Beam> two_beams() {
  Beam a;
  a.name = "A";
  a.gantry_deg = 350;
  a.x1_mm = -20, a.x2_mm = 20, a.y1_mm = -30, a.y2_mm = 30;
  Beam b = a;
  b.name = "B";
  b.gantry_deg = 90;
  return {a, b};
}

TEST(Steering, GantryWrapsAndFieldOpensSymmetricallyWithinLimits) {
  SteeringState s = initial_steering(scene_with_beams(), two_beams());
  const SteeringLimits lim;
  EXPECT_TRUE(steer(SteerTarget::beam_gantry, 20, s, lim));
  EXPECT_DOUBLE_EQ(s.beams[0].gantry_deg, 10);  // 350 + 20 wraps to 10
  EXPECT_DOUBLE_EQ(s.beams[1].gantry_deg, 90);  // only the selected beam moves
  EXPECT_TRUE(steer(SteerTarget::beam_field_x, 10, s, lim));
  EXPECT_DOUBLE_EQ(s.beams[0].x1_mm, -25);
  EXPECT_DOUBLE_EQ(s.beams[0].x2_mm, 25);
  EXPECT_TRUE(steer(SteerTarget::beam_field, -1000, s, lim));
  EXPECT_DOUBLE_EQ(s.beams[0].x2_mm - s.beams[0].x1_mm, lim.min_field_mm);
  EXPECT_DOUBLE_EQ(s.beams[0].y2_mm - s.beams[0].y1_mm, lim.min_field_mm);
  EXPECT_FALSE(steer(SteerTarget::beam_field, -1, s, lim));  // already closed: no change
  EXPECT_TRUE(steer(SteerTarget::beam_weight, -5, s, lim));
  EXPECT_DOUBLE_EQ(s.beams[0].weight, 0.0);  // never negative
  EXPECT_FALSE(steer(SteerTarget::beam_gantry, NAN, s, lim));
}

TEST(Steering, SetValueReachesTheValueForLinearAndScaleTargets) {
  SteeringState s = initial_steering(scene_with_beams(), two_beams());
  const SteeringLimits lim;
  EXPECT_TRUE(set_value(SteerTarget::beam_gantry, 123, s, lim));
  EXPECT_DOUBLE_EQ(steer_value(s, SteerTarget::beam_gantry), 123);
  EXPECT_TRUE(set_value(SteerTarget::dose_isovalue, 0.8, s, lim));
  EXPECT_NEAR(s.iso_scale, 0.8, 1e-12);
  EXPECT_TRUE(set_value(SteerTarget::camera_zoom, 250, s, lim));
  EXPECT_NEAR(s.orbit.distance_mm, 250, 1e-9);
  EXPECT_NEAR(glm::length(s.orbit.eye() - s.orbit.target), 250, 1e-9);
}

TEST(Steering, OrbitTurnsAboutUpAndStopsShortOfThePole) {
  SteeringState s = initial_steering(scene_with_beams(), two_beams());
  const SteeringLimits lim;
  steer(SteerTarget::camera_yaw, 90, s, lim);
  // From -y (anterior of the target) a quarter turn about +z lands on +x.
  EXPECT_NEAR(s.orbit.eye().x, 500, 1e-9);
  EXPECT_NEAR(s.orbit.eye().y, 0, 1e-9);
  steer(SteerTarget::camera_pitch, 500, s, lim);  // far past the pole
  const glm::dvec3 d = glm::normalize(s.orbit.eye() - s.orbit.target);
  EXPECT_NEAR(glm::degrees(std::asin(d.z)), 85.0, 1e-9);
  const Camera c = orbit_camera(s.orbit, 64, 64);
  EXPECT_NEAR(glm::dot(c.forward, -d), 1.0, 1e-12);
  for (double v : {c.up.x, c.up.y, c.up.z}) EXPECT_TRUE(std::isfinite(v));
}

TEST(Steering, OrbitStraightDownTheUpAxisStaysFinite) {
  SceneDescription d = scene_with_beams();
  d.camera.eye = {0, 0, 500};  // looking along -up: no horizontal axis from the cross product
  d.camera.up = {0, 0, 1};
  SteeringState s = initial_steering(d, two_beams());
  steer(SteerTarget::camera_pitch, -30, s, SteeringLimits{});
  const glm::dvec3 e = s.orbit.eye();
  for (double v : {e.x, e.y, e.z}) EXPECT_TRUE(std::isfinite(v));
  EXPECT_NEAR(glm::length(e), 500, 1e-9);
}

TEST(Steering, JoystickRatesIntegrateOverTimeAndButtonsActOncePerPress) {
  const SceneDescription scene = scene_with_beams();
  const SteeringState initial = initial_steering(scene, two_beams());
  SteeringState s = initial;
  const ControlsDescription c = default_controls();
  hid::AxisState js;
  js.t_ns = 77;
  js.value[0] = 0.5f;  // x: gantry at 40 deg/s
  for (int i = 0; i < 100; ++i) apply_joystick(c, js, 0, 0.01, s, initial, SteeringLimits{});
  EXPECT_NEAR(s.beams[0].gantry_deg, std::fmod(350 + 0.5 * 40 * 1.0, 360), 1e-9);
  EXPECT_EQ(s.input_t_ns, 77);
  js.value[0] = 0;
  js.buttons = 1;  // trigger: next beam, on the press only
  apply_joystick(c, js, 0, 0.01, s, initial, SteeringLimits{});
  EXPECT_EQ(s.selected_beam, 1);
  apply_joystick(c, js, js.buttons, 0.01, s, initial, SteeringLimits{});  // held
  EXPECT_EQ(s.selected_beam, 1);
  js.buttons = 0;
  js.hat = 2;  // east: camera yaw at 45 deg/s
  apply_joystick(c, js, 1, 1.0, s, initial, SteeringLimits{});
  EXPECT_NEAR(s.orbit.yaw_deg, 45, 1e-9);
  js.hat = 0;  // north: cut plane up at 30 mm/s
  apply_joystick(c, js, 0, 0.5, s, initial, SteeringLimits{});
  EXPECT_NEAR(s.cut_offset_mm, 15, 1e-9);
}

TEST(Steering, ResetViewRestoresViewButNotBeams) {
  const SteeringState initial = initial_steering(scene_with_beams(), two_beams());
  SteeringState s = initial;
  steer(SteerTarget::camera_yaw, 30, s, SteeringLimits{});
  steer(SteerTarget::beam_gantry, 30, s, SteeringLimits{});
  steer(SteerTarget::cut_plane_offset, 12, s, SteeringLimits{});
  EXPECT_TRUE(apply_action(SteerAction::reset_view, s, initial));
  EXPECT_DOUBLE_EQ(s.orbit.yaw_deg, 0);
  EXPECT_DOUBLE_EQ(s.cut_offset_mm, 0);
  EXPECT_DOUBLE_EQ(s.beams[0].gantry_deg, 20);
  EXPECT_TRUE(apply_action(SteerAction::toggle_cut_plane, s, initial));
  EXPECT_FALSE(s.cut_plane_visible);
  const uint64_t v = s.version;
  EXPECT_TRUE(apply_action(SteerAction::next_mode, s, initial));
  EXPECT_EQ(s.mode, RenderMode::dvr);
  EXPECT_GT(s.version, v);
}

TEST(Steering, SixDofTiltsTheCutPlaneAndKeepsItsRotationUnit) {
  SteeringState s = initial_steering(scene_with_beams(), two_beams());
  ControlsDescription c;
  c.six_dof = ControlsDescription::SixDof::cut_plane;
  hid::SixDofMotion m;
  m.rotation = {1.0f, 0.0f, 0.0f};
  for (int i = 0; i < 100000; ++i) apply_six_dof(c, m, 1e-3, s, SteeringLimits{});
  // 100 s at 45 deg/s about x: 4500 degrees, 12.5 turns; no drift from the unit quaternion.
  EXPECT_NEAR(glm::length(s.cut_tilt), 1.0, 1e-12);
  EXPECT_NEAR(std::abs(glm::angle(s.cut_tilt)), glm::radians(180.0), 1e-6);
}

TEST(Steering, EditPacerHoldsRateAndEditsInFlight) {
  EditPacer p(10.0, 2);  // 100 ms apart, two unconfirmed at most
  EXPECT_TRUE(p.may_send(0, 0, 0));
  p.sent(0);
  EXPECT_FALSE(p.may_send(50'000'000, 1, 0));
  EXPECT_TRUE(p.may_send(100'000'000, 1, 0));
  p.sent(100'000'000);
  EXPECT_FALSE(p.may_send(300'000'000, 2, 0));  // two in flight
  EXPECT_TRUE(p.may_send(300'000'000, 2, 1));
}

TEST(WindowControls, KeysAndMouseBecomeCommands) {
  std::array<ControlCommand, 4> out;
  WindowInput in;
  in.drag_x = 10;
  in.wheel = 1;
  in.key = 'g';
  ASSERT_EQ(window_commands(in, out), 3);
  EXPECT_EQ(out[0].target, SteerTarget::camera_yaw);
  EXPECT_EQ(out[1].target, SteerTarget::camera_zoom);
  EXPECT_LT(out[1].value, 0);  // wheel away from the user zooms in
  EXPECT_EQ(out[2].target, SteerTarget::beam_gantry);
  for (const KeyBinding& a : key_bindings())
    for (const KeyBinding& b : key_bindings())
      if (&a != &b) {
        EXPECT_NE(a.key, b.key);
      }
  for (const KeyBinding& k : key_bindings()) EXPECT_NE(k.key, 'q');  // q quits
}

}  // namespace
}  // namespace vista
