// The commissioned photon beam model: dose per MU at a point from aperture, depth and distance.
#pragma once

#include "core/beam_geometry.h"
#include "core/photon_beam_parameters.h"

#include <array>

namespace vista {

// The far scatter kernel's shape: first-scatter kernels fall off as exp(-r/L)/r, with a much
// longer tail than a Gaussian, which is what makes output grow beyond the fitted fields. It is
// approximated by Gaussians of widths c_j L in fixed proportions w_j (least squares on the
// kernel's cumulative fraction 1 - exp(-R/L), within 2.3 % for every R), so a rectangular
// aperture still blurs in closed form. scatter_sigma_far_mm is L.
struct LongTailTerm {
  double width, weight;
};
extern const std::array<LongTailTerm, 5> kLongTailKernel;

// Dose per MU (Gy) at a point whose position relative to the beam is known: z (mm from the
// source along the axis), X and Y (mm at the isocentre plane, collimator frame), d
// (radiological depth, mm). Aperture from the beam's jaws and MLC. No allocation; safe for
// any inputs (z <= 0 or non-finite gives 0).
double dose_per_mu(const PhotonBeamParameters& m, const Beam& beam, double z, double X, double Y,
                   double d);

// The model in its two halves, for engines that tabulate the lateral part. At radiological
// depth d and magnification mag = SAD / z: the depth factors and the widths (at the
// isocentre plane) of the three lateral kernels.
struct DepthTerms {
  double primary, near, far;  // P(d), w S_near(d), (1 - w) S_far(d)
  double electron;            // e: lateral electron spread; primary widths sqrt(src^2 + e^2)
  double near_width, far_length;
};
DepthTerms depth_terms(const PhotonBeamParameters& m, double d, double mag);
// One open rectangle of the aperture, the jaws clipping each MLC leaf pair.
struct ApertureRect {
  double x1, x2, y1, y2;
};
// The indicator of [lo, hi] blurred by a Gaussian of width s, at x.
double blurred_interval(double lo, double hi, double x, double s);

// The open rectangles of a beam's aperture (one for jaws alone); returns how many.
int aperture_rects(const Beam& b, std::array<ApertureRect, kMaxLeafPairs>& out);

// The same for a water phantom: the beam's source at SSD from a flat water surface, the point
// at depth d below it on the axis and `x`, `y` mm off axis in the plane at that depth.
double water_dose_per_mu(const PhotonBeamParameters& m, const Beam& beam, double ssd_mm,
                         double depth_mm, double x_mm, double y_mm);

// A jaw-defined square field of side `side_mm` at the isocentre (no MLC).
Beam square_field(double side_mm, double sad_mm = 1000.0);

}  // namespace vista
