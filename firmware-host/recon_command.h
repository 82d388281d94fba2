// `vista recon`: reconstructs a recorded PLUS sweep offline with a PLUS device-set
// configuration's calibration and VolumeReconstruction settings, to a MetaImage.
#pragma once

#include <optional>
#include <string>

namespace vista {

struct ReconCommand {
  std::string sequence, config, output = "reconstruction.mha";
  std::optional<double> spacing_mm;        // isotropic; overrides OutputSpacing
  std::string interpolation, compounding;  // empty: the configuration's
  double temporal_offset_ms = 0.0;
  bool estimate_lag = false;  // temporal calibration from the sweep (a flat target) first
  std::string fill;   // "" or "config": the configuration's; "none"; or one kernel by name
  int fill_size = 3;  // that kernel's cube edge (stick: its length limit)
  int threads = 1;
  bool float_output = false;
  bool weights = false;  // also write the weight volume beside the output
  bool quiet = false;
};

int run_recon(const ReconCommand& c);

}  // namespace vista
