// IMU sensor fusion: complementary filter on the unit quaternions.
#include "drivers/hid/imu_fusion.h"

#include <cmath>

namespace vista::hid {

glm::dquat rotation_vector_to_quat(const glm::dvec3& v) {
  const double angle = glm::length(v);
  const double half = 0.5 * angle;
  // sin(half)/angle, with its series where the division would lose precision.
  const double k = angle < 1e-4 ? 0.5 - angle * angle / 48.0 : std::sin(half) / angle;
  return {std::cos(half), v.x * k, v.y * k, v.z * k};
}

bool ImuFusion::update(double dt, const std::array<double, 3>& gyro,
                       const std::array<double, 3>& accel) {
  bool finite = std::isfinite(dt);
  for (int k = 0; k < 3; ++k) finite = finite && std::isfinite(gyro[k]) && std::isfinite(accel[k]);
  if (!finite || dt <= 0 || dt > settings_.max_dt_s) {
    ++rejected_;
    return false;
  }
  // Body-frame rate: q <- q * exp(w dt).
  q_ = q_ * rotation_vector_to_quat(glm::dvec3(gyro[0], gyro[1], gyro[2]) * dt);
  const glm::dvec3 a(accel[0], accel[1], accel[2]);
  const double g = glm::length(a);
  constexpr double kGravity = 9.80665;
  if (std::abs(g - kGravity) < settings_.gravity_tolerance * kGravity) {
    const glm::dvec3 up_measured = q_ * (a / g);  // where the device thinks "up" is, in world
    const glm::dvec3 axis = glm::cross(up_measured, glm::dvec3(0, 1, 0));
    const double s = glm::length(axis);
    if (s > 1e-12) {
      const double angle = std::atan2(s, glm::dot(up_measured, glm::dvec3(0, 1, 0)));
      const double step = std::min(1.0, settings_.gravity_gain * dt) * angle;
      q_ = rotation_vector_to_quat(axis / s * step) * q_;  // world-frame tilt correction
      ++corrections_;
    }
  }
  q_ = glm::normalize(q_);  // keeps |q| = 1 to rounding however long the stream runs
  return true;
}

}  // namespace vista::hid
