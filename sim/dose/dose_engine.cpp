// Dose engine: beam's-eye-view radiological depth tables, per-voxel model evaluation in
// parallel, incremental sums.
#include "sim/dose/dose_engine.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>

#include "core/error.h"
#include "sim/dose/dose_voxels.h"
#include "sim/dose/electron_density.h"
#include "sim/dose/photon_beam_model.h"
#include "sim/dose/radiological_path.h"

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

std::vector<float> density_values(const ScalarVolume& ct, bool heterogeneity) {
  std::vector<float> rho(ct.size());
  for (size_t n = 0; n < rho.size(); ++n) {
    const double hu = ct.at(int64_t(n));
    // Without heterogeneity the patient is water inside its outline.
    rho[n] = float(heterogeneity ? electron_density(hu) : (hu > -950.0 ? 1.0 : 0.0));
  }
  return rho;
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

// A blurred aperture tabulated over the isocentre plane at a range of kernel widths: the
// lateral part of the model costs a trilinear lookup per voxel instead of erf sums.
struct ApertureTable {
  double half = 0.0, h = 1.0, q0 = 0.0, dq = 1.0;
  double inv_h = 1.0, inv_dq = 1.0;  // multiplications, not divisions, per voxel
  int n = 0, levels = 1;
  // [iy][ix][level]: a lookup's two width levels share a cache line, and a voxel's four
  // corners span two lines per row instead of eight lines across two level planes.
  std::vector<float> v;

  double lookup(double X, double Y, double q) const {
    const double fx = std::clamp((X + half) * inv_h, 0.0, n - 1.000001);
    const double fy = std::clamp((Y + half) * inv_h, 0.0, n - 1.000001);
    const double fq = levels > 1 ? std::clamp((q - q0) * inv_dq, 0.0, levels - 1.000001) : 0.0;
    const int ix = int(fx), iy = int(fy), iq = int(fq);
    const double ux = fx - ix, uy = fy - iy, uq = fq - iq;
    const size_t L = size_t(levels), row = size_t(n) * L;
    const float* p = v.data() + (size_t(iy) * size_t(n) + size_t(ix)) * L + size_t(iq);
    // Along the width first (adjacent floats), then x, then y.
    auto at = [&](const float* c) { return levels > 1 ? c[0] + (c[1] - c[0]) * uq : double(c[0]); };
    const double a = at(p) + (at(p + L) - at(p)) * ux;
    const double b = at(p + row) + (at(p + row + L) - at(p + row)) * ux;
    return a + (b - a) * uy;
  }
};

struct KernelTerm {
  double sx, sy, weight;
};

// Fills the table: at each width level, sum over kernel terms of weight times the separable
// sum over open rectangles of (blurred x interval)(blurred y interval), with transmission.
template <class Terms>
void build_table(const std::array<ApertureRect, kMaxLeafPairs>& rects, int nrects,
                 double transmission, double half, double h, double q_lo, double q_hi, int levels,
                 Terms terms_at, WorkerPool& pool, ApertureTable& t) {
  t.half = half;
  t.n = int(std::ceil(2 * half / h)) + 1;
  t.h = 2 * half / (t.n - 1);
  t.levels = q_hi > q_lo ? levels : 1;
  t.q0 = q_lo;
  t.dq = t.levels > 1 ? (q_hi - q_lo) / (t.levels - 1) : 1.0;
  t.inv_h = 1.0 / t.h;
  t.inv_dq = 1.0 / t.dq;
  // Every entry is written; one more float of padding for the vector lookups' far corner.
  t.v.resize(size_t(t.levels) * size_t(t.n) * size_t(t.n) + 1);
  t.v.back() = 0.0f;
  std::atomic<int> next{0};
  auto job = [&](int) {
    // Per kernel term, each rectangle's blurred x and y intervals; then row by row the
    // separable sum, skipping rectangles whose y factor is zero on that row.
    std::vector<std::vector<double>> fx, fy;
    std::vector<double> row(size_t(t.n));
    for (int l; (l = next.fetch_add(1)) < t.levels;) {
      const auto terms = terms_at(t.q0 + t.dq * l);
      fx.resize(terms.size());
      fy.resize(terms.size());
      for (size_t k = 0; k < terms.size(); ++k) {
        fx[k].resize(size_t(nrects) * size_t(t.n));
        fy[k].resize(size_t(nrects) * size_t(t.n));
        for (int r = 0; r < nrects; ++r)
          for (int i = 0; i < t.n; ++i) {
            const double x = -half + i * t.h;
            const ApertureRect& a = rects[size_t(r)];
            fx[k][size_t(r) * size_t(t.n) + size_t(i)] =
                blurred_interval(a.x1, a.x2, x, terms[k].sx);
            fy[k][size_t(r) * size_t(t.n) + size_t(i)] =
                terms[k].weight * blurred_interval(a.y1, a.y2, x, terms[k].sy);
          }
      }
      const size_t L = size_t(t.levels);
      for (int iy = 0; iy < t.n; ++iy) {
        std::fill(row.begin(), row.end(), 0.0);
        for (size_t k = 0; k < terms.size(); ++k)
          for (int r = 0; r < nrects; ++r) {
            const double wy = fy[k][size_t(r) * size_t(t.n) + size_t(iy)];
            if (wy == 0.0) continue;  // most leaf pairs are far from this row
            const double* px = fx[k].data() + size_t(r) * size_t(t.n);
            for (int ix = 0; ix < t.n; ++ix) row[size_t(ix)] += wy * px[ix];
          }
        float* o = t.v.data() + size_t(iy) * size_t(t.n) * L + size_t(l);
        for (int ix = 0; ix < t.n; ++ix)
          o[size_t(ix) * L] = float(transmission + (1.0 - transmission) * row[size_t(ix)]);
      }
    }
  };
  // A small table is built faster on this thread than woken workers can share it.
  if (size_t(t.levels) * size_t(t.n) * size_t(t.n) < (size_t(1) << 21))
    job(0);
  else
    pool.run(job);
}

}  // namespace

