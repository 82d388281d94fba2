// Validation of loaded volumes, so that nothing malformed reaches the renderer or the dose.
#include "core/scalar_volume.h"

#include <cmath>

#include "core/error.h"

namespace vista {

size_t ScalarVolume::size() const {
  return std::visit([](const auto& v) { return v.size(); }, voxels);
}

float ScalarVolume::at(int64_t linear_index) const {
  return std::visit([&](const auto& v) { return static_cast<float>(v[linear_index]); }, voxels);
}

void ScalarVolume::validate(const std::string& where) const {
  geometry.validate(where);
  if (int64_t(size()) != geometry.voxel_count())
    throw InputError(where, "volume holds " + std::to_string(size()) + " voxels but its grid " +
                                "needs " + std::to_string(geometry.voxel_count()));
  if (const auto* f = std::get_if<std::vector<float>>(&voxels)) {
    for (size_t n = 0; n < f->size(); ++n) {
      if (!std::isfinite((*f)[n])) {
        const int64_t nx = geometry.dims.x, nxy = nx * geometry.dims.y;
        const int64_t k = int64_t(n) / nxy, j = (int64_t(n) % nxy) / nx, i = int64_t(n) % nx;
        throw InputError(where, "voxel (" + std::to_string(i) + ", " + std::to_string(j) + ", " +
                                    std::to_string(k) + ") is " + std::to_string((*f)[n]) +
                                    "; voxels must be finite");
      }
    }
  }
}

void LabelVolume::validate(const std::string& where) const {
  geometry.validate(where);
  if (int64_t(bits.size()) != geometry.voxel_count())
    throw InputError(where, "label volume size does not match its grid");
}

}  // namespace vista
