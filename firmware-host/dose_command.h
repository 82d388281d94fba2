// `vista dose`: the dose of a DICOM RT Plan on a DICOM CT series (or of a scene's beams),
// computed offline by the dose engine and written as a MetaImage in patient coordinates.
#pragma once

#include <string>
#include <vector>

namespace vista {

struct DoseCommand {
  std::string ct, plan, scene;        // ct + plan, or a scene
  std::vector<std::string> machines;  // one per energy (default: the commissioned Elekta 6 MV)
  std::string output = "dose.mha";
  double spacing_mm = 3.0;
  bool every_control_point = true;  // false: each beam at its first control point only
  int threads = 0;
};

int run_dose(const DoseCommand& c);

}  // namespace vista