// The lateral tables, kept between computations so each edit reuses their memory.
struct DoseEngine::Tables {
  ApertureTable primary, near, far;
  std::vector<double> depth_factors;
  std::vector<float> depth_factors_f;  // the same for the vector kernel
};

// Cumulative radiological path along divergent rays from the source, on a grid of rays over
// the isocentre plane, so the depth of any point is a trilinear lookup, not a ray march.
struct DoseEngine::DepthTable {
  BeamFrame frame;
  double sad = 1000.0, half = 0.0, t0 = 0.0, step = 2.0;
  int n = 0, samples = 0;
  // [ray row b][sample k][ray a]: what a row traced in lockstep produces, and neighbouring
  // rays of a lookup share cache lines.
  std::vector<float> cum;

  double rays_per_mm = 1.0, samples_per_mm = 1.0;  // set with the table
  bool traced = false;
  double max_depth = 0.0;  // the largest radiological depth in the table

  double lookup(const BeamPoint& q) const {
    const double fa = std::clamp((q.X + half) * rays_per_mm, 0.0, n - 1.000001);
    const double fb = std::clamp((q.Y + half) * rays_per_mm, 0.0, n - 1.000001);
    const double fk = std::clamp((q.r - t0) * samples_per_mm, 0.0, samples - 1.000001);
    const int a = int(fa), b = int(fb), k = int(fk);
    const double ua = fa - a, ub = fb - b, uk = fk - k;
    auto at = [&](int ia, int ib) {
      const float* c = cum.data() + (size_t(ib) * size_t(samples) + size_t(k)) * size_t(n) + ia;
      return c[0] + (c[n] - c[0]) * uk;
    };
    return (at(a, b) * (1 - ua) + at(a + 1, b) * ua) * (1 - ub) +
           (at(a, b + 1) * (1 - ua) + at(a + 1, b + 1) * ua) * ub;
  }
};

