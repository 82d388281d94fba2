// The transforms that place an ultrasound pixel in the reference frame: the calibration chain
// ImageToReference = inverse(ReferenceToTracker) * ProbeToTracker * ImageToProbe, the
// image-orientation flips, and rigid poses recovered from tracker matrices.
#pragma once

#include <glm/mat4x4.hpp>
#include <string_view>

#include "core/pose.h"

namespace vista::recon {

// ImageToProbe is a calibration: it carries the mm-per-pixel scale and may include shear, so
// it is used exactly as given and only ever inverted as a general matrix.
glm::dmat4 image_to_reference(const glm::dmat4& reference_to_tracker,
                              const glm::dmat4& probe_to_tracker, const glm::dmat4& image_to_probe);

// Pixel coordinates as stored -> pixel coordinates in the MF orientation (marked side left,
// far from the transducer down) that PLUS calibrations refer to. `orientation` is a PLUS
// UltrasoundImageOrientation ("MF", "MFA", "UF", "MN", "UN", ...); empty means MF. Throws
// InputError for anything else.
glm::dmat4 mf_from_stored(std::string_view orientation, int width, int height);

// A tracker's matrix as a rigid pose: its translation and the rotation nearest its 3x3 block
// (polar decomposition by SVD), so tracker rotations that are off orthonormal by round-off
// (1e-4 is common in exported files) interpolate cleanly. `deviation`, when given, receives
// the largest element of |R^T R - I| of the block as stored. False when the block is not a
// rotation up to such errors (a reflection, a scale, a degenerate matrix, non-finite values).
bool rigid_pose_from_matrix(const glm::dmat4& m, Pose* out, double* deviation = nullptr);

}  // namespace vista::recon
