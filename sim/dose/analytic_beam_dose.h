// A simple analytic photon dose from a few beams: a stand-in for the steerable dose engine.
#pragma once

#include <vector>

#include "core/beam_geometry.h"
#include "render/volume.h"

namespace vista {

// Per beam: depth dose (build-up times exponential attenuation) along each divergent ray,
// measured from where that ray enters tissue, times an off-axis factor with Gaussian-blurred
// jaw edges, times the inverse square of the distance from the source. Tissue is where the
// anatomy exceeds body_threshold. The sum is scaled so the first beam's isocentre receives
// prescription_gy. Not commissioned against measurements; the dose engine of a later issue is.
struct AnalyticDoseModel {
  double build_up_per_mm = 0.26;  // gives a dose maximum near 16 mm depth
  double attenuation_per_mm = 0.0045;
  double penumbra_sigma_mm = 3.5;  // at the isocentre plane
};

// Dose on a grid of spacing_mm covering the anatomy's bounding box (f32, Gy).
ScalarVolume analytic_beam_dose(const std::vector<Beam>& beams, const RenderVolume& anatomy,
                                double body_threshold, double spacing_mm, double prescription_gy,
                                const AnalyticDoseModel& model = {});

}  // namespace vista
