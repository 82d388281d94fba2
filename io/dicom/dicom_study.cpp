// Directory scanning: classification by modality, series grouping, and link checks.
#include "io/dicom/dicom_study.h"

#include <dcmtk/config/osconfig.h>  // must come first among DCMTK headers
#include <dcmtk/dcmdata/dctk.h>

#include <algorithm>
#include <map>

#include "core/error.h"
#include "io/dicom/dicom_item.h"

namespace vista {

const ImageSeries* DicomStudy::primary_series() const {
  for (const ImageSeries& s : series)
    if (s.series_uid == primary_uid) return &s;
  return nullptr;
}

DicomStudy scan_dicom(const std::filesystem::path& path, const StudyOptions& options,
                      const ScanProgress& progress) {
  namespace fs = std::filesystem;
  DicomStudy study;
  study.root = path;
  std::error_code ec;
  std::vector<fs::path> files;
  if (fs::is_directory(path, ec)) {
    for (auto it = fs::recursive_directory_iterator(
             path, fs::directory_options::skip_permission_denied, ec);
         it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (ec) break;
      if (it->is_regular_file(ec)) files.push_back(it->path());
    }
    if (ec) throw InputError(path.string(), "cannot list the directory: " + ec.message());
  } else if (fs::is_regular_file(path, ec)) {
    files.push_back(path);
  } else {
    throw InputError(path.string(), "no such file or directory");
  }
  std::sort(files.begin(), files.end());

  std::map<std::string, std::vector<ImageSliceHeader>> by_series;
  size_t done = 0;
  for (const fs::path& f : files) {
    if (progress && (++done % 50 == 0 || done == files.size()))
      progress("scanning " + std::to_string(done) + " / " + std::to_string(files.size()) +
               " files");
    try {
      const DicomFile file = DicomFile::open(f, true);
      const DicomItem d = file.dataset();
      const std::string modality = d.string(DCM_Modality).value_or("");
      if (modality == "RTSTRUCT") {
        study.structure_sets.emplace_back(f, read_rt_structure_set(file));
      } else if (modality == "RTPLAN") {
        study.plans.emplace_back(f, read_rt_plan(file));
      } else if (modality == "RTDOSE") {
        RtDoseFile r;
        r.path = f;
        r.sop_instance_uid = d.required_string(DCM_SOPInstanceUID);
        r.frame_of_reference_uid = d.required_string(DCM_FrameOfReferenceUID);
        for (const DicomItem& p : d.items(DCM_ReferencedRTPlanSequence))
          r.referenced_plan_uid = p.string(DCM_ReferencedSOPInstanceUID).value_or("");
        r.units = d.string(DCM_DoseUnits).value_or("");
        r.summation_type = d.string(DCM_DoseSummationType).value_or("");
        r.columns = int(d.number(DCM_Columns).value_or(0));
        r.rows = int(d.number(DCM_Rows).value_or(0));
        r.frames = int(d.number(DCM_NumberOfFrames).value_or(1));
        study.doses.push_back(r);
      } else if (d.has(DCM_ImagePositionPatient) || modality == "CT" || modality == "MR" ||
                 modality == "PT") {
        ImageSliceHeader h = read_image_header(file);
        by_series[h.series_uid].push_back(std::move(h));
      } else {
        study.skipped.push_back(f.string() + ": " + (modality.empty() ? "?" : modality) +
                                " object without image position: not used");
      }
    } catch (const InputError& e) {
      study.skipped.push_back(e.what());
    }
  }
  for (auto& [uid, headers] : by_series)
    study.series.push_back(arrange_series(std::move(headers), options.uneven));
  std::sort(
      study.series.begin(), study.series.end(),
      [](const ImageSeries& a, const ImageSeries& b) { return a.slices.size() > b.slices.size(); });

  // The primary series.
  if (!options.series_uid.empty()) {
    study.primary_uid = options.series_uid;
    if (!study.primary_series())
      throw InputError(path.string(), "no image series with UID " + options.series_uid);
  } else {
    for (const auto& [p, ss] : study.structure_sets)
      for (const ImageSeries& s : study.series)
        if (study.primary_uid.empty() && s.series_uid == ss.referenced_series_uid)
          study.primary_uid = s.series_uid;
    if (study.primary_uid.empty() && !study.series.empty())
      study.primary_uid = study.series.front().series_uid;
  }

  // Links: everything must share the primary series' frame of reference.
  const ImageSeries* primary = study.primary_series();
  const std::string frame = primary ? primary->frame_of_reference_uid : "";
  auto check_frame = [&](const fs::path& p, const std::string& kind, const std::string& uid) {
    if (!primary || uid == frame) return true;
    study.problems.push_back(p.filename().string() + ": " + kind + " frame of reference " + uid +
                             " is not the image series' " + frame + ": not shown with it");
    return false;
  };
  for (const auto& [p, ss] : study.structure_sets) {
    check_frame(p, "structure set", ss.frame_of_reference_uid);
    if (primary && !ss.referenced_series_uid.empty() &&
        ss.referenced_series_uid != primary->series_uid)
      study.problems.push_back(p.filename().string() + ": drawn on series " +
                               ss.referenced_series_uid + ", not the one shown (" +
                               primary->series_uid + ")");
  }
  for (const auto& [p, plan] : study.plans)
    if (!plan.frame_of_reference_uid.empty()) check_frame(p, "plan", plan.frame_of_reference_uid);
  for (const RtDoseFile& d : study.doses) {
    check_frame(d.path, "dose", d.frame_of_reference_uid);
    if (!d.referenced_plan_uid.empty() && !study.plans.empty()) {
      bool found = false;
      for (const auto& [p, plan] : study.plans)
        found = found || plan.sop_instance_uid == d.referenced_plan_uid;
      if (!found)
        study.problems.push_back(d.path.filename().string() + ": refers to plan " +
                                 d.referenced_plan_uid + ", which is not in this study");
    }
  }
  if (study.series.size() > 1) {
    std::string others;
    for (const ImageSeries& s : study.series)
      if (s.series_uid != study.primary_uid) others += " " + s.series_uid;
    study.notes.push_back("several image series; showing " + study.primary_uid +
                          " (others:" + others + ")");
  }
  return study;
}

}  // namespace vista
