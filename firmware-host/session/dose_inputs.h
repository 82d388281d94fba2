// What the dose engine computes on: a CT (a DICOM series, a scene's anatomy or the built-in
// demo) and weighted beams (an RT Plan's, a scene's, or a standard three-field arrangement).
#pragma once

#include <string>
#include <vector>

#include "core/beam_geometry.h"
#include "core/photon_beam_parameters.h"
#include "render/volume.h"

namespace vista {

struct WeightedBeam {
  Beam beam;
  double mu = 0;
};

struct DoseInputs {
  ScalarVolume ct;  // Hounsfield units
  std::vector<WeightedBeam> beams;
  std::string description;  // for progress lines
};

struct DoseInputRequest {
  std::string ct, plan, scene;  // ct (+ plan), or a scene; none: the built-in demo scene
  // Plans: one part per control-point segment (the delivered dose); false: each beam at its
  // first control point (a steerable arrangement for the interactive engine).
  bool every_control_point = true;
};

// Throws InputError naming the file for anything missing or inconsistent.
DoseInputs load_dose_inputs(const DoseInputRequest& request);

// A grid over the CT's extent at `spacing_mm`, in the CT's orientation.
GridGeometry dose_grid_over(const GridGeometry& ct, double spacing_mm);
// The commissioned Elekta 6 MV machine file in the source tree.
std::string default_machine_path();
// The machine files given (one per energy), or the default when none is.
std::vector<PhotonBeamParameters> read_machines(const std::vector<std::string>& paths);
// Three 10 x 10 cm fields (AP, left and right lateral) at the CT's centre, 100 MU each.
std::vector<WeightedBeam> three_field_plan(const GridGeometry& ct);

}  // namespace vista
