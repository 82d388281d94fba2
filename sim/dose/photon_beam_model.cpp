// Photon beam model evaluation: Gaussian-blurred apertures in closed form (erf), depth terms,
// inverse square; and its machine file.
#include "sim/dose/photon_beam_model.h"

#include <algorithm>
#include <cmath>

namespace vista {
namespace {}  // namespace

double blurred_interval(double lo, double hi, double x, double s) {
  if (!(hi > lo)) return 0.0;
  // Beyond six widths the Gaussian's tail is below 1e-9: no erf needed (most leaf pairs).
  if (lo - x > 6.0 * s || x - hi > 6.0 * s) return 0.0;
  const double k = 1.0 / (std::sqrt(2.0) * s);
  return 0.5 * (std::erf((hi - x) * k) - std::erf((lo - x) * k));
}

namespace {

// The open part of the aperture, blurred by s, at (X, Y): jaws, and the MLC's leaf pairs
// within them (each an open rectangle between its leaf tips).
double open_fraction(const std::array<ApertureRect, kMaxLeafPairs>& rects, int n, double X,
                     double Y, double sx, double sy) {
  double sum = 0.0;
  for (int r = 0; r < n; ++r) {
    const ApertureRect& a = rects[size_t(r)];
    // The y factor first: for an MLC it is zero for most leaf pairs, and then x is not needed.
    const double y = blurred_interval(a.y1, a.y2, Y, sy);
    if (y != 0.0) sum += y * blurred_interval(a.x1, a.x2, X, sx);
  }
  return sum;
}

}  // namespace

const std::array<LongTailTerm, 5> kLongTailKernel = {
    {{0.08, 0.11765}, {0.22, 0.14199}, {0.55, 0.34788}, {1.30, 0.35668}, {3.00, 0.03580}}};

DepthTerms depth_terms(const PhotonBeamParameters& m, double d, double mag) {
  DepthTerms t;
  t.primary =
      std::exp(-m.mu_per_mm * d) * (1.0 - m.buildup_fraction * std::exp(-d / m.buildup_mm)) +
      m.contamination * std::exp(-d / std::max(m.contamination_mm, 1e-3));
  const double w = std::clamp(m.scatter_weight_near, 0.0, 1.0);
  if (m.scatter_amplitude > 0.0) {
    const double decay = m.scatter_amplitude * std::exp(-m.scatter_mu_per_mm * d);
    t.near = w * decay * (1.0 - std::exp(-d / m.scatter_buildup_mm));
    t.far = (1.0 - w) * decay * (1.0 - std::exp(-d / m.scatter_buildup_far_mm));
  } else {
    t.near = t.far = 0.0;  // scatter switched off costs nothing
  }
  t.electron = (m.electron_sigma_mm + m.electron_growth * d) * mag;
  t.near_width = (m.scatter_sigma_near_mm + m.scatter_growth * d) * mag;
  t.far_length = (m.scatter_sigma_far_mm + m.scatter_growth * d) * mag;
  return t;
}

int aperture_rects(const Beam& b, std::array<ApertureRect, kMaxLeafPairs>& out) {
  if (b.mlc.pairs == 0) {
    out[0] = {b.x1_mm, b.x2_mm, b.y1_mm, b.y2_mm};
    return 1;
  }
  int n = 0;
  const LeafBank& m = b.mlc;
  for (int p = 0; p < m.pairs; ++p) {
    const double a = m.bank_a_mm[size_t(p)], c = m.bank_b_mm[size_t(p)];
    const double lo = m.boundaries_mm[size_t(p)], hi = m.boundaries_mm[size_t(p + 1)];
    ApertureRect r = m.moves_along_x ? ApertureRect{std::max(a, b.x1_mm), std::min(c, b.x2_mm),
                                                    std::max(lo, b.y1_mm), std::min(hi, b.y2_mm)}
                                     : ApertureRect{std::max(lo, b.x1_mm), std::min(hi, b.x2_mm),
                                                    std::max(a, b.y1_mm), std::min(c, b.y2_mm)};
    if (r.x2 > r.x1 && r.y2 > r.y1) out[size_t(n++)] = r;
  }
  return n;
}

double dose_per_mu(const PhotonBeamParameters& m, const Beam& beam, double z, double X, double Y,
                   double d) {
  if (!(z > 0.0) || !std::isfinite(X) || !std::isfinite(Y) || !(d >= 0.0) || !std::isfinite(d))
    return 0.0;
  const double mag = beam.sad_mm / z;  // plane at depth -> isocentre plane
  const double t = std::clamp(m.transmission, 0.0, 1.0);
  std::array<ApertureRect, kMaxLeafPairs> rects;
  const int n = aperture_rects(beam, rects);
  auto aperture = [&](double sx, double sy) {
    return t + (1.0 - t) * open_fraction(rects, n, X, Y, std::max(sx, 1e-3), std::max(sy, 1e-3));
  };
  const DepthTerms k = depth_terms(m, d, mag);
  const double sx = std::sqrt(m.source_sigma_x_mm * m.source_sigma_x_mm + k.electron * k.electron);
  const double sy = std::sqrt(m.source_sigma_y_mm * m.source_sigma_y_mm + k.electron * k.electron);
  double lateral = k.primary * aperture(sx, sy);
  if (m.scatter_amplitude > 0.0) {
    double far_aperture = 0.0;
    for (const LongTailTerm& g : kLongTailKernel)
      far_aperture += g.weight * aperture(g.width * k.far_length, g.width * k.far_length);
    lateral += k.near * aperture(k.near_width, k.near_width) + k.far * far_aperture;
  }
  const double horn = 1.0 + m.horn_per_mm2 * (X * X + Y * Y);
  return m.gy_per_mu * mag * mag * lateral * horn;
}

double water_dose_per_mu(const PhotonBeamParameters& m, const Beam& beam, double ssd_mm,
                         double depth_mm, double x_mm, double y_mm) {
  const double z = ssd_mm + depth_mm;
  // Depth along the divergent ray through the off-axis point, from the flat surface.
  const double slant = std::sqrt(z * z + x_mm * x_mm + y_mm * y_mm) / z;
  return dose_per_mu(m, beam, z, x_mm * beam.sad_mm / z, y_mm * beam.sad_mm / z, depth_mm * slant);
}

Beam square_field(double side_mm, double sad_mm) {
  Beam b;
  b.sad_mm = sad_mm;
  b.x1_mm = b.y1_mm = -0.5 * side_mm;
  b.x2_mm = b.y2_mm = 0.5 * side_mm;
  return b;
}

}  // namespace vista
