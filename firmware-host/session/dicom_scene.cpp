// DICOM study to scene: default styling, structure rasterisation, plan beams and RT Dose.
#include "firmware-host/session/dicom_scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>

#include "core/error.h"
#include "io/dicom/dicom_item.h"
#include "io/dicom/rt_dose.h"
#include "render/contour_raster.h"

namespace vista {
namespace {

std::string toml_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string vec(const glm::dvec3& v) {
  char b[96];
  std::snprintf(b, sizeof b, "[%.3f, %.3f, %.3f]", v.x, v.y, v.z);
  return b;
}

bool same_frame(const DicomStudy& study, const std::string& uid) {
  const ImageSeries* s = study.primary_series();
  return s && uid == s->frame_of_reference_uid;
}

// The patient's outline: marked EXTERNAL, or named so by planning systems that do not mark it.
bool is_outline(const Roi& roi) {
  if (roi.interpreted_type == "EXTERNAL") return true;
  std::string n;
  for (char c : roi.name) n += char(std::tolower(static_cast<unsigned char>(c)));
  return n == "body" || n == "external" || n == "outline" || n == "skin" || n == "patient";
}

}  // namespace

std::string default_dicom_scene_text(const DicomStudy& study, const std::filesystem::path& path) {
  const ImageSeries* series = study.primary_series();
  if (!series) throw InputError(path.string(), "holds no image series to show");
  const auto bounds = series->geometry.patient_bounds();
  const glm::dvec3 centre = 0.5 * (bounds[0] + bounds[1]);
  const double radius = 0.5 * glm::length(bounds[1] - bounds[0]);
  glm::dvec3 focus = centre;
  for (const auto& [p, plan] : study.plans)
    if (same_frame(study, plan.frame_of_reference_uid) && !plan.beams.empty() &&
        !plan.beams[0].control_points.empty()) {
      focus = plan.beams[0].control_points[0].isocentre;
      break;
    }
  bool dose = false;
  for (const RtDoseFile& d : study.doses)
    dose = dose || same_frame(study, d.frame_of_reference_uid);
  const bool ct = series->modality == "CT";

  std::string t;
  t += "title = " + toml_string("DICOM: " + path.filename().string()) + "\n";
  t += "mode = \"isosurface\"\nbackground = [0.02, 0.02, 0.06]\n\n[anatomy]\nsource = \"dicom\"\n";
  t += "path = " + toml_string(std::filesystem::absolute(path).string()) + "\n";
  t += "series = " + toml_string(series->series_uid) + "\nuneven_spacing = \"resample\"\n";
  // Skin at the air/tissue boundary and bone, in Hounsfield units.
  t += "[[anatomy.surface]]\nvalue = " + std::string(ct ? "-500" : "100") +
       "\ncolor = [0.95, 0.78, 0.66]\nopacity = 0.25\n";
  if (ct) t += "[[anatomy.surface]]\nvalue = 250\ncolor = [0.96, 0.94, 0.88]\nopacity = 1.0\n";
  if (dose) {
    t += "\n[dose]\nsource = \"dicom\"\nrelative = true\n";
    t += "[[dose.surface]]\nvalue = 0.95\ncolor = [1.0, 0.3, 0.1]\nopacity = 0.55\n";
    t += "[[dose.surface]]\nvalue = 0.5\ncolor = [0.3, 0.9, 0.3]\nopacity = 0.2\n";
  }
  t += "\n[cut_plane]\npoint = " + vec(focus) + "\nnormal = [0.0, 0.0, 1.0]\n";
  t += "window = 400\nlevel = 40\ncut_away = true\nopacity = 0.85\n";
  if (dose) t += "contours = [0.95, 0.8, 0.5, 0.3]\n";
  // From the patient's anterior left, a little above: LPS has +y posterior, +z superior.
  const glm::dvec3 eye = focus + glm::normalize(glm::dvec3(0.55, -1.0, 0.65)) * (2.4 * radius);
  t += "\n[camera]\neye = " + vec(eye) + "\ntarget = " + vec(focus) +
       "\nup = [0.0, 0.0, 1.0]\nfov_deg = 30\n";
  t += "\n[[light]]\ndirection = [0.3, -0.5, 1.0]\nintensity = 0.9\n";
  t += "[[light]]\ndirection = [-0.6, 0.2, 1.0]\nintensity = 0.35\n";
  return t;
}

void add_dicom_structures(const DicomStudy& study, LabelVolume& labels,
                          std::vector<StructureStyle>& styles, const DicomProgress& say) {
  for (const auto& [path, ss] : study.structure_sets) {
    if (!same_frame(study, ss.frame_of_reference_uid)) {
      say("structures: " + path.filename().string() + " not shown (frame of reference differs)");
      continue;
    }
    for (const Roi& roi : ss.rois) {
      std::vector<std::vector<glm::dvec3>> contours;
      std::vector<const RoiContour*> from;
      for (const RoiContour& c : roi.contours)
        if (c.type == RoiContour::Type::closed_planar) {
          contours.push_back(c.points);
          from.push_back(&c);
        }
      if (contours.empty()) continue;
      if (styles.size() >= size_t(kMaxStructures)) {
        say("structures: more than 32; '" + roi.name + "' and later ones not shown");
        return;
      }
      const int bit = int(styles.size());
      say("structures: rasterising " + roi.name + " (" + std::to_string(contours.size()) +
          " contours)");
      const ContourRasterReport rep = rasterise_contours(contours, bit, labels);
      int outside = 0, partly = 0, skipped = 0;
      for (size_t k = 0; k < rep.contours.size(); ++k) {
        using P = ContourRasterReport::Problem;
        if (rep.contours[k] == P::outside_grid) ++outside;
        if (rep.contours[k] == P::partly_outside) ++partly;
        if (rep.contours[k] == P::degenerate || rep.contours[k] == P::not_on_slices) ++skipped;
        if (rep.contours[k] != P::none && outside + partly + skipped == 1)
          say("structures: " + from[k]->where + " (" + roi.name + ") " +
              (rep.contours[k] == P::outside_grid     ? "lies outside the image grid"
               : rep.contours[k] == P::partly_outside ? "extends past the image grid (clipped)"
                                                      : "is degenerate or not on the slices"));
      }
      if (outside + partly + skipped > 1)
        say("structures: " + roi.name + ": " + std::to_string(outside) + " contours outside, " +
            std::to_string(partly) + " clipped, " + std::to_string(skipped) + " unusable");
      StructureStyle style;
      style.name = roi.name;
      style.color = roi.has_color ? roi.color : glm::vec3(1.0f, 0.3f, 0.3f);
      style.opacity = 0.6f;
      style.visible = !is_outline(roi);
      styles.push_back(style);
    }
  }
}

std::vector<BeamDescription> dicom_beams(const DicomStudy& study, const DicomProgress& say) {
  static const glm::vec3 palette[6] = {{1.0f, 1.0f, 0.3f}, {0.3f, 1.0f, 1.0f}, {1.0f, 0.5f, 1.0f},
                                       {0.5f, 1.0f, 0.4f}, {1.0f, 0.6f, 0.2f}, {0.6f, 0.7f, 1.0f}};
  std::vector<BeamDescription> out;
  for (const auto& [path, plan] : study.plans) {
    if (!plan.frame_of_reference_uid.empty() && !same_frame(study, plan.frame_of_reference_uid)) {
      say("beams: " + path.filename().string() + " not shown (frame of reference differs)");
      continue;
    }
    say("beams: " + std::to_string(plan.beams.size()) + " from " + path.filename().string() +
        (plan.label.empty() ? "" : " (" + plan.label + ")"));
    for (const RtBeam& b : plan.beams) {
      try {
        BeamDescription d;
        d.beam = beam_at(b, 0);
        d.color = palette[out.size() % 6];
        out.push_back(d);
      } catch (const InputError& e) {
        say(std::string("beams: ") + e.what() + "; not shown");
      }
    }
  }
  return out;
}

ScalarVolume dicom_dose(const DicomStudy& study, bool resample_uneven, std::string* unit,
                        const std::string& where, const DicomProgress& say) {
  for (const RtDoseFile& d : study.doses) {
    if (!same_frame(study, d.frame_of_reference_uid)) continue;
    say("dose: reading " + d.path.filename().string());
    RtDose dose = read_rt_dose(DicomFile::open(d.path),
                               resample_uneven ? UnevenSpacing::resample : UnevenSpacing::refuse);
    for (const std::string& n : dose.notes) say("dose: " + n);
    *unit = dose.units == "GY" ? "Gy" : "(relative)";
    return std::move(dose.dose);
  }
  throw InputError(where, "the DICOM study has no RT Dose in the image series' frame of reference");
}

}  // namespace vista
