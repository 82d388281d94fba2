// A scene's [ultrasound]: the recording or device, the PLUS configuration's calibration and
// reconstruction settings, and the grid, resolved once at load time for the live stage (or
// for a whole-sweep reconstruction when the scene is rendered as a still).
#pragma once

#include <memory>
#include <vector>

#include "io/plus_config.h"
#include "io/plus_sequence.h"
#include "io/scene_description.h"
#include "recon/hole_filler.h"
#include "recon/slice_paster.h"
#include "render/volume.h"

namespace vista {

struct UltrasoundSetup {
  UltrasoundDescription description;
  std::shared_ptr<const PlusSequence> sequence;  // the recording (sequence source)
  PlusConfig config;
  glm::dmat4 image_to_probe{1.0};  // the calibration, exactly as configured
  recon::ClipRectangle clip;
  recon::FanSector fan;
  recon::Interpolation interpolation = recon::Interpolation::linear;
  recon::Compounding compounding = recon::Compounding::mean;
  std::vector<recon::HoleFillingStep> hole_filling;
  GridGeometry grid;  // in the reference frame
  // The grid placed in patient space by T_patient_reference (what the renderer walks).
  GridGeometry patient_grid() const;
};

// Reads the configuration (and the recording); the grid is the description's, or the extent
// the recording's sweep implies. InputError names the scene field or the file at fault.
UltrasoundSetup prepare_ultrasound(const UltrasoundDescription& d);

// The whole recorded sweep reconstructed at once (a still picture of the scene).
std::unique_ptr<RenderVolume> reconstruct_ultrasound(const UltrasoundSetup& s);

// The first part of a PLUS tool name ("ProbeToTracker" -> "Probe").
std::string tool_frame(const std::string& tool);

}  // namespace vista
