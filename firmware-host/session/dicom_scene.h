// DICOM studies as scenes: the CT with its structures, RT Dose and RT Plan beams.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "io/dicom/dicom_study.h"
#include "io/scene_description.h"
#include "render/render_scene.h"
#include "render/volume.h"

namespace vista {

using DicomProgress = std::function<void(const std::string&)>;

// A scene file's text for a DICOM study with nothing else said: translucent skin and opaque
// bone, every structure, dose isosurfaces at 95 % and 50 % of the maximum, an axial cut plane
// through the isocentre (or the volume's centre) with isocontours, beam outlines, and a camera
// looking from the patient's anterior left.
std::string default_dicom_scene_text(const DicomStudy& study, const std::filesystem::path& path);

// Rasterises every ROI of the study's structure sets that share the image series' frame of
// reference onto `labels` (on that series' grid), appending one style per ROI (its colour;
// the patient outline hidden, as the skin surface shows it). Contours that stray off the
// grid are reported through `say`, naming the file and item.
void add_dicom_structures(const DicomStudy& study, LabelVolume& labels,
                          std::vector<StructureStyle>& styles, const DicomProgress& say);

// The beams of the study's plans at their first control point, named and coloured.
std::vector<BeamDescription> dicom_beams(const DicomStudy& study, const DicomProgress& say);

// The study's RT Dose (the first sharing the series' frame of reference) and its unit.
ScalarVolume dicom_dose(const DicomStudy& study, bool resample_uneven, std::string* unit,
                        const std::string& where, const DicomProgress& say);

}  // namespace vista
