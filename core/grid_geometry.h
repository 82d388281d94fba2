// Placement of a voxel grid in patient space (LPS, mm): dimensions, spacing, origin, direction.
#pragma once

#include <array>
#include <cstdint>
#include <glm/glm.hpp>
#include <string>

namespace vista {

// Voxel (i,j,k) has its centre at origin + direction * diag(spacing) * (i,j,k), as in DICOM.
struct GridGeometry {
  glm::ivec3 dims{0};
  glm::dvec3 spacing{1.0};
  glm::dvec3 origin{0.0};
  glm::dmat3 direction{1.0};  // columns are the patient-space directions of the i, j, k axes

  int64_t voxel_count() const { return int64_t(dims.x) * dims.y * dims.z; }

  // Maps continuous index space into patient space.
  glm::dmat4 T_patient_index() const;
  // Maps patient space into continuous index space.
  glm::dmat4 T_index_patient() const;

  glm::dvec3 patient_from_index(const glm::dvec3& ijk) const;
  // The centre of the voxel at a linear (x fastest) index.
  glm::dvec3 patient_from_linear(size_t linear) const {
    const size_t nx = size_t(dims.x), ny = size_t(dims.y);
    return patient_from_index(
        glm::dvec3(double(linear % nx), double(linear / nx % ny), double(linear / (nx * ny))));
  }
  glm::dvec3 index_from_patient(const glm::dvec3& p) const;

  // Axis-aligned patient-space bounds of the voxel-centre box [0, dims-1].
  std::array<glm::dvec3, 2> patient_bounds() const;

  // Throws InputError (with `where`) unless dims >= 2, spacing finite and > 0, direction
  // orthonormal-ish and invertible.
  void validate(const std::string& where) const;
};

}  // namespace vista
