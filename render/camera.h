// Pinhole and orthographic cameras with off-axis screen windows, and stereo pairs built on them.
#pragma once

#include <array>
#include <cmath>
#include <glm/glm.hpp>

namespace vista {

struct Ray {
  glm::dvec3 origin;
  glm::dvec3 direction;  // unit
  // The image point (pixels) a camera made this ray for, NaN for a ray made otherwise: what
  // looks rays up by screen tile need not project them back.
  glm::dvec2 pixel{NAN, NAN};
};

// The image is a window on a plane `focal` mm ahead of the eye, spanning [left, right] x
// [bottom, top] (mm, relative to the forward axis). A symmetric window is an ordinary
// camera; a shifted one is an off-axis frustum (stereo eyes, head-tracked displays).
// Pixel (x, y) counts from the top-left corner; its centre is at (x + 0.5, y + 0.5).
struct Camera {
  enum class Projection { perspective, orthographic };
  Projection projection = Projection::perspective;
  glm::dvec3 eye{0.0};
  glm::dvec3 forward{0.0, 0.0, 1.0}, right{1.0, 0.0, 0.0}, up{0.0, -1.0, 0.0};
  double focal = 1.0;
  double left = -1.0, right_edge = 1.0, bottom = -1.0, top = 1.0;
  int width = 640, height = 512;

  Ray ray(double px, double py) const;
  // Pixel coordinates of a point and its distance along that pixel's ray; false behind the
  // eye (perspective).
  bool project(const glm::dvec3& p, glm::dvec2* pixel) const;
  // Size of one pixel (mm) at distance t along a ray.
  double pixel_footprint(double t) const;
};

Camera perspective_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                          double vertical_fov_deg, int width, int height);
// height_mm: the patient-space height of the image.
Camera orthographic_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                           double height_mm, int width, int height);

// A calibrated video camera (pinhole intrinsics in pixels, OpenCV's convention: x right, y down,
// z forward, pixel centres at integers) at T_patient_camera, for an image of width x height
// pixels (the intrinsics already scaled to it). What it projects lands on the pixel the real
// camera imaged, so renderings register with the video.
Camera intrinsic_camera(const glm::dmat4& T_patient_camera, double fx, double fy, double cx,
                        double cy, int width, int height);

// The point on the camera's forward axis nearest p: what a view of p rocks and turns about.
inline glm::dvec3 point_on_view_axis(const Camera& c, const glm::dvec3& p) {
  return c.eye + c.forward * glm::dot(p - c.eye, c.forward);
}

// The camera turned by `radians` about the axis through `pivot` along `axis` (unit), its
// window unchanged: the rocking views of the cine loop, and head motion about a point.
Camera rotated_about(const Camera& camera, const glm::dvec3& pivot, const glm::dvec3& axis,
                     double radians);

// Left and right eyes separated by ipd_mm along the camera's right axis, each with an
// asymmetric frustum so both windows coincide on the plane convergence_mm ahead: objects on
// that plane have zero parallax.
std::array<Camera, 2> stereo_pair(const Camera& centre, double ipd_mm, double convergence_mm);

}  // namespace vista
