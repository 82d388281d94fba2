// The photon beam model's parameters by name and domain, and as the fit's vector.
#include "core/photon_beam_parameters.h"

namespace vista {

using P = PhotonBeamParameters;
const std::array<P::Field, 21> P::kFields = {{
    {"energy_mv", &P::energy_mv, Domain::fixed},
    {"mu_per_mm", &P::mu_per_mm, Domain::positive},
    {"buildup_fraction", &P::buildup_fraction, Domain::fraction},
    {"buildup_mm", &P::buildup_mm, Domain::positive},
    {"contamination", &P::contamination, Domain::positive},
    {"contamination_mm", &P::contamination_mm, Domain::positive},
    {"scatter_amplitude", &P::scatter_amplitude, Domain::positive},
    {"scatter_buildup_mm", &P::scatter_buildup_mm, Domain::positive},
    {"scatter_mu_per_mm", &P::scatter_mu_per_mm, Domain::positive},
    {"scatter_buildup_far_mm", &P::scatter_buildup_far_mm, Domain::positive},
    {"scatter_sigma_near_mm", &P::scatter_sigma_near_mm, Domain::positive},
    {"scatter_sigma_far_mm", &P::scatter_sigma_far_mm, Domain::positive},
    {"scatter_weight_near", &P::scatter_weight_near, Domain::fraction},
    {"scatter_growth", &P::scatter_growth, Domain::positive},
    {"source_sigma_x_mm", &P::source_sigma_x_mm, Domain::positive},
    {"source_sigma_y_mm", &P::source_sigma_y_mm, Domain::positive},
    {"electron_sigma_mm", &P::electron_sigma_mm, Domain::positive},
    {"electron_growth", &P::electron_growth, Domain::positive},
    {"transmission", &P::transmission, Domain::positive},
    {"horn_per_mm2", &P::horn_per_mm2, Domain::any},
    {"gy_per_mu", &P::gy_per_mu, Domain::fixed},
}};

std::array<double, P::kFree> P::free() const {
  std::array<double, kFree> v{};
  size_t k = 0;
  for (const Field& f : kFields)
    if (f.domain != Domain::fixed) v[k++] = this->*(f.member);
  return v;
}

void P::set_free(const std::array<double, kFree>& v) {
  size_t k = 0;
  for (const Field& f : kFields)
    if (f.domain != Domain::fixed) this->*(f.member) = v[k++];
}

std::array<P::Domain, P::kFree> P::free_domains() {
  std::array<Domain, kFree> d{};
  size_t k = 0;
  for (const Field& f : kFields)
    if (f.domain != Domain::fixed) d[k++] = f.domain;
  return d;
}

}  // namespace vista