DoseEngine::DoseEngine(const PhotonBeamParameters& model, const ScalarVolume& ct,
                       const GridGeometry& dose_grid, const DoseEngineSettings& settings)
    : DoseEngine(std::vector<PhotonBeamParameters>{model}, ct, dose_grid, settings) {}

DoseEngine::DoseEngine(const std::vector<PhotonBeamParameters>& models, const ScalarVolume& ct,
                       const GridGeometry& dose_grid, const DoseEngineSettings& settings)
    : models_(models),
      settings_(settings),
      density_values_(density_values(ct, settings.effects.heterogeneity)),
      density_(ct.geometry, density_values_),
      grid_(dose_grid),
      pool_(settings.threads),
      tables_(std::make_unique<Tables>()) {
  grid_.validate("dose grid");
  if (models_.empty()) throw InputError("dose engine", "no machine file");
  if (!(settings_.bev_ray_spacing_mm >= 0.1) || !(settings_.bev_step_mm > 0.0) ||
      !(settings_.scatter_margin_mm >= 0.0))
    throw InputError("dose engine",
                     "bev_ray_spacing_mm must be >= 0.1, bev_step_mm > 0, scatter_margin_mm >= 0");
  if (!settings_.effects.scatter)
    for (PhotonBeamParameters& m : models_) m.scatter_amplitude = 0.0;
  total_.assign(size_t(grid_.voxel_count()), 0.0f);
  const glm::ivec3 d = grid_.dims;
  spans_.assign(size_t(d.y) * size_t(d.z), {0, d.x});
  if (settings_.body_density > 0.0) {
    // The body's extent along each row, from the density at the voxel centres.
    const glm::dmat4 to_patient = grid_.T_patient_index();
    for (int k = 0; k < d.z; ++k)
      for (int j = 0; j < d.y; ++j) {
        int first = d.x, last = -1;
        for (int i = 0; i < d.x; ++i) {
          float rho = 0.0f;
          if (density_.sample(glm::dvec3(to_patient * glm::dvec4(i, j, k, 1.0)), &rho) &&
              rho > settings_.body_density) {
            first = std::min(first, i);
            last = i;
          }
        }
        spans_[size_t(j) + size_t(d.y) * size_t(k)] = {first, last + 1};
      }
  }
  // The same body along j, for beams whose rows run along j: from the i spans, per column.
  spans_j_.assign(size_t(d.x) * size_t(d.z), {d.y, 0});
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j) {
      const auto [first, end] = spans_[size_t(j) + size_t(d.y) * size_t(k)];
      for (int i = first; i < end; ++i) {
        auto& c = spans_j_[size_t(i) + size_t(d.x) * size_t(k)];
        c = {std::min(c[0], j), std::max(c[1], j + 1)};
      }
    }
  for (const auto& s : spans_) voxels_in_body_ += std::max(0, s[1] - s[0]);
  // The body's box in the density grid (a voxel of margin for the interpolation): the depth
  // tables' rays are traced only through it; the air around it adds nothing measurable.
  const glm::ivec3 cd = density_.geometry().dims;
  body_lo_ = glm::dvec3(0.0);
  body_hi_ = glm::dvec3(cd - 1);
  if (settings_.body_density > 0.0) {
    glm::ivec3 lo = cd, hi(-1);
    const float* rho = density_values_.data();
    for (int k = 0, n = 0; k < cd.z; ++k)
      for (int j = 0; j < cd.y; ++j)
        for (int i = 0; i < cd.x; ++i, ++n)
          if (rho[n] > settings_.body_density) {
            lo = glm::min(lo, glm::ivec3(i, j, k));
            hi = glm::max(hi, glm::ivec3(i, j, k));
          }
    if (hi.x >= 0) {
      body_lo_ = glm::dvec3(glm::max(lo - 1, glm::ivec3(0)));
      body_hi_ = glm::dvec3(glm::min(hi + 1, cd - 1));
    } else {
      body_hi_ = glm::dvec3(-1.0);  // no body: no ray meets it
    }
  }
}

