// `vista dose`: plan or scene beams, segment by segment, through the dose engine to a file.
#include "firmware-host/dose_command.h"

#include <chrono>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "firmware-host/session/scene_loader.h"
#include "io/beam_model_file.h"
#include "io/dicom/dicom_item.h"
#include "io/dicom/dicom_study.h"
#include "io/dicom/rt_plan.h"
#include "io/metaimage.h"
#include "sim/dose/dose_engine.h"

namespace vista {
namespace {

// A segment between two control points, delivered with the mean of their apertures and
// angles (exact for step-and-shoot pairs, the usual approximation for sliding windows).
Beam segment(const RtBeam& b, size_t k) {
  Beam a = beam_at(b, k), c = beam_at(b, k + 1), m = a;
  auto mean = [](double x, double y) { return 0.5 * (x + y); };
  m.x1_mm = mean(a.x1_mm, c.x1_mm), m.x2_mm = mean(a.x2_mm, c.x2_mm);
  m.y1_mm = mean(a.y1_mm, c.y1_mm), m.y2_mm = mean(a.y2_mm, c.y2_mm);
  // Angles through the short way round (an arc crossing 0/360).
  double dg = std::remainder(c.gantry_deg - a.gantry_deg, 360.0);
  m.gantry_deg = a.gantry_deg + 0.5 * dg;
  m.isocentre = 0.5 * (a.isocentre + c.isocentre);
  for (int p = 0; p < a.mlc.pairs; ++p) {
    m.mlc.bank_a_mm[size_t(p)] = mean(a.mlc.bank_a_mm[size_t(p)], c.mlc.bank_a_mm[size_t(p)]);
    m.mlc.bank_b_mm[size_t(p)] = mean(a.mlc.bank_b_mm[size_t(p)], c.mlc.bank_b_mm[size_t(p)]);
  }
  return m;
}

GridGeometry dose_grid_over(const GridGeometry& ct, double spacing) {
  GridGeometry g = ct;
  g.spacing = glm::dvec3(spacing);
  for (int a = 0; a < 3; ++a)
    g.dims[a] = std::max(2, int(std::floor((ct.dims[a] - 1) * ct.spacing[a] / spacing)) + 1);
  return g;
}

}  // namespace

int run_dose(const DoseCommand& c) {
  const auto t0 = std::chrono::steady_clock::now();
  const std::string machine_path =
      c.machine.empty() ? std::string(VISTA_SOURCE_DIR) + "/sim/dose/machines/elekta_6mv.toml"
                        : c.machine;
  const PhotonBeamParameters model = read_beam_model(machine_path);
  ScalarVolume ct;
  struct Weighted {
    Beam beam;
    double mu;
  };
  std::vector<Weighted> parts;
  if (!c.scene.empty()) {
    const SceneDescription d = load_scene_description(c.scene);
    LoadedScene s = load_scene(d);
    if (!s.anatomy) throw InputError(c.scene, "the scene has no anatomy to compute the dose in");
    ct.geometry = s.anatomy->geometry();
    ct.voxels =
        std::vector<float>(s.anatomy->data(), s.anatomy->data() + ct.geometry.voxel_count());
    for (const auto& b : d.beams) parts.push_back({b.beam, b.beam.weight});
    if (parts.empty()) throw InputError(c.scene, "the scene has no [[beam]]s");
  } else {
    if (c.ct.empty() || c.plan.empty())
      throw InputError("vista dose", "give --ct and --plan, or --scene");
    StudyOptions options;
    options.uneven = UnevenSpacing::resample;
    const DicomStudy study = scan_dicom(c.ct, options);
    const ImageSeries* series = study.primary_series();
    if (!series || series->slices.size() < 2)
      throw InputError(c.ct, "no CT series of two or more slices");
    std::fprintf(stderr, "CT: %zu slices\n", series->slices.size());
    ct = load_series_voxels(*series);
    const RtPlan plan = read_rt_plan(DicomFile::open(c.plan));
    if (!plan.frame_of_reference_uid.empty() &&
        plan.frame_of_reference_uid != series->frame_of_reference_uid)
      throw InputError(c.plan, "frame of reference " + plan.frame_of_reference_uid +
                                   " is not the CT's " + series->frame_of_reference_uid);
    for (const RtBeam& b : plan.beams) {
      if (!b.meterset_mu) throw InputError(c.plan, "beam '" + b.name + "' has no BeamMeterset");
      const size_t n = b.control_points.size();
      if (!c.every_control_point || n < 2) {
        parts.push_back({beam_at(b, 0), *b.meterset_mu});
        continue;
      }
      const double total =
          b.final_cumulative_meterset_weight > 0 ? b.final_cumulative_meterset_weight : 1.0;
      for (size_t k = 0; k + 1 < n; ++k) {
        const double w = b.control_points[k + 1].cumulative_meterset_weight -
                         b.control_points[k].cumulative_meterset_weight;
        if (w > 0) parts.push_back({segment(b, k), *b.meterset_mu * w / total});
      }
    }
  }
  const GridGeometry grid = dose_grid_over(ct.geometry, c.spacing_mm);
  std::fprintf(stderr, "dose grid %d x %d x %d at %.3g mm; %zu beam segments\n", grid.dims.x,
               grid.dims.y, grid.dims.z, c.spacing_mm, parts.size());
  DoseEngineSettings settings;
  settings.threads = c.threads;
  DoseEngine engine(model, ct, grid, settings);
  std::vector<float> dose(size_t(grid.voxel_count()), 0.0f);
  for (size_t k = 0; k < parts.size(); ++k) {
    engine.accumulate(parts[k].beam, parts[k].mu, dose);
    if ((k + 1) * 10 / parts.size() != k * 10 / parts.size() || k + 1 == parts.size())
      std::fprintf(stderr, "segments: %zu / %zu\n", k + 1, parts.size());
  }
  ScalarVolume out;
  out.geometry = grid;
  float top = 0.0f;
  size_t at = 0;
  for (size_t n = 0; n < dose.size(); ++n)
    if (dose[n] > top) top = dose[n], at = n;
  out.voxels = std::move(dose);
  write_metaimage(c.output, out);
  const glm::dvec3 p = grid.patient_from_linear(at);
  std::printf("wrote %s: maximum %.3f Gy at (%.1f, %.1f, %.1f) mm; %.1f s\n", c.output.c_str(), top,
              p.x, p.y, p.z,
              std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  return 0;
}

}  // namespace vista
