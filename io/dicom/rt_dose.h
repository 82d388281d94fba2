// DICOM RT Dose: the multi-frame dose grid placed in patient space, in Gy.
#pragma once

#include <string>
#include <vector>

#include "core/scalar_volume.h"
#include "io/dicom/image_series.h"

namespace vista {

class DicomFile;

struct RtDose {
  std::string sop_instance_uid, frame_of_reference_uid;
  std::string referenced_plan_uid;  // ReferencedRTPlanSequence, when given
  std::string units;                // "GY" or "RELATIVE"
  std::string dose_type;            // PHYSICAL, EFFECTIVE, ERROR
  std::string summation_type;       // PLAN, BEAM, FRACTION, ...
  double grid_scaling = 1.0;
  bool uneven = false;  // GridFrameOffsetVector steps differ: resampled
  std::vector<std::string> notes;
  ScalarVolume dose;  // float values: stored value times DoseGridScaling
};

// Reads an RT Dose object: frames placed by ImagePositionPatient, ImageOrientationPatient and
// GridFrameOffsetVector (relative to the first frame, or absolute along the normal when its
// first value is not 0), scaled by DoseGridScaling. InputError names the file and attribute.
RtDose read_rt_dose(const DicomFile& file, UnevenSpacing uneven = UnevenSpacing::refuse);

}  // namespace vista
