// Named coordinate frames joined by transforms (PLUS's transform repository in small): any
// chain of given transforms and their inverses, e.g. ImageToReference from ImageToProbe,
// ProbeToTracker and ReferenceToTracker. Configuration-time and offline use (it allocates).
#pragma once

#include <glm/mat4x4.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace vista::recon {

class TransformGraph {
 public:
  // Sets (or replaces) the transform mapping `from` coordinates into `to`.
  void set(std::string_view from, std::string_view to, const glm::dmat4& m, bool valid = true);
  // from -> to along the shortest chain; false when the frames are not connected. `valid` is
  // false when any transform on the chain is. Inverses are general 4x4 inverses, so scales and
  // shears in calibrations are honoured.
  bool resolve(std::string_view from, std::string_view to, glm::dmat4* out, bool* valid) const;

 private:
  struct Edge {
    std::string from, to;
    glm::dmat4 m;
    bool valid;
  };
  std::vector<Edge> edges_;
};

}  // namespace vista::recon
