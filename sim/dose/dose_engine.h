// The steerable dose engine: per-beam doses on a grid over a CT, summed by weight, recomputed
// only for what changed.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "core/beam_geometry.h"
#include "core/photon_beam_parameters.h"
#include "core/rt/worker_pool.h"
#include "render/volume.h"

namespace vista {

// The effects a scene or plan asks for; an effect that is off costs nothing.
struct DoseEffects {
  bool heterogeneity = true;   // radiological depth through the CT's electron density
  bool scatter = true;         // phantom scatter kernels (off: primary only)
  bool inverse_square = true;  // off: every plane is treated as at the isocentre distance
};

struct DoseEngineSettings {
  DoseEffects effects;
  // Beam's-eye-view depth table: rays this far apart at the isocentre plane, reaching the
  // field plus `scatter_margin_mm` (farther voxels take the edge rays' depth; their dose is
  // scatter of a few per cent at most). Error against time for both: docs/accuracy.md.
  double bev_ray_spacing_mm = 2.2;
  double bev_step_mm = 2.0;  // step along each ray for radiological depth
  double scatter_margin_mm = 60.0;
  int threads = 0;
  // Blurred apertures tabulated per beam over the isocentre plane (primary 0.5 mm, near scatter
  // 2 mm, far scatter 4 mm; a dozen kernel widths each) instead of evaluated per voxel.
  bool tabulate_apertures = true;
  // The tabulated model's voxel loop in SIMD lanes (float); false: the scalar (double) loop,
  // kept as the reference the vector kernel is tested against.
  bool vector_kernel = true;
  // Voxels outside the body get no dose, as clinical systems report it and at no cost: per
  // row of the dose grid only the span from the first to the last voxel whose electron
  // density exceeds this is computed (cavities inside stay). 0 computes every voxel.
  double body_density = 0.1;
};

// Where one beam computation's time went (milliseconds, wall clock).
struct DoseTimings {
  double depth_ms = 0, tables_ms = 0, voxels_ms = 0;
};

class DoseEngine {
 public:
  // `ct` in Hounsfield units; the dose is computed on `dose_grid` (patient placement of its
  // own). Throws InputError for an invalid grid.
  DoseEngine(const PhotonBeamParameters& model, const ScalarVolume& ct,
             const GridGeometry& dose_grid, const DoseEngineSettings& settings = {});
  // Several machine files, one per energy; each beam is computed with its energy's.
  DoseEngine(const std::vector<PhotonBeamParameters>& models, const ScalarVolume& ct,
             const GridGeometry& dose_grid, const DoseEngineSettings& settings = {});
  ~DoseEngine();

  // Replaces the beams; recomputes those that differ from before. Beam weight is its MU.
  // Throws InputError (changing nothing) for a beam of another energy than the machine's.
  void set_beams(const std::vector<Beam>& beams);
  // Empty when the engine can compute `beam`, else why not (its energy is not the machine's).
  std::string cannot_compute(const Beam& beam) const;
  // One beam edited: only that beam's dose is recomputed.
  void edit_beam(size_t index, const Beam& beam);
  // A weight (MU) change recomputes nothing but the sum.
  void set_weight(size_t index, double mu);

  const GridGeometry& grid() const { return grid_; }
  const std::vector<float>& total() const { return total_; }  // Gy
  const std::vector<float>& beam_dose_per_mu(size_t index) const { return per_beam_[index]; }
  size_t beams() const { return beams_.size(); }
  const Beam& beam(size_t index) const { return beams_[index]; }
  int beam_computations() const { return computations_; }  // how many beam doses were computed
  const DoseTimings& last_timings() const { return timings_; }
  // Depth tables traced so far; an aperture-only edit reuses its beam's table.
  int depth_tables_traced() const { return depth_tables_traced_; }
  int64_t voxels_in_body() const { return voxels_in_body_; }

  // Adds mu times one beam's dose per MU into `out` (the grid's size) without keeping it:
  // for offline sums over many control-point segments.
  void accumulate(const Beam& beam, double mu, std::vector<float>& out);

  // The radiological depth (water-equivalent mm from the surface) of a point along a beam's
  // ray, as the engine computes it; for tests and `vista probe`.
  double radiological_depth(size_t beam, const glm::dvec3& p_patient) const;

 private:
  struct DepthTable;
  struct Tables;
  void compute_beam(size_t index);
  // overwrite: the body's voxels of `out` are set (a beam's own dose); else added to.
  std::unique_ptr<DepthTable> evaluate(const Beam& beam, float scale, std::vector<float>& out,
                                       bool overwrite);
  void resum();

  const PhotonBeamParameters* find_model(const Beam& beam) const;
  const PhotonBeamParameters& model_for(const Beam& beam) const;  // throws InputError
  std::vector<PhotonBeamParameters> models_;                      // one per energy
  DoseEngineSettings settings_;
  // Relative electron density on the CT grid: x-fastest for the path tracer, and bricked for
  // sampling.
  std::vector<float> density_values_;
  RenderVolume density_;
  GridGeometry grid_;
  std::vector<Beam> beams_;
  std::vector<std::vector<float>> per_beam_;
  std::vector<std::unique_ptr<DepthTable>> depth_;
  std::unique_ptr<DepthTable> spare_;  // a table's memory kept for the next computation
  std::vector<float> total_;
  WorkerPool pool_;
  std::unique_ptr<Tables> tables_;
  int computations_ = 0;
  DoseTimings timings_;
  int depth_tables_traced_ = 0;
  // Per dose-grid row (j + ny k): the first and one past the last voxel computed.
  std::vector<std::array<int, 2>> spans_;
  std::vector<std::array<int, 2>> spans_j_;  // per column (i + nx k) along j
  int64_t voxels_in_body_ = 0;
  glm::dvec3 body_lo_{0.0}, body_hi_{0.0};  // the body's box in the density grid's index space
};

}  // namespace vista
