// Bounding box of the transformed clip-rectangle corners, rounded up to whole voxels.
#include "recon/output_extent.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.h"

namespace vista::recon {

GridGeometry output_extent(std::span<const glm::dmat4> T_reference_image, const FrameMask& mask,
                           const glm::dvec3& spacing, int64_t max_voxels) {
  if (T_reference_image.empty())
    throw InputError("reconstruction", "no frame with a valid ImageToReference transform");
  for (int a = 0; a < 3; ++a)
    if (!(spacing[a] > 0) || !std::isfinite(spacing[a]))
      throw InputError("OutputSpacing", "spacing must be finite and positive");
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  const glm::dvec2 c0 = mask.clip_min(), c1 = mask.clip_max();
  const glm::dvec2 corners[4] = {{c0.x, c0.y}, {c0.x, c1.y}, {c1.x, c0.y}, {c1.x, c1.y}};
  for (size_t f = 0; f < T_reference_image.size(); ++f)
    for (const glm::dvec2& c : corners) {
      const glm::dvec3 p(T_reference_image[f] * glm::dvec4(c, 0.0, 1.0));
      if (!std::isfinite(p.x + p.y + p.z))
        throw InputError("frame " + std::to_string(f), "ImageToReference is not finite");
      lo = glm::min(lo, p);
      hi = glm::max(hi, p);
    }
  GridGeometry g;
  g.origin = lo;
  g.spacing = spacing;
  int64_t n = 1;
  for (int a = 0; a < 3; ++a) {
    const double cells = std::ceil((hi[a] - lo[a]) / spacing[a]);
    if (cells + 1 > double(max_voxels))
      throw InputError("reconstruction", "output grid too large along axis " + std::to_string(a));
    // At least two voxels: a single frame's plane still makes a grid the renderer can walk.
    g.dims[a] = std::max(int(cells) + 1, 2);
    n *= g.dims[a];
  }
  if (n > max_voxels)
    throw InputError("reconstruction",
                     "output grid " + std::to_string(g.dims.x) + " x " + std::to_string(g.dims.y) +
                         " x " + std::to_string(g.dims.z) + " exceeds " +
                         std::to_string(max_voxels) + " voxels; use a coarser spacing");
  return g;
}

}  // namespace vista::recon
