// Planar contours (RT Structure Set style) filled into a label volume by the even-odd rule.
#pragma once

#include <glm/glm.hpp>
#include <vector>

#include "render/volume.h"

namespace vista {

struct ContourRasterReport {
  enum class Problem { none, outside_grid, partly_outside, not_on_slices, degenerate };
  std::vector<Problem> contours;  // one per input contour
  int slices_filled = 0;
  size_t voxels = 0;  // voxels whose bit was set
};

// Sets `bit` in every voxel of `labels` whose centre lies inside the structure. Contours are
// grouped into planes (those within a hundredth of a slice of each other); within one plane
// every contour toggles inside and outside (even-odd), so holes and islands need no
// orientation. Each grid slice takes the nearest plane whose slab covers it: a plane stands
// for the half-gaps to its neighbouring planes, so contours drawn every few slices fill the
// slices between them, and contours off the slice planes still land. Contours must lie in
// planes parallel to the grid's slices; others are reported and left out.
ContourRasterReport rasterise_contours(const std::vector<std::vector<glm::dvec3>>& contours,
                                       int bit, LabelVolume& labels);

// The volume (mm^3) the contours enclose, computed from the polygons themselves: per plane the
// even-odd area (a contour inside an odd number of others is a hole), times the plane's slab
// (half the gaps to its neighbouring planes, an end plane as thick on its open side; a lone
// plane is `lone_thickness_mm` thick). Planes are found along `normal`. Independent of any
// grid, so it checks a rasterisation and serves where no image grid exists.
double contour_volume_mm3(const std::vector<std::vector<glm::dvec3>>& contours,
                          const glm::dvec3& normal, double lone_thickness_mm);

}  // namespace vista
