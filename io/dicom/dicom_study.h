// A directory of DICOM files sorted into image series and RT objects, with their links checked.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/dicom/image_series.h"
#include "io/dicom/rt_plan.h"
#include "io/dicom/rt_structure_set.h"

namespace vista {

struct RtDoseFile {
  std::filesystem::path path;
  std::string sop_instance_uid, frame_of_reference_uid, referenced_plan_uid;
  std::string units, summation_type;
  int columns = 0, rows = 0, frames = 0;
};

struct DicomStudy {
  std::filesystem::path root;
  std::vector<ImageSeries> series;  // headers only, each sorted and placed
  std::vector<std::pair<std::filesystem::path, RtStructureSet>> structure_sets;
  std::vector<std::pair<std::filesystem::path, RtPlan>> plans;
  std::vector<RtDoseFile> doses;      // headers; read the grid with read_rt_dose
  std::vector<std::string> skipped;   // files that are not DICOM or could not be read, and why
  std::vector<std::string> problems;  // broken links between objects (not shown together)
  std::vector<std::string> notes;     // what else a user should know (several series, ...)

  // The image series the RT objects belong to: the one asked for, else the one the structure
  // set was drawn on, else the one with most slices. Empty when there is none.
  std::string primary_uid;
  const ImageSeries* primary_series() const;
};

struct StudyOptions {
  UnevenSpacing uneven = UnevenSpacing::refuse;
  std::string series_uid;  // pick this series as primary (several in one directory)
};

using ScanProgress = std::function<void(const std::string&)>;

// Reads every file under `path` (a directory, searched recursively, or one file) without
// pixel data. Unreadable files are listed in `skipped`, not fatal; a series that cannot be
// arranged is an InputError naming why. Objects whose frame of reference or references do not
// match the primary series are listed in `problems`.
DicomStudy scan_dicom(const std::filesystem::path& path, const StudyOptions& options = {},
                      const ScanProgress& progress = {});

}  // namespace vista
