// Dose engine: beam's-eye-view radiological depth tables, per-voxel model evaluation in
// parallel, incremental sums.
#include "sim/dose/dose_engine.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/error.h"
#include "sim/dose/electron_density.h"
#include "sim/dose/photon_beam_model.h"

namespace vista {
namespace {

bool same_geometry(const Beam& a, const Beam& b) {
  if (a.isocentre != b.isocentre || a.gantry_deg != b.gantry_deg ||
      a.collimator_deg != b.collimator_deg || a.couch_deg != b.couch_deg || a.sad_mm != b.sad_mm ||
      a.x1_mm != b.x1_mm || a.x2_mm != b.x2_mm || a.y1_mm != b.y1_mm || a.y2_mm != b.y2_mm ||
      a.energy_mv != b.energy_mv || a.mlc.pairs != b.mlc.pairs ||
      a.mlc.moves_along_x != b.mlc.moves_along_x)
    return false;
  for (int p = 0; p < a.mlc.pairs; ++p)
    if (a.mlc.bank_a_mm[size_t(p)] != b.mlc.bank_a_mm[size_t(p)] ||
        a.mlc.bank_b_mm[size_t(p)] != b.mlc.bank_b_mm[size_t(p)] ||
        a.mlc.boundaries_mm[size_t(p)] != b.mlc.boundaries_mm[size_t(p)])
      return false;
  return a.mlc.pairs == 0 ||
         a.mlc.boundaries_mm[size_t(a.mlc.pairs)] == b.mlc.boundaries_mm[size_t(b.mlc.pairs)];
}

RenderVolume density_volume(const ScalarVolume& ct, bool heterogeneity) {
  std::vector<float> rho(ct.size());
  for (size_t n = 0; n < rho.size(); ++n) {
    const double hu = ct.at(int64_t(n));
    // Without heterogeneity the patient is water inside its outline.
    rho[n] = float(heterogeneity ? electron_density(hu) : (hu > -950.0 ? 1.0 : 0.0));
  }
  return RenderVolume(ct.geometry, std::move(rho));
}

// Points of the dose grid projected into a beam's frame.
struct BeamPoint {
  double z, X, Y, r;  // along the axis, at the isocentre plane, distance from the source
};

BeamPoint project(const BeamFrame& f, double sad, const glm::dvec3& p) {
  const glm::dvec3 v = p - f.source;
  const double z = glm::dot(v, f.axis);
  const double s = z > 0.0 ? sad / z : 0.0;
  return {z, glm::dot(v, f.field_x) * s, glm::dot(v, f.field_y) * s, glm::length(v)};
}

}  // namespace

// Cumulative radiological path along divergent rays from the source, on a grid of rays over
// the isocentre plane, so the depth of any point is a trilinear lookup, not a ray march.
struct DoseEngine::DepthTable {
  BeamFrame frame;
  double sad = 1000.0, half = 0.0, t0 = 0.0, step = 2.0;
  int n = 0, samples = 0;
  std::vector<float> cum;  // [ray b][ray a][sample k]