DoseEngine::~DoseEngine() = default;

const PhotonBeamParameters* DoseEngine::find_model(const Beam& b) const {
  for (const PhotonBeamParameters& m : models_)
    if (std::abs(b.energy_mv - m.energy_mv) <= 0.05) return &m;
  return nullptr;
}

const PhotonBeamParameters& DoseEngine::model_for(const Beam& b) const {
  const PhotonBeamParameters* m = find_model(b);
  if (!m) throw InputError("dose engine", cannot_compute(b));
  return *m;
}

std::string DoseEngine::cannot_compute(const Beam& b) const {
  // A beam of another energy would be computed with another energy's kernels: silently wrong.
  if (find_model(b)) return {};
  std::string have;
  for (const PhotonBeamParameters& m : models_)
    have += (have.empty() ? "" : ", ") + std::to_string(int(std::lround(m.energy_mv))) + " MV";
  return "beam '" + b.name + "' is " + std::to_string(int(std::lround(b.energy_mv))) +
         " MV; the machine files are for " + have;
}

void DoseEngine::set_beams(const std::vector<Beam>& beams) {
  for (const Beam& b : beams)
    if (const std::string why = cannot_compute(b); !why.empty())
      throw InputError("dose engine", why);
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
  if (const std::string why = cannot_compute(beam); !why.empty())
    throw InputError("dose engine", why);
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
  // In blocks across the pool; each block summed beam by beam (vectorised by the compiler).
  constexpr size_t kBlock = 1 << 16;
  const size_t blocks = (total_.size() + kBlock - 1) / kBlock;
  std::atomic<size_t> next{0};
  auto sum = [&](int) {
    for (size_t b; (b = next.fetch_add(1)) < blocks;) {
      const size_t lo = b * kBlock, hi = std::min(total_.size(), lo + kBlock);
      std::fill(total_.begin() + std::ptrdiff_t(lo), total_.begin() + std::ptrdiff_t(hi), 0.0f);
      for (size_t i = 0; i < beams_.size(); ++i) {
        const float w = float(beams_[i].weight);
        const float* d = per_beam_[i].data();
        for (size_t n = lo; n < hi; ++n) total_[n] += w * d[n];
      }
    }
  };
  pool_.run(sum);
}

double DoseEngine::radiological_depth(size_t beam, const glm::dvec3& p) const {
  const DepthTable& t = *depth_.at(beam);
  return t.lookup(project(t.frame, t.sad, p));
}

void DoseEngine::compute_beam(size_t index) {
  ++computations_;
  std::vector<float>& d = per_beam_[index];
  // Voxels outside the body are never written, so they stay the zero they start as; those
  // inside are overwritten: no clearing pass per edit.
  if (d.size() != size_t(grid_.voxel_count())) d.assign(size_t(grid_.voxel_count()), 0.0f);
  spare_ = std::move(depth_[index]);
  depth_[index] = evaluate(beams_[index], 1.0f, d, true);
}

void DoseEngine::accumulate(const Beam& beam, double mu, std::vector<float>& out) {
  if (out.size() != size_t(grid_.voxel_count()))
    throw InputError("dose engine", "accumulation buffer does not match the grid");
  if (const std::string why = cannot_compute(beam); !why.empty())
    throw InputError("dose engine", why);
  spare_ = evaluate(beam, float(mu), out, false);
}

