// Head-tracked frusta and the lens warp.
#include "render/head_tracked_view.h"

#include <algorithm>
#include <cmath>

namespace vista {

bool screen_camera(const glm::dvec3& eye, const ScreenCorners& s, int width, int height,
                   Camera* out) {
  const glm::dvec3 across = s.lower_right - s.lower_left, upward = s.upper_left - s.lower_left;
  const double w = glm::length(across), h = glm::length(upward);
  if (!(w > 0 && h > 0) || !std::isfinite(w + h)) return false;
  const glm::dvec3 vr = across / w, vu = upward / h;
  if (std::abs(glm::dot(vr, vu)) > 1e-6) return false;  // not a rectangle
  const glm::dvec3 vn = glm::cross(vr, vu);             // towards the viewer
  const glm::dvec3 va = s.lower_left - eye, vb = s.lower_right - eye, vc = s.upper_left - eye;
  const double d = -glm::dot(va, vn);  // eye to screen plane
  if (!(d > 1e-6) || !std::isfinite(d)) return false;
  Camera c;
  c.projection = Camera::Projection::perspective;
  c.eye = eye;
  c.forward = -vn;
  c.right = vr;
  c.up = vu;
  c.focal = d;  // the window is the screen rectangle itself, on its plane
  c.left = glm::dot(vr, va);
  c.right_edge = glm::dot(vr, vb);
  c.bottom = glm::dot(vu, va);
  c.top = glm::dot(vu, vc);
  c.width = width;
  c.height = height;
  *out = c;
  return true;
}

bool screen_stereo_cameras(const glm::dvec3& head, const glm::dquat& q, double ipd_mm,
                           const ScreenCorners& screen, int width, int height,
                           std::array<Camera, 2>* out) {
  const glm::dvec3 half = q * glm::dvec3(0.5 * ipd_mm, 0, 0);
  std::array<Camera, 2> eyes;
  if (!screen_camera(head - half, screen, width, height, &eyes[0])) return false;
  if (!screen_camera(head + half, screen, width, height, &eyes[1])) return false;
  *out = eyes;
  return true;
}

std::array<Camera, 2> hmd_eye_cameras(const glm::dvec3& p, const glm::dquat& q, const HmdOptics& o,
                                      int width, int height) {
  std::array<Camera, 2> eyes;
  for (int e = 0; e < 2; ++e) {
    Camera& c = eyes[size_t(e)];
    const double side = e == 0 ? -0.5 : 0.5;
    c.projection = Camera::Projection::perspective;
    c.eye = p + q * glm::dvec3(side * o.ipd_mm, 0, 0);
    c.forward = q * glm::dvec3(0, 0, -1);
    c.right = q * glm::dvec3(1, 0, 0);
    c.up = q * glm::dvec3(0, 1, 0);
    c.focal = 1;
    const EyeFov& f = o.fov[size_t(e)];
    c.left = -std::tan(f.left);
    c.right_edge = std::tan(f.right);
    c.bottom = -std::tan(f.down);
    c.top = std::tan(f.up);
    c.width = width;
    c.height = height;
  }
  return eyes;
}

glm::dvec2 distortion_source(const LensDistortion& d, const glm::dvec2& p) {
  const glm::dvec2 v = p - d.centre;
  const double r2 = glm::dot(v, v);
  const double f = d.k[0] + r2 * (d.k[1] + r2 * (d.k[2] + r2 * d.k[3]));
  return d.centre + v * (f / d.scale);
}

glm::dvec2 distortion_display_point(const LensDistortion& d, const glm::dvec2& q) {
  const glm::dvec2 v = q - d.centre;
  const double target = glm::length(v);
  if (target == 0) return d.centre;
  // Solve g(r) = r * f(r^2) / scale = target for r; g is monotonic for the usual coefficients.
  double r = target * d.scale / std::max(d.k[0], 1e-12);
  for (int it = 0; it < 30; ++it) {
    const double r2 = r * r;
    const double f = d.k[0] + r2 * (d.k[1] + r2 * (d.k[2] + r2 * d.k[3]));
    const double df = 2 * r * (d.k[1] + r2 * (2 * d.k[2] + 3 * r2 * d.k[3]));
    const double g = r * f / d.scale - target, dg = (f + r * df) / d.scale;
    if (!(std::abs(dg) > 1e-15)) break;
    const double step = g / dg;
    r -= step;
    if (std::abs(step) < 1e-15 * std::max(1.0, r)) break;
  }
  return d.centre + v * (r / target);
}

void predistort(const RgbImage& in, const LensDistortion& d, RgbImage* out) {
  if (out->width != in.width || out->height != in.height) *out = RgbImage(in.width, in.height);
  const double half_w = 0.5 * in.width;
  for (int y = 0; y < in.height; ++y) {
    for (int x = 0; x < in.width; ++x) {
      // Pixel centre to normalised coordinates: half-width = 1, y up.
      const glm::dvec2 p((x + 0.5 - half_w) / half_w, (0.5 * in.height - (y + 0.5)) / half_w);
      const glm::dvec2 s = distortion_source(d, p);
      const double sx = s.x * half_w + half_w - 0.5, sy = 0.5 * in.height - s.y * half_w - 0.5;
      uint8_t* o = out->at(x, y);
      if (!(sx >= 0 && sy >= 0 && sx <= in.width - 1 && sy <= in.height - 1)) {
        o[0] = o[1] = o[2] = 0;
        continue;
      }
      const int x0 = std::min(int(sx), in.width - 2 < 0 ? 0 : in.width - 2);
      const int y0 = std::min(int(sy), in.height - 2 < 0 ? 0 : in.height - 2);
      const int x1 = std::min(x0 + 1, in.width - 1), y1 = std::min(y0 + 1, in.height - 1);
      const double fx = sx - x0, fy = sy - y0;
      for (int c = 0; c < 3; ++c) {
        const double v = (1 - fy) * ((1 - fx) * in.at(x0, y0)[c] + fx * in.at(x1, y0)[c]) +
                         fy * ((1 - fx) * in.at(x0, y1)[c] + fx * in.at(x1, y1)[c]);
        o[c] = uint8_t(std::clamp(std::lround(v), 0L, 255L));
      }
    }
  }
}

}  // namespace vista
