// Measured water-tank data of one photon beam, as commissioning uses it.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace vista {

struct DepthDoseCurve {
  double field_mm = 0.0, ssd_mm = 0.0;    // square field side at the isocentre
  std::vector<double> depth_mm, percent;  // normalised to 100 at the maximum
};

struct Profile {
  double field_mm = 0.0, ssd_mm = 0.0, depth_mm = 0.0;
  bool along_jaws = true;                    // inplane (jaw, y) or crossplane (MLC travel, x)
  std::vector<double> position_mm, percent;  // in the plane at that depth; % of the axis value
};

struct MeasuredBeamData {
  std::string source;  // where it came from, for the machine file's provenance
  std::vector<DepthDoseCurve> depth_doses;
  std::vector<Profile> profiles;
  std::map<std::string, double> factors;  // the clinic's calibration and output factors
};

}  // namespace vista