std::unique_ptr<DoseEngine::DepthTable> DoseEngine::evaluate(const Beam& beam, float scale,
                                                             std::vector<float>& out,
                                                             bool overwrite) {
  const PhotonBeamParameters& model = model_for(beam);
  // Refill the previous table of this slot when there is one: no fresh 30 MB per edit.
  using Clock = std::chrono::steady_clock;
  auto ms = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double, std::milli>(b - a).count();
  };
  const Clock::time_point t_start = Clock::now();
  std::unique_ptr<DepthTable> table = std::move(spare_);
  if (!table) table = std::make_unique<DepthTable>();
  DepthTable& t = *table;
  const BeamFrame frame = beam_frame(beam);
  const double reach = std::max(
      {std::abs(beam.x1_mm), std::abs(beam.x2_mm), std::abs(beam.y1_mm), std::abs(beam.y2_mm)});
  // The table's width in 25 mm steps: an aperture edit (jaws, leaves) that stays within the
  // step leaves the table as it was, so it is reused instead of traced again, and the result
  // does not depend on the edit history.
  const double half = std::ceil((reach + settings_.scatter_margin_mm) / 25.0) * 25.0;
  // Rays at about the asked spacing across the table (at most 2048 per side).
  const int rays =
      std::clamp(int(std::lround(2.0 * half / settings_.bev_ray_spacing_mm)) + 1, 8, 2048);
  const bool reuse = t.traced && t.sad == beam.sad_mm && t.half == half && t.n == rays &&
                     t.step == settings_.bev_step_mm && t.frame.source == frame.source &&
                     t.frame.axis == frame.axis && t.frame.field_x == frame.field_x &&
                     t.frame.field_y == frame.field_y;
  t.frame = frame;
  t.sad = beam.sad_mm;
  t.half = half;
  t.n = rays;
  t.step = settings_.bev_step_mm;
  if (!reuse) {
    ++depth_tables_traced_;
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
    t.t0 = std::max(0.0,
                    std::min(lo, glm::distance(0.5 * (box[0] + box[1]), t.frame.source) - radius));
    t.samples = std::max(2, int(std::ceil((hi - t.t0) / t.step)) + 2);
    t.rays_per_mm = (t.n - 1) / (2 * t.half);
    t.samples_per_mm = 1.0 / t.step;
    t.cum.resize(size_t(t.n) * size_t(t.n) * size_t(t.samples));  // every entry is written

    std::atomic<int> next_row{0};
    const glm::dmat4 T = density_.T_index_patient();
    const glm::ivec3 dims = density_.geometry().dims;
    // A row of rays at a time, traced in lockstep (SIMD lanes across the row's rays) over the
    // samples where any of them crosses the body's box; before that the path is 0, after it
    // constant.
    auto trace = [&](int) {
      const size_t n = size_t(t.n);
      std::vector<float> soa(6 * n);
      const RayBundle bundle{{soa.data(), soa.data() + n, soa.data() + 2 * n},
                             {soa.data() + 3 * n, soa.data() + 4 * n, soa.data() + 5 * n},
                             n};
      for (int row; (row = next_row.fetch_add(1)) < t.n;) {
        int k0 = t.samples, k1 = -1;
        for (int col = 0; col < t.n; ++col) {
          const double X = -t.half + 2 * t.half * col / (t.n - 1);
          const double Y = -t.half + 2 * t.half * row / (t.n - 1);
          const glm::dvec3 dir =
              glm::normalize(t.frame.axis * t.sad + t.frame.field_x * X + t.frame.field_y * Y);
          // In the density grid's index space: one transform per ray.
          const glm::dvec3 p0 = glm::dvec3(T * glm::dvec4(t.frame.source + dir * t.t0, 1.0));
          const glm::dvec3 dp = glm::dmat3(T) * (dir * t.step);
          double k_lo = 0.0, k_hi = t.samples - 1.0;
          for (int a = 0; a < 3; ++a) {
            soa[size_t(a) * n + size_t(col)] = float(p0[a]);
            soa[size_t(3 + a) * n + size_t(col)] = float(dp[a]);
            if (dp[a] == 0.0) {
              if (p0[a] < body_lo_[a] || p0[a] > body_hi_[a]) k_lo = 1.0, k_hi = 0.0;
              continue;
            }
            const double e0 = (body_lo_[a] - p0[a]) / dp[a], e1 = (body_hi_[a] - p0[a]) / dp[a];
            k_lo = std::max(k_lo, std::min(e0, e1));
            k_hi = std::min(k_hi, std::max(e0, e1));
          }
          if (k_lo <= k_hi) {
            k0 = std::min(k0, std::max(0, int(std::floor(k_lo)) - 1));
            k1 = std::max(k1, std::min(t.samples - 1, int(std::ceil(k_hi)) + 1));
          }
        }
        float* c = t.cum.data() + size_t(row) * n * size_t(t.samples);
        if (k1 < k0) {
          std::fill(c, c + n * size_t(t.samples), 0.0f);
          continue;
        }
        // Traced straight into place for samples k0..k1; zero before, the last row after.
        float* traced = c + size_t(k0) * n;
        trace_radiological_paths(density_values_.data(), dims, bundle, k0, k1, float(t.step),
                                 traced);
        std::fill(c, traced, 0.0f);
        const float* last_row = c + size_t(k1) * n;
        for (int k = k1 + 1; k < t.samples; ++k)
          std::copy(last_row, last_row + n, c + size_t(k) * n);
      }
    };
    pool_.run(trace);
    // Each ray's path is cumulative, so the deepest point is some ray's last sample.
    t.max_depth = 0.0;
    for (size_t ray = 0; ray < size_t(t.n) * size_t(t.n); ++ray)
      t.max_depth =
          std::max(t.max_depth,
                   double(t.cum[((ray / size_t(t.n)) * size_t(t.samples) + size_t(t.samples) - 1) *
                                    size_t(t.n) +
                                ray % size_t(t.n)]));
    t.traced = true;
  }
  const Clock::time_point t_traced = Clock::now();

  const bool isq = settings_.effects.inverse_square;
  // Lateral tables, their width ranges bounded over the grid's depths and distances.
  std::array<ApertureRect, kMaxLeafPairs> rects;
  const int nrects = aperture_rects(beam, rects);
  const bool tab = settings_.tabulate_apertures;
  ApertureTable& primary_t = tables_->primary;
  ApertureTable& near_t = tables_->near;
  ApertureTable& far_t = tables_->far;
  if (tab) {
    double z_lo = INFINITY, z_hi = 0.0;
    const auto gb = grid_.patient_bounds();
    for (int c = 0; c < 8; ++c) {
      const glm::dvec3 corner((c & 1) ? gb[1].x : gb[0].x, (c & 2) ? gb[1].y : gb[0].y,
                              (c & 4) ? gb[1].z : gb[0].z);
      const double z = glm::dot(corner - t.frame.source, t.frame.axis);
      z_lo = std::min(z_lo, z);
      z_hi = std::max(z_hi, z);
    }
    z_lo = std::max(z_lo, 0.05 * t.sad);  // nearer than that there is nothing to tabulate
    z_hi = std::max(z_hi, z_lo);
    const double mag_lo = isq ? t.sad / z_hi : 1.0, mag_hi = isq ? t.sad / z_lo : 1.0;
    const double d_hi = t.max_depth;
    const DepthTerms a = depth_terms(model, 0.0, mag_lo), b = depth_terms(model, d_hi, mag_hi);
    const double tr = std::clamp(model.transmission, 0.0, 1.0);
    const double srcx = model.source_sigma_x_mm, srcy = model.source_sigma_y_mm;
    auto floor_w = [](double w) { return std::max(w, 1e-3); };
    // The primary is the transmission beyond six widths from the field: its fine table
    // need not reach as far as the scatter tables.
    const double primary_half =
        std::min(t.half, reach + 6.0 * std::hypot(std::max(srcx, srcy), b.electron) + 1.0);
    build_table(
        rects, nrects, tr, primary_half, 0.5, a.electron, b.electron, 12,
        [&](double e) {
          return std::array<KernelTerm, 1>{
              {{floor_w(std::hypot(srcx, e)), floor_w(std::hypot(srcy, e)), 1.0}}};
        },
        pool_, primary_t);
    if (model.scatter_amplitude > 0.0) {
      build_table(
          rects, nrects, tr, t.half, 2.0, a.near_width, b.near_width, 10,
          [&](double s) {
            return std::array<KernelTerm, 1>{{{floor_w(s), floor_w(s), 1.0}}};
          },
          pool_, near_t);
      build_table(
          rects, nrects, tr, t.half, 4.0, a.far_length, b.far_length, 8,
          [&](double L) {
            std::array<KernelTerm, 5> k;
            for (size_t j = 0; j < 5; ++j)
              k[j] = {floor_w(kLongTailKernel[j].width * L), floor_w(kLongTailKernel[j].width * L),
                      kLongTailKernel[j].weight};
            return k;
          },
          pool_, far_t);
    }
  }
  // P(d), w S_near(d), (1 - w) S_far(d) every 0.25 mm of radiological depth.
  constexpr double kPerMm = 4.0;
  const double d_top = tab ? t.max_depth : 0.0;
  std::vector<double>& factors = tables_->depth_factors;
  factors.resize(3 * (size_t(d_top * kPerMm) + 3));
  for (size_t k = 0; k < factors.size() / 3; ++k) {
    const DepthTerms m = depth_terms(model, double(k) / kPerMm, 1.0);
    factors[3 * k] = m.primary, factors[3 * k + 1] = m.near, factors[3 * k + 2] = m.far;
  }
  const Clock::time_point t_tables = Clock::now();
  std::atomic<int> next_slice{0};
  const glm::dmat4 to_patient = grid_.T_patient_index();
  // Rows run along whichever of the grid's i and j axes lies closer to the beam axis, so
  // neighbouring voxels stay on the same depth-table rays (which are contiguous along the
  // ray) instead of jumping across them: about 1.7x fewer cache misses for a beam across i.
  const bool along_j = std::abs(glm::dot(grid_.direction[1], t.frame.axis)) >
                       std::abs(glm::dot(grid_.direction[0], t.frame.axis));
  const std::vector<std::array<int, 2>>& spans = along_j ? spans_j_ : spans_;
  // Along a row the source-relative position is affine, so the beam coordinates are too
  // (before the divergence divide): three adds per voxel instead of a projection.
  const glm::dvec3 step = glm::dvec3(to_patient[along_j ? 1 : 0]);
  const double dz = glm::dot(step, t.frame.axis), dx = glm::dot(step, t.frame.field_x),
               dy = glm::dot(step, t.frame.field_y);
  const size_t stride = along_j ? size_t(grid_.dims.x) : 1;
  auto voxel = [&](double z, double xs, double ys) -> float {
    if (!(z > 0.0)) return 0.0f;
    const double sc = t.sad / z;
    const BeamPoint q{z, xs * sc, ys * sc, std::sqrt(z * z + xs * xs + ys * ys)};
    const double depth = t.lookup(q);
    if (!tab) return scale * float(dose_per_mu(model, beam, isq ? q.z : t.sad, q.X, q.Y, depth));
    if (!std::isfinite(q.X) || !std::isfinite(q.Y) || !std::isfinite(depth)) return 0.0f;
    const double mag = isq ? sc : 1.0;
    // The depth factors from their table (they do not depend on the distance); the kernel
    // widths are linear in depth and distance.
    const double fd = std::min(depth * kPerMm, double(factors.size() / 3 - 2));
    const int id = int(fd);
    const double ud = fd - id;
    const double* f = factors.data() + 3 * size_t(id);
    const double primary = f[0] + (f[3] - f[0]) * ud;
    const double grow = model.scatter_growth * depth;
    double lateral =
        primary *
        primary_t.lookup(q.X, q.Y, (model.electron_sigma_mm + model.electron_growth * depth) * mag);
    if (model.scatter_amplitude > 0.0)
      lateral += (f[1] + (f[4] - f[1]) * ud) *
                     near_t.lookup(q.X, q.Y, (model.scatter_sigma_near_mm + grow) * mag) +
                 (f[2] + (f[5] - f[2]) * ud) *
                     far_t.lookup(q.X, q.Y, (model.scatter_sigma_far_mm + grow) * mag);
    const double horn = 1.0 + model.horn_per_mm2 * (q.X * q.X + q.Y * q.Y);
    return scale * float(model.gy_per_mu * mag * mag * lateral * horn);
  };
  // The vector kernel for the tabulated model (its gathers index with 32-bit integers).
  VoxelModel vm;
  const bool simd = tab && settings_.vector_kernel && t.cum.size() < (size_t(1) << 31) &&
                    primary_t.v.size() < (size_t(1) << 31) && near_t.v.size() < (size_t(1) << 31) &&
                    far_t.v.size() < (size_t(1) << 31);
  std::vector<float>& factors_f = tables_->depth_factors_f;
  if (simd) {
    factors_f.assign(factors.begin(), factors.end());
    vm.cum = t.cum.data();
    vm.rays = t.n, vm.samples = t.samples;
    vm.half = float(t.half), vm.rays_per_mm = float(t.rays_per_mm), vm.t0 = float(t.t0);
    vm.samples_per_mm = float(t.samples_per_mm);
    vm.factors = factors_f.data();
    vm.factor_entries = int(factors.size() / 3);
    vm.per_mm = float(kPerMm);
    auto view = [](const ApertureTable& a) {
      return ApertureTableView{a.v.data(),     a.n,         a.levels,       float(a.half),
                               float(a.inv_h), float(a.q0), float(a.inv_dq)};
    };
    vm.primary = view(primary_t);
    vm.scatter = model.scatter_amplitude > 0.0;
    if (vm.scatter) vm.near = view(near_t), vm.far = view(far_t);
    vm.inverse_square = isq;
    vm.sad = float(t.sad), vm.scale = scale, vm.gy_per_mu = float(model.gy_per_mu);
    vm.horn_per_mm2 = float(model.horn_per_mm2);
    vm.electron_sigma = float(model.electron_sigma_mm);
    vm.electron_growth = float(model.electron_growth);
    vm.scatter_growth = float(model.scatter_growth);
    vm.sigma_near = float(model.scatter_sigma_near_mm);
    vm.sigma_far = float(model.scatter_sigma_far_mm);
  }
  auto dose = [&](int) {
    const glm::ivec3 d = grid_.dims;
    const int rows = along_j ? d.x : d.y;
    std::vector<float> line(size_t(std::max(d.x, d.y)));
    for (int k; (k = next_slice.fetch_add(1)) < d.z;)
      for (int r = 0; r < rows; ++r) {
        const auto [s0, s1] = spans[size_t(r) + size_t(rows) * size_t(k)];
        if (s0 >= s1) continue;
        const int i = along_j ? r : s0, j = along_j ? s0 : r;
        const glm::dvec3 v0 = glm::dvec3(to_patient * glm::dvec4(i, j, k, 1.0)) - t.frame.source;
        const double z0 = glm::dot(v0, t.frame.axis), x0 = glm::dot(v0, t.frame.field_x),
                     y0 = glm::dot(v0, t.frame.field_y);
        float* o = out.data() + size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k));
        if (simd)
          dose_along_line(vm, float(z0), float(x0), float(y0), float(dz), float(dx), float(dy),
                          s1 - s0, line.data());
        for (int n = 0; n < s1 - s0; ++n, o += stride) {
          // The body is the union of the rows along i: a column keeps to it exactly.
          if (along_j) {
            const auto& sp = spans_[size_t(s0 + n) + size_t(d.y) * size_t(k)];
            if (i < sp[0] || i >= sp[1]) continue;
          }
          const float v = simd ? line[size_t(n)] : voxel(z0 + dz * n, x0 + dx * n, y0 + dy * n);
          *o = overwrite ? v : *o + v;
        }
      }
  };
  pool_.run(dose);
  timings_ = {ms(t_start, t_traced), ms(t_traced, t_tables), ms(t_tables, Clock::now())};
  return table;
}

}  // namespace vista
