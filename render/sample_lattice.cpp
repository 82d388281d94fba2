// Lattice sizing and the nearest-sample lookup used by line compositing.
#include "render/sample_lattice.h"

#include <algorithm>

namespace vista {

int lattice_extent(int pixels, int spacing) {
  const int squares = std::max(1, (pixels - 1 + spacing - 1) / spacing);
  return squares * spacing + 1;
}

void SampleLattice::reset(int image_width, int image_height, int start_spacing) {
  image_width_ = image_width;
  image_height_ = image_height;
  start_spacing_ = start_spacing;
  points_x_ = lattice_extent(image_width, start_spacing);
  points_y_ = lattice_extent(image_height, start_spacing);
  const size_t n = size_t(points_x_) * size_t(points_y_);
  if (points_.size() < n) {
    points_.resize(n);
    states_.resize(n);
  }
  if (knots_size_ < n) {
    knots_.reset(new VisibilityKnots[n]);  // default-initialised: no page is touched yet
    knots_size_ = n;
  }
}

glm::ivec2 SampleLattice::nearest(int x, int y, int spacing) const {
  const int half = (spacing - 1) / 2;  // a pixel half way between two samples takes the lower
  const int lx = std::min((x + half) / spacing * spacing, points_x_ - 1);
  const int ly = std::min((y + half) / spacing * spacing, points_y_ - 1);
  return {lx, ly};
}

}  // namespace vista
