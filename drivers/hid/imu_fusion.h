// Orientation from an IMU: gyroscope integration on the unit quaternions with the exact
// exponential map, renormalised every step, and a gentle pull of the tilt towards the
// measured gravity direction so that gyro bias does not make the horizon drift.
#pragma once

#include <array>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>

namespace vista::hid {

struct ImuFusionSettings {
  // Tilt correction rate (1/s): the fraction of the tilt error removed per second.
  double gravity_gain = 0.5;
  // Accelerometer readings further than this fraction of g from 1 g are motion, not gravity,
  // and are not used for correction.
  double gravity_tolerance = 0.1;
  double max_dt_s = 0.1;  // longer steps (a stalled stream) are refused
};

class ImuFusion {
 public:
  explicit ImuFusion(ImuFusionSettings s = {}) : settings_(s) {}

  // One sample: gyro in rad/s and accel in m/s^2, both in the device frame, dt in seconds.
  // Refuses (returns false, changes nothing, counts) non-finite values and dt outside
  // (0, max_dt_s].
  bool update(double dt_s, const std::array<double, 3>& gyro, const std::array<double, 3>& accel);

  // T_world_device, world Y up (the direction the accelerometer reads when at rest).
  const glm::dquat& orientation() const { return q_; }
  void set_orientation(const glm::dquat& q) { q_ = glm::normalize(q); }
  uint64_t rejected() const { return rejected_; }
  uint64_t corrections() const { return corrections_; }

 private:
  ImuFusionSettings settings_;
  glm::dquat q_{1, 0, 0, 0};
  uint64_t rejected_ = 0, corrections_ = 0;
};

// exp of a rotation vector (axis * angle, radians) as a unit quaternion, accurate for tiny
// angles (Taylor series of sin(x)/x below 1e-4 rad).
glm::dquat rotation_vector_to_quat(const glm::dvec3& v);

}  // namespace vista::hid