  double lookup(const BeamPoint& q) const {
    const double fa = std::clamp((q.X + half) / (2 * half) * (n - 1), 0.0, n - 1.000001);
    const double fb = std::clamp((q.Y + half) / (2 * half) * (n - 1), 0.0, n - 1.000001);
    const double fk = std::clamp((q.r - t0) / step, 0.0, samples - 1.000001);
    const int a = int(fa), b = int(fb), k = int(fk);
    const double ua = fa - a, ub = fb - b, uk = fk - k;
    auto at = [&](int ia, int ib) {
      const float* c = cum.data() + (size_t(ib) * size_t(n) + size_t(ia)) * size_t(samples) + k;
      return c[0] + (c[1] - c[0]) * uk;
    };
    return (at(a, b) * (1 - ua) + at(a + 1, b) * ua) * (1 - ub) +
           (at(a, b + 1) * (1 - ua) + at(a + 1, b + 1) * ua) * ub;
  }
};

DoseEngine::DoseEngine(const PhotonBeamParameters& model, const ScalarVolume& ct,
                       const GridGeometry& dose_grid, const DoseEngineSettings& settings)
    : model_(model),
      settings_(settings),
      density_(density_volume(ct, settings.effects.heterogeneity)),
      grid_(dose_grid),
      pool_(settings.threads) {
  grid_.validate("dose grid");
  if (settings_.bev_rays < 8 || settings_.bev_rays > 2048 || !(settings_.bev_step_mm > 0.0))
    throw InputError("dose engine", "bev_rays must be 8..2048 and bev_step_mm > 0");
  if (!settings_.effects.scatter) model_.scatter_amplitude = 0.0;
  total_.assign(size_t(grid_.voxel_count()), 0.0f);
}

DoseEngine::~DoseEngine() = default;

void DoseEngine::set_beams(const std::vector<Beam>& beams) {
  const size_t old = beams_.size();
  beams_.resize(beams.size());
  per_beam_.resize(beams.size());
  depth_.resize(beams.size());
  for (size_t i = 0; i < beams.size(); ++i) {
    const bool changed = i >= old || !same_geometry(beams_[i], beams[i]);
    beams_[i] = beams[i];
    if (changed) compute_beam(i);
  }
  resum();
}

void DoseEngine::edit_beam(size_t index, const Beam& beam) {
  if (index >= beams_.size()) throw InputError("dose engine", "no beam " + std::to_string(index));
  const bool changed = !same_geometry(beams_[index], beam);
  beams_[index] = beam;
  if (changed) compute_beam(index);
  resum();
}

void DoseEngine::set_weight(size_t index, double mu) {
  if (index >= beams_.size()) throw InputError("dose engine", "no beam " + std::to_string(index));
  beams_[index].weight = mu;
  resum();
}

void DoseEngine::resum() {
  std::fill(total_.begin(), total_.end(), 0.0f);
  for (size_t i = 0; i < beams_.size(); ++i) {
    const float w = float(beams_[i].weight);
    const std::vector<float>& d = per_beam_[i];
    for (size_t n = 0; n < total_.size(); ++n) total_[n] += w * d[n];
  }
}

double DoseEngine::radiological_depth(size_t beam, const glm::dvec3& p) const {
  const DepthTable& t = *depth_.at(beam);
  return t.lookup(project(t.frame, t.sad, p));
}

void DoseEngine::compute_beam(size_t index) {
  ++computations_;
  per_beam_[index].assign(size_t(grid_.voxel_count()), 0.0f);
  depth_[index] = evaluate(beams_[index], 1.0f, per_beam_[index]);
}

void DoseEngine::accumulate(const Beam& beam, double mu, std::vector<float>& out) {
  if (out.size() != size_t(grid_.voxel_count()))
    throw InputError("dose engine", "accumulation buffer does not match the grid");
  evaluate(beam, float(mu), out);
}

std::unique_ptr<DoseEngine::DepthTable> DoseEngine::evaluate(const Beam& beam, float scale,
                                                             std::vector<float>& out) {
  auto table = std::make_unique<DepthTable>();
  DepthTable& t = *table;
  t.frame = beam_frame(beam);
  t.sad = beam.sad_mm;
  double reach = std::max(
      {std::abs(beam.x1_mm), std::abs(beam.x2_mm), std::abs(beam.y1_mm), std::abs(beam.y2_mm)});
  t.half = reach + settings_.scatter_margin_mm;
  t.n = settings_.bev_rays;
  t.step = settings_.bev_step_mm;
  // Sample the rays over the CT's extent.
  const auto box = density_.geometry().patient_bounds();
  double lo = INFINITY, hi = 0.0;
  for (int c = 0; c < 8; ++c) {
    const glm::dvec3 corner((c & 1) ? box[1].x : box[0].x, (c & 2) ? box[1].y : box[0].y,
                            (c & 4) ? box[1].z : box[0].z);
    const double r = glm::distance(corner, t.frame.source);
    lo = std::min(lo, r);
    hi = std::max(hi, r);
  }
  const double radius = 0.5 * glm::length(box[1] - box[0]);
  t.t0 =
      std::max(0.0, std::min(lo, glm::distance(0.5 * (box[0] + box[1]), t.frame.source) - radius));
  t.samples = std::max(2, int(std::ceil((hi - t.t0) / t.step)) + 2);
  t.cum.assign(size_t(t.n) * size_t(t.n) * size_t(t.samples), 0.0f);

  std::atomic<int> next_ray{0};
  auto trace = [&](int) {
    for (int ray; (ray = next_ray.fetch_add(1)) < t.n * t.n;) {
      const double X = -t.half + 2 * t.half * (ray % t.n) / (t.n - 1);
      const double Y = -t.half + 2 * t.half * (ray / t.n) / (t.n - 1);
      const glm::dvec3 dir =
          glm::normalize(t.frame.axis * t.sad + t.frame.field_x * X + t.frame.field_y * Y);
      float* c = t.cum.data() + size_t(ray) * size_t(t.samples);
      double sum = 0.0, prev = 0.0;
      for (int k = 0; k < t.samples; ++k) {
        float rho = 0.0f;
        density_.sample(t.frame.source + dir * (t.t0 + k * t.step), &rho);
        if (k > 0) sum += 0.5 * (prev + rho) * t.step;  // trapezoids
        prev = rho;
        c[k] = float(sum);
      }
    }
  };
  pool_.run(trace);

  const bool isq = settings_.effects.inverse_square;
  std::atomic<int> next_slice{0};
  auto dose = [&](int) {
    const glm::ivec3 d = grid_.dims;
    for (int k; (k = next_slice.fetch_add(1)) < d.z;)
      for (int j = 0; j < d.y; ++j)
        for (int i = 0; i < d.x; ++i) {
          const BeamPoint q = project(t.frame, t.sad, grid_.patient_from_index({i, j, k}));
          if (!(q.z > 0.0)) continue;
          const double depth = t.lookup(q);
          out[size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k))] +=
              scale * float(dose_per_mu(model_, beam, isq ? q.z : t.sad, q.X, q.Y, depth));
        }
  };
  pool_.run(dose);
  return table;
}

}  // namespace vista
