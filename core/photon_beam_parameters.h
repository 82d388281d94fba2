// Parameters of the photon beam model for one energy: the vocabulary the dose engine, the
// commissioning fit and the machine file share.
#pragma once

#include <array>
#include <string>

namespace vista {

// Parameters of one photon energy, fitted to measured water data by commissioning
// (sim/dose/commissioning) and kept in a machine file. Dose per MU at a point:
//
//   D = k (SAD / z)^2 [ P(d) A(X, Y; s_p) + sum_k w_k S_k(d) A(X, Y; s_k) ] (1 + h r^2)
//
// z: distance from the source along the beam axis; (X, Y): the point projected to the
// isocentre plane in the collimator frame; r^2 = X^2 + Y^2; d: radiological depth (water-
// equivalent mm along the ray from the surface). A(X, Y; s) is the aperture (jaws and MLC,
// with leaf and jaw transmission t) blurred by a Gaussian of width s at the isocentre plane.
//   P(d) = exp(-mu d) (1 - c exp(-d / b)) + q exp(-d / e)   primary with build-up, and
//          the contaminating electrons from the head that raise the surface dose
//   S_k(d) = a (1 - exp(-d / l_k)) exp(-mu_s d)       phantom scatter of kernel k (near, far)
//   s_p  = sqrt(source^2 + (e0 + e1 d)^2 (SAD/z)^2)   source size and lateral electron range
//          (source widths differ along x, the MLC's travel, and y, the jaws')
//   s_k  = (sk0 + g d) (SAD / z)                       scatter kernel widths, growing with depth
struct PhotonBeamParameters {
  double energy_mv = 6.0;
  double mu_per_mm = 0.0047, buildup_fraction = 0.98, buildup_mm = 4.5;
  double contamination = 0.2, contamination_mm = 3.0;
  double scatter_amplitude = 0.25, scatter_buildup_mm = 40.0, scatter_mu_per_mm = 0.004;
  double scatter_buildup_far_mm = 60.0;
  double scatter_sigma_near_mm = 15.0, scatter_sigma_far_mm = 60.0;  // far: the kernel's L
  double scatter_weight_near = 0.5;  // w of the narrow kernel; the wide one gets 1 - w
  double scatter_growth = 0.1;       // mm of kernel width per mm of depth
  double source_sigma_x_mm = 1.5, source_sigma_y_mm = 1.5;  // at the isocentre plane
  double electron_sigma_mm = 1.0, electron_growth = 0.01;
  double transmission = 0.01;
  double horn_per_mm2 = 0.0;
  double gy_per_mu = 0.01;        // k: set by the calibration
  std::string commissioned_from;  // what data and fit produced these (the machine file says)

  // Every number, by name (the machine file's keys), with the values it may take; the fit
  // adjusts the free ones (all but the energy and the calibration k).
  enum class Domain { fixed, positive, fraction, any };
  struct Field {
    const char* name;
    double PhotonBeamParameters::*member;
    Domain domain;
  };
  static const std::array<Field, 21> kFields;
  static constexpr int kFree = 19;
  std::array<double, kFree> free() const;
  void set_free(const std::array<double, kFree>& v);
  static std::array<Domain, kFree> free_domains();
};

}  // namespace vista
