// Patient/index transforms of a voxel grid and the checks that keep them invertible.
#include "core/grid_geometry.h"

#include <cmath>
#include <string>

#include "core/error.h"

namespace vista {

glm::dmat4 GridGeometry::T_patient_index() const {
  glm::dmat3 m = direction;
  for (int c = 0; c < 3; ++c) m[c] *= spacing[c];
  glm::dmat4 t(m);
  t[3] = glm::dvec4(origin, 1.0);
  return t;
}

glm::dmat4 GridGeometry::T_index_patient() const {
  return glm::inverse(T_patient_index());
}

glm::dvec3 GridGeometry::patient_from_index(const glm::dvec3& ijk) const {
  return glm::dvec3(T_patient_index() * glm::dvec4(ijk, 1.0));
}

glm::dvec3 GridGeometry::index_from_patient(const glm::dvec3& p) const {
  return glm::dvec3(T_index_patient() * glm::dvec4(p, 1.0));
}

std::array<glm::dvec3, 2> GridGeometry::patient_bounds() const {
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  for (int c = 0; c < 8; ++c) {
    glm::dvec3 ijk((c & 1) ? dims.x - 1 : 0, (c & 2) ? dims.y - 1 : 0, (c & 4) ? dims.z - 1 : 0);
    glm::dvec3 p = patient_from_index(ijk);
    lo = glm::min(lo, p);
    hi = glm::max(hi, p);
  }
  return {lo, hi};
}

void GridGeometry::validate(const std::string& where) const {
  for (int a = 0; a < 3; ++a) {
    if (dims[a] < 2)
      throw InputError(where, "grid dimension " + std::to_string(a) + " is " +
                                  std::to_string(dims[a]) + "; at least 2 voxels are needed");
    if (!std::isfinite(spacing[a]) || spacing[a] <= 0.0)
      throw InputError(where, "grid spacing " + std::to_string(a) + " is " +
                                  std::to_string(spacing[a]) + "; it must be finite and > 0");
    if (!std::isfinite(origin[a])) throw InputError(where, "grid origin is not finite");
  }
  for (int c = 0; c < 3; ++c) {
    double len = glm::length(direction[c]);
    if (!std::isfinite(len) || std::abs(len - 1.0) > 1e-3)
      throw InputError(where, "direction column " + std::to_string(c) + " is not a unit vector");
  }
  // Near-singular directions would make index_from_patient amplify rounding without bound.
  double det = glm::determinant(direction);
  if (std::abs(det) < 0.5)
    throw InputError(where, "direction cosines are nearly degenerate (|det| = " +
                                std::to_string(std::abs(det)) + ")");
}

}  // namespace vista
