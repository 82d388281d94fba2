// Analytic beam dose: beam's-eye-view entry-depth maps, then a closed-form dose per voxel.
#include "sim/dose/analytic_beam_dose.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"

namespace vista {
namespace {

// Distance from the source at which each divergent ray first enters tissue, tabulated on
// a grid over the isocentre plane, so depth per voxel is a lookup rather than a ray march.
struct EntryMap {
  static constexpr int kSize = 128;
  double half_extent = 0.0;  // mm at the isocentre plane
  std::vector<float> dist;

  double lookup(double x, double y) const {
    const double s = (kSize - 1) / (2.0 * half_extent);
    const double fx = std::clamp((x + half_extent) * s, 0.0, kSize - 1.0001);
    const double fy = std::clamp((y + half_extent) * s, 0.0, kSize - 1.0001);
    const int ix = int(fx), iy = int(fy);
    const double ux = fx - ix, uy = fy - iy;
    auto at = [&](int a, int b) { return double(dist[size_t(b) * kSize + a]); };
    return (at(ix, iy) * (1 - ux) + at(ix + 1, iy) * ux) * (1 - uy) +
           (at(ix, iy + 1) * (1 - ux) + at(ix + 1, iy + 1) * ux) * uy;
  }
};

EntryMap entry_map(const Beam& beam, const BeamFrame& f, const RenderVolume& anatomy,
                   double threshold) {
  EntryMap m;
  const auto [lo, hi] = anatomy.geometry().patient_bounds();
  const double diag = glm::length(hi - lo);
  m.half_extent = 0.5 * diag * 1.2;
  m.dist.assign(EntryMap::kSize * EntryMap::kSize, INFINITY);
  const double step = 0.5 * std::min({anatomy.geometry().spacing.x, anatomy.geometry().spacing.y,
                                      anatomy.geometry().spacing.z});
  const glm::dvec3 centre = 0.5 * (lo + hi);
  const double d_centre = glm::dot(centre - f.source, f.axis);
  for (int b = 0; b < EntryMap::kSize; ++b) {
    for (int a = 0; a < EntryMap::kSize; ++a) {
      const double x = -m.half_extent + 2.0 * m.half_extent * a / (EntryMap::kSize - 1);
      const double y = -m.half_extent + 2.0 * m.half_extent * b / (EntryMap::kSize - 1);
      const glm::dvec3 dir = glm::normalize(f.axis * beam.sad_mm + f.field_x * x + f.field_y * y);
      // March only across the anatomy's bounding sphere.
      const double t0 = std::max(0.0, d_centre - diag), t1 = d_centre + diag;
      for (double t = t0; t < t1; t += step) {
        float v;
        if (anatomy.sample(f.source + dir * t, &v) && v > threshold) {
          m.dist[size_t(b) * EntryMap::kSize + a] = float(t);
          break;
        }
      }
    }
  }
  return m;
}

double beam_dose_at(const Beam& beam, const BeamFrame& f, const EntryMap& m,
                    const AnalyticDoseModel& model, const glm::dvec3& p) {
  const glm::dvec3 v = p - f.source;
  const double z = glm::dot(v, f.axis);
  if (!(z > 1.0)) return 0.0;
  const double x = glm::dot(v, f.field_x) * beam.sad_mm / z;
  const double y = glm::dot(v, f.field_y) * beam.sad_mm / z;
  const double depth = glm::length(v) - m.lookup(x, y);
  if (!(depth > 0.0)) return 0.0;  // in air (or no tissue on this ray)
  const double s = std::sqrt(2.0) * model.penumbra_sigma_mm;
  const double oar = 0.25 * (std::erf((x - beam.x1_mm) / s) - std::erf((x - beam.x2_mm) / s)) *
                     (std::erf((y - beam.y1_mm) / s) - std::erf((y - beam.y2_mm) / s));
  const double pdd = (1.0 - std::exp(-model.build_up_per_mm * depth)) *
                     std::exp(-model.attenuation_per_mm * depth);
  const double inv_sq = (beam.sad_mm / z) * (beam.sad_mm / z);
  return beam.weight * pdd * oar * inv_sq;
}

}  // namespace

ScalarVolume analytic_beam_dose(const std::vector<Beam>& beams, const RenderVolume& anatomy,
                                double threshold, double spacing, double prescription,
                                const AnalyticDoseModel& model) {
  if (beams.empty()) throw InputError("dose", "analytic dose needs at least one beam");
  std::vector<BeamFrame> frames;
  std::vector<EntryMap> maps;
  for (const Beam& b : beams) {
    frames.push_back(beam_frame(b));
    maps.push_back(entry_map(b, frames.back(), anatomy, threshold));
  }
  auto total = [&](const glm::dvec3& p) {
    double d = 0.0;
    for (size_t i = 0; i < beams.size(); ++i)
      d += beam_dose_at(beams[i], frames[i], maps[i], model, p);
    return d;
  };
  const double at_iso = total(beams[0].isocentre);
  if (!(at_iso > 0.0))
    throw InputError("dose", "the first beam's isocentre receives no dose (is it in tissue?)");
  const double scale = prescription / at_iso;

  const auto [lo, hi] = anatomy.geometry().patient_bounds();
  ScalarVolume dose;
  dose.geometry.spacing = glm::dvec3(spacing);
  dose.geometry.dims = glm::ivec3(glm::ceil((hi - lo) / spacing)) + 1;
  dose.geometry.origin = lo;
  std::vector<float> d(size_t(dose.geometry.voxel_count()));
  size_t n = 0;
  for (int k = 0; k < dose.geometry.dims.z; ++k)
    for (int j = 0; j < dose.geometry.dims.y; ++j)
      for (int i = 0; i < dose.geometry.dims.x; ++i)
        d[n++] = float(scale * total(dose.geometry.patient_from_index({i, j, k})));
  dose.voxels = std::move(d);
  dose.validate("analytic dose");
  return dose;
}

}  // namespace vista
