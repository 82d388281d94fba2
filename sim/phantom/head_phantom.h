// A synthetic head-and-neck patient: CT numbers and labelled organs from analytic shapes.
#pragma once

#include <string>
#include <vector>

#include "core/scalar_volume.h"
#include "render/render_scene.h"

namespace vista {

struct Phantom {
  ScalarVolume ct;  // u16 CT numbers: Hounsfield units + 1024
  LabelVolume labels;
  std::vector<StructureStyle> structures;  // index = label bit
  glm::dvec3 tumour_centre{0.0};
};

// A head centred on the patient origin (LPS, mm): skin, skull, brain, eyes, spinal cord and
// a tumour near the right ear (as in the VISTAnet paper's Fig. 3). Tissue boundaries carry
// partial-volume values so isosurfaces are smooth. spacing_mm sets the grid resolution.
Phantom make_head_phantom(double spacing_mm = 2.0);

// CT number (HU + 1024) of tissue types used by the phantom, for scenes' isovalues.
inline constexpr double kCtAir = 24, kCtSoftTissue = 1064, kCtBone = 2224;

}  // namespace vista
