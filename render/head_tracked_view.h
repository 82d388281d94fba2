// Head-tracked perspective: per-eye off-axis frusta for a fixed screen from the tracked eye and
// the screen's corners (generalised perspective projection), per-eye asymmetric frusta for an
// HMD from its field-of-view angles and interpupillary distance, and the HMD lens
// pre-distortion warp (a radial polynomial) applied to each eye's rendered image.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <glm/gtc/quaternion.hpp>

#include "core/image.h"
#include "render/camera.h"

namespace vista {

// A physical screen in the tracker's (world) frame, mm: three of its corners.
struct ScreenCorners {
  glm::dvec3 lower_left, lower_right, upper_left;
};

// The camera whose image is exactly what the screen shows from `eye`: its window is the
// screen itself (Kooima's generalised perspective projection, in this renderer's off-axis
// camera form). False, camera untouched, when the eye is on or behind the screen plane or
// the corners do not make a rectangle (within 1e-6 of a right angle).
bool screen_camera(const glm::dvec3& eye, const ScreenCorners& screen, int width, int height,
                   Camera* out);

// Both eyes for a fixed screen: each eye ipd_mm apart along the head's right axis.
bool screen_stereo_cameras(const glm::dvec3& head, const glm::dquat& head_orientation,
                           double ipd_mm, const ScreenCorners& screen, int width, int height,
                           std::array<Camera, 2>* out);

// An HMD eye's field of view as half-angles from its optical axis, radians (OpenXR's XrFovf
// with left and down as positive angles here).
struct EyeFov {
  double left = 0.8, right = 0.8, up = 0.8, down = 0.8;
};
struct HmdOptics {
  double ipd_mm = 64;
  std::array<EyeFov, 2> fov{};  // left eye, right eye
};

// Head frame: +x right, +y up, -z forward (OpenXR's view space); T_world_head from the tracker.
std::array<Camera, 2> hmd_eye_cameras(const glm::dvec3& head_position,
                                      const glm::dquat& head_orientation, const HmdOptics& optics,
                                      int width, int height);

// Lens pre-distortion. Coordinates are normalised per eye so that the viewport's half-width
// is 1 (y scaled by the same factor), measured from the lens centre. The displayed pixel at
// radius r shows the rendered image at radius r * (k0 + k1 r^2 + k2 r^4 + k3 r^6) / scale;
// barrel-distorting the image this way cancels the lens's pincushion. DK1 values:
// k = {1, 0.22, 0.24, 0}, scale about 1.7 so the edge samples stay inside the rendering.
struct LensDistortion {
  std::array<double, 4> k{1, 0.22, 0.24, 0};
  glm::dvec2 centre{0, 0};  // lens centre in the same normalised coordinates
  double scale = 1.0;
};
// Where displayed point p (normalised) samples the rendered image (normalised).
glm::dvec2 distortion_source(const LensDistortion& d, const glm::dvec2& p);
// The inverse: the displayed point that samples rendered point q (Newton on the radius);
// used to place overlays and in tests.
glm::dvec2 distortion_display_point(const LensDistortion& d, const glm::dvec2& q);
// Warps one eye's rendering into its display image (same size), bilinear; points that sample
// outside the rendering are black. `out` is resized only when its size differs.
void predistort(const RgbImage& rendered, const LensDistortion& d, RgbImage* out);

}  // namespace vista
