// Rigid poses (position in mm, orientation as a unit quaternion) and their interpolation.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <glm/gtc/quaternion.hpp>
#include <glm/mat4x4.hpp>
#include <glm/vec3.hpp>

namespace vista {

// T_parent_child: maps child coordinates into the parent frame (x_parent = q * x_child + p).
struct Pose {
  glm::dvec3 position{0.0};
  glm::dquat orientation{1.0, 0.0, 0.0, 0.0};  // GLM order (w, x, y, z) in its constructor
};

// A pose at a time, as trackers deliver them.
struct TimedPose {
  int64_t t_ns = 0;
  Pose pose;
  bool valid = true;  // false: the tracker reported the sensor as not seen (kept, never bridged)
};

// The rigid part of a homogeneous transform: its translation, and the rotation nearest its 3x3
// block when that is a rotation up to small errors (glm::quat_cast, renormalised).
inline Pose pose_from_matrix(const glm::dmat4& m) {
  return {glm::dvec3(m[3]), glm::normalize(glm::quat_cast(glm::dmat3(m)))};
}

// The homogeneous transform of a pose (T_A_B for the pose of B in A).
inline glm::dmat4 matrix_from_pose(const Pose& p) {
  glm::dmat4 m(glm::mat3_cast(p.orientation));
  m[3] = glm::dvec4(p.position, 1.0);
  return m;
}

// Spherical linear interpolation on the shorter arc; falls back to normalised linear
// interpolation when the quaternions are nearly parallel, where slerp's 1/sin(theta) is
// ill-conditioned. Inputs need only be near unit length; the result is unit length.
inline glm::dquat slerp_shortest(glm::dquat a, glm::dquat b, double t) {
  double c = glm::dot(a, b);
  if (c < 0) {
    b = -b;
    c = -c;
  }
  glm::dquat r;
  if (c > 0.9995) {
    r = a * (1 - t) + b * t;
  } else {
    const double theta = std::acos(c);
    const double s = std::sin(theta);
    r = a * (std::sin((1 - t) * theta) / s) + b * (std::sin(t * theta) / s);
  }
  return glm::normalize(r);
}

inline Pose interpolate(const Pose& a, const Pose& b, double t) {
  return {a.position + (b.position - a.position) * t,
          slerp_shortest(a.orientation, b.orientation, t)};
}

// The angle in radians between two orientations (0..pi). atan2 of the relative rotation's
// vector and scalar parts stays precise for tiny angles, where acos of a dot product does not.
inline double angle_between(const glm::dquat& a, const glm::dquat& b) {
  const glm::dquat d = glm::conjugate(glm::normalize(a)) * glm::normalize(b);
  return 2 * std::atan2(glm::length(glm::dvec3(d.x, d.y, d.z)), std::abs(d.w));
}

}  // namespace vista
