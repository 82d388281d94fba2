// DICOM RT Plan: photon beams with complete control points, turned into beam geometry.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "core/beam_geometry.h"

namespace vista {

class DicomFile;

// One control point with every value filled in: DICOM states only what changes after the
// first, so later points inherit the rest from the point before.
struct RtControlPoint {
  int index = 0;
  double cumulative_meterset_weight = 0.0;
  double gantry_deg = 0.0, collimator_deg = 0.0, couch_deg = 0.0;
  std::string gantry_rotation;  // CW, CC or NONE
  glm::dvec3 isocentre{0.0};
  double energy_mv = 0.0;
  bool has_x_jaws = false, has_y_jaws = false;
  double x1_mm = 0.0, x2_mm = 0.0, y1_mm = 0.0, y2_mm = 0.0;
  LeafBank mlc;  // leaf positions with the beam's boundaries (pairs 0 when no MLC)
};

struct RtBeam {
  int number = 0;
  std::string name, description, machine;
  std::string beam_type;       // STATIC or DYNAMIC
  std::string radiation_type;  // PHOTON, ELECTRON, ...
  double sad_mm = 1000.0;
  std::vector<std::string> limiting_devices;  // X, Y, ASYMX, ASYMY, MLCX, MLCY as declared
  double final_cumulative_meterset_weight = 1.0;
  std::optional<double> meterset_mu;  // BeamMeterset from the fraction group
  std::string patient_position;       // from the patient set-up the beam refers to (HFS, ...)
  std::vector<RtControlPoint> control_points;
};

struct RtPlan {
  std::string sop_instance_uid, frame_of_reference_uid, label, name;
  std::string referenced_structure_set_uid;
  std::vector<RtBeam> beams;
  std::vector<std::string> notes;
};

// Reads every beam and control point; InputError names the file, item and attribute.
RtPlan read_rt_plan(const DicomFile& file);

// The beam's geometry at one control point, for the dose engine and the beam wireframe.
// Where the plan gives no X (or Y) jaws, the field is the MLC's open extent. Throws
// InputError for a patient position other than head-first supine (HFS), which the IEC
// 61217 mapping in core/beam_geometry assumes, or a control point out of range.
Beam beam_at(const RtBeam& beam, size_t control_point = 0);

}  // namespace vista
