// Loading the dose engine's inputs from DICOM, a scene or the built-in demo.
#include "firmware-host/session/dose_inputs.h"

#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "firmware-host/session/scene_loader.h"
#include "io/beam_model_file.h"
#include "io/dicom/dicom_item.h"
#include "io/dicom/dicom_study.h"
#include "io/dicom/rt_plan.h"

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

void from_scene(const std::string& scene, DoseInputs* in) {
  const SceneDescription d = load_scene_description(scene);
  LoadedScene s = load_scene(d);
  if (!s.anatomy) throw InputError(scene, "the scene has no anatomy to compute the dose in");
  in->ct.geometry = s.anatomy->geometry();
  std::vector<float> hu = s.anatomy->linear();
  if (d.anatomy)
    for (float& v : hu) v -= float(d.anatomy->hu_offset);
  in->ct.voxels = std::move(hu);
  for (const auto& b : d.beams) in->beams.push_back({b.beam, b.beam.weight});
  if (in->beams.empty()) throw InputError(scene, "the scene has no [[beam]]s");
  in->description = "scene " + scene;
}

void from_plan(const RtPlan& plan, const std::string& plan_file, bool every_control_point,
               DoseInputs* in) {
  for (const RtBeam& b : plan.beams) {
    if (!b.meterset_mu) throw InputError(plan_file, "beam '" + b.name + "' has no BeamMeterset");
    const size_t n = b.control_points.size();
    if (!every_control_point || n < 2) {
      in->beams.push_back({beam_at(b, 0), *b.meterset_mu});
      in->beams.back().beam.weight = *b.meterset_mu;
      continue;
    }
    const double total =
        b.final_cumulative_meterset_weight > 0 ? b.final_cumulative_meterset_weight : 1.0;
    for (size_t k = 0; k + 1 < n; ++k) {
      const double w = b.control_points[k + 1].cumulative_meterset_weight -
                       b.control_points[k].cumulative_meterset_weight;
      if (w > 0) in->beams.push_back({segment(b, k), *b.meterset_mu * w / total});
    }
  }
  if (in->beams.empty()) throw InputError(plan_file, "the plan has no beams");
  in->description += ", plan " + plan_file;
}

}  // namespace

DoseInputs load_dose_inputs(const DoseInputRequest& r) {
  DoseInputs in;
  if (!r.scene.empty() || r.ct.empty()) {
    if (!r.plan.empty() && r.ct.empty()) throw InputError(r.plan, "a plan needs --ct");
    from_scene(r.scene.empty() ? "demo" : r.scene, &in);
    return in;
  }
  StudyOptions options;
  options.uneven = UnevenSpacing::resample;
  const DicomStudy study = scan_dicom(r.ct, options);
  const ImageSeries* series = study.primary_series();
  if (!series || series->slices.size() < 2)
    throw InputError(r.ct, "no CT series of two or more slices");
  std::fprintf(stderr, "CT: %zu slices\n", series->slices.size());
  in.ct = load_series_voxels(*series);
  in.description = "CT " + r.ct;
  if (r.plan.empty()) {
    in.beams = three_field_plan(in.ct.geometry);
    in.description += ", three-field plan at the CT centre";
    return in;
  }
  const RtPlan plan = read_rt_plan(DicomFile::open(r.plan));
  if (!plan.frame_of_reference_uid.empty() &&
      plan.frame_of_reference_uid != series->frame_of_reference_uid)
    throw InputError(r.plan, "frame of reference " + plan.frame_of_reference_uid +
                                 " is not the CT's " + series->frame_of_reference_uid);
  from_plan(plan, r.plan, r.every_control_point, &in);
  return in;
}

GridGeometry dose_grid_over(const GridGeometry& ct, double spacing) {
  GridGeometry g = ct;
  g.spacing = glm::dvec3(spacing);
  for (int a = 0; a < 3; ++a)
    g.dims[a] = std::max(2, int(std::floor((ct.dims[a] - 1) * ct.spacing[a] / spacing)) + 1);
  return g;
}

std::string default_machine_path() {
  return std::string(VISTA_SOURCE_DIR) + "/sim/dose/machines/elekta_6mv.toml";
}

std::vector<PhotonBeamParameters> read_machines(const std::vector<std::string>& paths) {
  std::vector<PhotonBeamParameters> out;
  for (const std::string& p : paths) out.push_back(read_beam_model(p));
  if (out.empty()) out.push_back(read_beam_model(default_machine_path()));
  return out;
}

std::vector<WeightedBeam> three_field_plan(const GridGeometry& ct) {
  const glm::dvec3 centre = ct.patient_from_index(glm::dvec3(ct.dims - 1) * 0.5);
  std::vector<WeightedBeam> out;
  for (double gantry : {0.0, 90.0, 270.0}) {
    Beam b;
    b.name = "G" + std::to_string(int(gantry));
    b.isocentre = centre;
    b.gantry_deg = gantry;
    b.weight = 100.0;
    out.push_back({b, b.weight});
  }
  return out;
}

}  // namespace vista
