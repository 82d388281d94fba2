// Ray generation and projection for perspective, orthographic and off-axis stereo cameras.
#include "render/camera.h"

#include <cmath>

#include "core/error.h"

namespace vista {
namespace {

void set_basis(Camera& c, const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up) {
  const glm::dvec3 f = target - eye;
  if (!(glm::length(f) > 0.0)) throw InputError("camera", "eye and target coincide");
  c.eye = eye;
  c.forward = glm::normalize(f);
  glm::dvec3 r = glm::cross(c.forward, up);
  if (!(glm::length(r) > 1e-9 * glm::length(up)))
    throw InputError("camera", "the up vector is parallel to the viewing direction");
  c.right = glm::normalize(r);
  // Screen up is the projection of `up`; with pixel y growing downwards the image is upright.
  c.up = glm::cross(c.right, c.forward);
}

}  // namespace

Ray Camera::ray(double px, double py) const {
  const double sx = left + (px / width) * (right_edge - left);
  const double sy = top - (py / height) * (top - bottom);
  if (projection == Projection::orthographic)
    return {eye + right * sx + up * sy, forward, {px, py}};
  return {eye, glm::normalize(forward * focal + right * sx + up * sy), {px, py}};
}

bool Camera::project(const glm::dvec3& p, glm::dvec2* pixel) const {
  const glm::dvec3 v = p - eye;
  double sx = glm::dot(v, right), sy = glm::dot(v, up);
  if (projection == Projection::perspective) {
    const double z = glm::dot(v, forward);
    if (!(z > 1e-9)) return false;
    sx *= focal / z;
    sy *= focal / z;
  }
  pixel->x = (sx - left) / (right_edge - left) * width;
  pixel->y = (top - sy) / (top - bottom) * height;
  return true;
}

double Camera::pixel_footprint(double t) const {
  const double per_pixel = (top - bottom) / height;
  return projection == Projection::orthographic ? per_pixel : per_pixel * t / focal;
}

Camera perspective_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                          double vertical_fov_deg, int width, int height) {
  if (!(vertical_fov_deg > 0.0 && vertical_fov_deg < 179.0))
    throw InputError("camera", "field of view must lie in (0, 179) degrees");
  Camera c;
  set_basis(c, eye, target, up);
  c.projection = Camera::Projection::perspective;
  c.width = width;
  c.height = height;
  c.focal = 1.0;
  c.top = std::tan(vertical_fov_deg * M_PI / 360.0);
  c.bottom = -c.top;
  c.right_edge = c.top * width / height;
  c.left = -c.right_edge;
  return c;
}

Camera intrinsic_camera(const glm::dmat4& T_patient_camera, double fx, double fy, double cx,
                        double cy, int width, int height) {
  if (!(fx > 0.0 && fy > 0.0) || !std::isfinite(cx) || !std::isfinite(cy))
    throw InputError("camera", "intrinsics need fx, fy > 0 and finite cx, cy");
  Camera c;
  c.projection = Camera::Projection::perspective;
  c.eye = glm::dvec3(T_patient_camera[3]);
  c.right = glm::normalize(glm::dvec3(T_patient_camera[0]));
  c.up = -glm::normalize(glm::dvec3(T_patient_camera[1]));  // image y grows downwards
  c.forward = glm::normalize(glm::dvec3(T_patient_camera[2]));
  c.width = width;
  c.height = height;
  c.focal = 1.0;
  // Pixel i spans [i, i + 1) here and is centred on i in OpenCV: shift by half a pixel.
  c.left = -(cx + 0.5) / fx;
  c.right_edge = (width - cx - 0.5) / fx;
  c.top = (cy + 0.5) / fy;
  c.bottom = (cy + 0.5 - height) / fy;
  return c;
}

Camera orthographic_camera(const glm::dvec3& eye, const glm::dvec3& target, const glm::dvec3& up,
                           double height_mm, int width, int height) {
  if (!(height_mm > 0.0)) throw InputError("camera", "orthographic height must be > 0");
  Camera c;
  set_basis(c, eye, target, up);
  c.projection = Camera::Projection::orthographic;
  c.width = width;
  c.height = height;
  c.top = height_mm / 2;
  c.bottom = -c.top;
  c.right_edge = c.top * width / height;
  c.left = -c.right_edge;
  return c;
}

Camera rotated_about(const Camera& camera, const glm::dvec3& pivot, const glm::dvec3& axis,
                     double radians) {
  // Rodrigues' rotation; the frame is re-orthonormalised so repeated turns do not drift.
  const double c = std::cos(radians), s = std::sin(radians);
  auto turn = [&](const glm::dvec3& v) {
    return v * c + glm::cross(axis, v) * s + axis * glm::dot(axis, v) * (1.0 - c);
  };
  Camera r = camera;
  r.eye = pivot + turn(camera.eye - pivot);
  r.forward = glm::normalize(turn(camera.forward));
  r.up = glm::normalize(turn(camera.up) - r.forward * glm::dot(turn(camera.up), r.forward));
  r.right = glm::cross(r.forward, r.up);
  if (glm::dot(r.right, turn(camera.right)) < 0.0) r.right = -r.right;  // keep handedness
  return r;
}

std::array<Camera, 2> stereo_pair(const Camera& centre, double ipd_mm, double convergence_mm) {
  if (!(convergence_mm > 0.0)) throw InputError("stereo", "convergence distance must be > 0");
  if (!(ipd_mm >= 0.0)) throw InputError("stereo", "interpupillary distance must be >= 0");
  std::array<Camera, 2> eyes{centre, centre};
  const double scale = convergence_mm / centre.focal;
  for (int e = 0; e < 2; ++e) {
    const double offset = (e == 0 ? -0.5 : 0.5) * ipd_mm;  // left eye sits to the left
    Camera& c = eyes[e];
    c.eye = centre.eye + centre.right * offset;
    if (centre.projection == Camera::Projection::perspective) {
      // Same window, in the plane at the convergence distance, seen from the shifted eye.
      c.focal = convergence_mm;
      c.left = centre.left * scale - offset;
      c.right_edge = centre.right_edge * scale - offset;
      c.top = centre.top * scale;
      c.bottom = centre.bottom * scale;
    }
  }
  return eyes;
}

}  // namespace vista
