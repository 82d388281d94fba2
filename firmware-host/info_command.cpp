// `vista info`: a readable inventory of medical image files, for physicists checking an export.
#include "firmware-host/info_command.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.h"
#include "io/dicom/dicom_item.h"
#include "io/dicom/dicom_study.h"
#include "io/dicom/rt_dose.h"
#include "io/metaimage.h"
#include "io/nrrd.h"
#include "render/contour_raster.h"

namespace vista {
namespace {

std::string ends(const std::string& s) {
  return s.substr(s.find_last_of('.') + 1);
}

std::string orientation(const GridGeometry& g) {
  const glm::dvec3 n = glm::cross(g.direction[0], g.direction[1]);
  const char* names[3] = {"sagittal", "coronal", "axial"};
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (std::abs(n[a]) > std::abs(n[axis])) axis = a;
  const bool aligned = std::abs(std::abs(n[axis]) - 1.0) < 1e-6;
  return std::string(aligned ? "" : "oblique, near ") + names[axis];
}

void print_grid(std::FILE* out, const char* indent, const GridGeometry& g) {
  std::fprintf(out, "%s%d x %d x %d voxels, spacing %.4g x %.4g x %.4g mm, %s\n", indent, g.dims.x,
               g.dims.y, g.dims.z, g.spacing.x, g.spacing.y, g.spacing.z, orientation(g).c_str());
  const auto b = g.patient_bounds();
  std::fprintf(
      out, "%sorigin (%.2f, %.2f, %.2f) mm; extent x %.1f..%.1f, y %.1f..%.1f, z %.1f..%.1f\n",
      indent, g.origin.x, g.origin.y, g.origin.z, b[0].x, b[1].x, b[0].y, b[1].y, b[0].z, b[1].z);
}

// The largest value and the patient position of its voxel.
void print_range(std::FILE* out, const char* indent, const ScalarVolume& v, const char* unit,
                 bool with_location) {
  float lo = INFINITY, hi = -INFINITY;
  size_t at = 0;
  for (size_t n = 0; n < v.size(); ++n) {
    const float x = v.at(int64_t(n));
    lo = std::min(lo, x);
    if (x > hi) hi = x, at = n;
  }
  std::fprintf(out, "%svalues %.6g .. %.6g %s", indent, lo, hi, unit);
  if (with_location) {
    const glm::dvec3 p = v.geometry.patient_from_linear(at);
    std::fprintf(out, "; maximum at (%.1f, %.1f, %.1f) mm", p.x, p.y, p.z);
  }
  std::fprintf(out, "\n");
}

void print_list(std::FILE* out, const char* title, const std::vector<std::string>& lines) {
  if (lines.empty()) return;
  std::fprintf(out, "%s:\n", title);
  for (const std::string& l : lines) std::fprintf(out, "  %s\n", l.c_str());
}

int info_dicom(const std::filesystem::path& path, std::FILE* out) {
  StudyOptions options;
  options.uneven = UnevenSpacing::resample;  // report, rather than refuse, for a look
  const DicomStudy study = scan_dicom(path, options, [](const std::string& m) {
    std::fprintf(stderr, "\r%s", m.c_str());
    std::fflush(stderr);
  });
  std::fprintf(stderr, "\n");
  std::fprintf(out, "DICOM: %s\n", path.string().c_str());
  const ImageSeries* primary = study.primary_series();
  for (const ImageSeries& s : study.series) {
    std::fprintf(out, "%s series %s%s: %zu slice%s%s%s\n", s.modality.c_str(), s.series_uid.c_str(),
                 &s == primary ? " (shown)" : "", s.slices.size(), s.slices.size() == 1 ? "" : "s",
                 s.description.empty() ? "" : ", ", s.description.c_str());
    print_grid(out, "  ", s.geometry);
    std::fprintf(out, "  frame of reference %s\n", s.frame_of_reference_uid.c_str());
    if (s.gantry_tilt_deg != 0.0)
      std::fprintf(out, "  gantry tilt %.2f degrees\n", s.gantry_tilt_deg);
    for (const std::string& n : s.notes) std::fprintf(out, "  note: %s\n", n.c_str());
    if (&s == primary) {
      const ScalarVolume v = load_series_voxels(s, [](int done, int total) {
        std::fprintf(stderr, "\rreading slices %d / %d", done, total);
        std::fflush(stderr);
      });
      std::fprintf(stderr, "\n");
      print_range(out, "  ", v, s.modality == "CT" ? "HU" : "", false);
    }
  }
  const glm::dvec3 normal =
      primary ? glm::cross(primary->geometry.direction[0], primary->geometry.direction[1])
              : glm::dvec3(0, 0, 1);
  const double thickness = primary ? primary->geometry.spacing.z : 1.0;
  for (const auto& [p, ss] : study.structure_sets) {
    std::fprintf(out, "RT Structure Set %s%s%s: %zu ROIs\n", p.filename().string().c_str(),
                 ss.label.empty() ? "" : " ", ss.label.c_str(), ss.rois.size());
    for (const Roi& r : ss.rois) {
      std::vector<std::vector<glm::dvec3>> closed;
      for (const RoiContour& c : r.contours)
        if (c.type == RoiContour::Type::closed_planar) closed.push_back(c.points);
      const glm::ivec3 rgb(r.color * 255.0f + 0.5f);
      std::fprintf(out, "  %3d %-20s %-9s rgb %3d %3d %3d  %4zu contours  %10.2f cm3\n", r.number,
                   r.name.c_str(), r.interpreted_type.c_str(), rgb.r, rgb.g, rgb.b,
                   r.contours.size(), contour_volume_mm3(closed, normal, thickness) / 1000.0);
    }
  }
  for (const auto& [p, plan] : study.plans) {
    std::fprintf(out, "RT Plan %s%s%s: %zu beams\n", p.filename().string().c_str(),
                 plan.label.empty() ? "" : " ", plan.label.c_str(), plan.beams.size());
    for (const RtBeam& b : plan.beams) {
      const RtControlPoint& c0 = b.control_points.front();
      const RtControlPoint& cn = b.control_points.back();
      std::fprintf(out, "  %d \"%s\" %s %.3g MV, %s, %zu control points", b.number, b.name.c_str(),
                   b.radiation_type.c_str(), c0.energy_mv, b.beam_type.c_str(),
                   b.control_points.size());
      if (b.meterset_mu) std::fprintf(out, ", %.2f MU", *b.meterset_mu);
      std::fprintf(out, "\n    gantry %.1f", c0.gantry_deg);
      if (cn.gantry_deg != c0.gantry_deg)
        std::fprintf(out, " -> %.1f (%s arc)", cn.gantry_deg, c0.gantry_rotation.c_str());
      std::fprintf(out,
                   ", collimator %.1f, couch %.1f, SAD %.0f mm, isocentre (%.1f, %.1f, %.1f)\n",
                   c0.collimator_deg, c0.couch_deg, b.sad_mm, c0.isocentre.x, c0.isocentre.y,
                   c0.isocentre.z);
      try {
        const Beam geom = beam_at(b, 0);
        std::fprintf(out,
                     "    field X %.1f .. %.1f, Y %.1f .. %.1f mm (%.1f x %.1f mm at isocentre)",
                     geom.x1_mm, geom.x2_mm, geom.y1_mm, geom.y2_mm, geom.x2_mm - geom.x1_mm,
                     geom.y2_mm - geom.y1_mm);
      } catch (const InputError& e) {
        std::fprintf(out, "    field: %s", e.message().c_str());
      }
      if (c0.mlc.pairs)
        std::fprintf(out, ", %d-pair %s", c0.mlc.pairs, c0.mlc.moves_along_x ? "MLCX" : "MLCY");
      std::fprintf(out, "\n");
    }
  }
  for (const RtDoseFile& d : study.doses) {
    std::fprintf(out, "RT Dose %s: %s, %s\n", d.path.filename().string().c_str(), d.units.c_str(),
                 d.summation_type.c_str());
    const RtDose dose = read_rt_dose(DicomFile::open(d.path), UnevenSpacing::resample);
    print_grid(out, "  ", dose.dose.geometry);
    print_range(out, "  ", dose.dose, dose.units == "GY" ? "Gy" : "(relative)", true);
    for (const std::string& n : dose.notes) std::fprintf(out, "  note: %s\n", n.c_str());
  }
  print_list(out, "Problems (objects not shown together)", study.problems);
  print_list(out, "Notes", study.notes);
  print_list(out, "Skipped files", study.skipped);
  return 0;
}

}  // namespace

int run_info(const std::string& name, std::FILE* out) {
  const std::filesystem::path path(name);
  const std::string ext = ends(path.filename().string());
  if (ext == "mha" || ext == "mhd") {
    const MetaImage m = read_metaimage(path);
    std::fprintf(out, "MetaImage: %s\n", name.c_str());
    print_grid(out, "  ", m.volume.geometry);
    print_range(out, "  ", m.volume, "", true);
    if (!m.header.frames.empty()) {
      std::fprintf(out, "  %zu frames with per-frame fields:", m.header.frames.size());
      for (const auto& [key, value] : m.header.frames.begin()->second)
        std::fprintf(out, " %s", key.c_str());
      std::fprintf(out, "\n");
    }
    return 0;
  }
  if (ext == "nrrd" || ext == "nhdr") {
    const Nrrd n = read_nrrd(path);
    std::fprintf(out, "NRRD: %s (%s)\n", name.c_str(), n.header.encoding.c_str());
    print_grid(out, "  ", n.volume.geometry);
    print_range(out, "  ", n.volume, "", true);
    return 0;
  }
  return info_dicom(path, out);
}

}  // namespace vista
