// Commissioning: fits the photon beam model to measured water data, and measures how well any
// parameter set reproduces those measurements.
#pragma once

#include <string>
#include <vector>

#include "core/measured_beam_data.h"
#include "core/photon_beam_parameters.h"

namespace vista {

// The model's percent depth dose on the axis of a square field at an SSD, normalised to its
// own maximum; and that maximum's depth.
std::vector<double> model_pdd(const PhotonBeamParameters& m, double field_mm, double ssd_mm,
                              const std::vector<double>& depths_mm, double* dmax_mm = nullptr);

// The depth of a measured curve's maximum: the vertex of a parabola through the points within
// 1 % of it (smoothed measurements have flat tops).
double measured_dmax_mm(const DepthDoseCurve& c);

// 80 % - 20 % penumbra widths (left, right) of a profile given as positions and percent of
// the axis value; linear interpolation between samples.
std::pair<double, double> penumbra_80_20_mm(const std::vector<double>& position_mm,
                                            const std::vector<double>& percent);

struct CurveAgreement {
  std::string what;                 // "PDD 10x10 SSD 90" or "profile 5x5 d=100 mm jaws"
  double max_error_pct = 0.0;       // PDD beyond the build-up region, in percentage points
  double dmax_error_mm = 0.0;       // PDD: model dmax minus measured
  double penumbra_error_mm = 0.0;   // profiles: largest |model - measured| 80-20 width
  double in_field_error_pct = 0.0;  // profiles: largest error where the measurement is >= 80 %
};

struct BeamAgreement {
  std::vector<CurveAgreement> curves;
  double output_factor_5x5 = 0.0;  // model, at 10 cm depth, SSD 90, relative to 10x10
};

BeamAgreement compare_with_measurements(const PhotonBeamParameters& m,
                                        const MeasuredBeamData& data);

struct CommissioningResult {
  PhotonBeamParameters model;
  int iterations = 0;
  double rms_residual = 0.0;
};

// Levenberg-Marquardt (Eigen) over the model's free parameters, fitting both fields' PDDs,
// every profile and the 5x5 output factor; then the calibration: gy_per_mu from the clinic's
// dose per MU at 10 cm depth, SSD 90, 10x10. Deterministic: the same data give the same
// parameters.
CommissioningResult commission(const MeasuredBeamData& data,
                               const PhotonBeamParameters& start = {});

}  // namespace vista
