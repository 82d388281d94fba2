// The lattice of ray samples behind a frame: one slot per pixel position, of which a frame
// fills those at multiples of its sampling spacing.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/pixel_result.h"

namespace vista {

enum class PointState : uint8_t { empty, sampled, filled };

// The lattice reaches past the image's last pixel to the next multiple of the start spacing,
// so every coarse square is whole and the resampling filters have samples on both sides.
class SampleLattice {
 public:
  // Allocates only when the size grows; contents are left as they are.
  void reset(int image_width, int image_height, int start_spacing);

  int image_width() const { return image_width_; }
  int image_height() const { return image_height_; }
  int points_x() const { return points_x_; }  // lattice positions 0 .. points_x - 1
  int points_y() const { return points_y_; }
  int start_spacing() const { return start_spacing_; }

  PixelResult& at(int x, int y) { return points_[index(x, y)]; }
  const PixelResult& at(int x, int y) const { return points_[index(x, y)]; }
  // The point's knots: at(x, y).knot_count of them are its own.
  VisibilityKnots& knots(int x, int y) { return knots_[index(x, y)]; }
  const VisibilityKnots& knots(int x, int y) const { return knots_[index(x, y)]; }
  PointState& state(int x, int y) { return states_[index(x, y)]; }
  PointState state(int x, int y) const { return states_[index(x, y)]; }

  // The valued lattice point nearest pixel (x, y) at the given spacing, as (x, y) for at()
  // and knots(): whose visibility a line drawn at that pixel is tested against.
  glm::ivec2 nearest(int x, int y, int spacing) const;

 private:
  size_t index(int x, int y) const { return size_t(y) * size_t(points_x_) + size_t(x); }
  int image_width_ = 0, image_height_ = 0, points_x_ = 0, points_y_ = 0, start_spacing_ = 1;
  std::vector<PixelResult> points_;
  // Left unwritten until a ray records knots, so a frame of opaque surfaces touches only the
  // knots of the pixels it hit (a vector would write all 26 MB of a 640 x 512 lattice's).
  std::unique_ptr<VisibilityKnots[]> knots_;
  size_t knots_size_ = 0;
  std::vector<PointState> states_;
};

// Smallest lattice extent covering `pixels` positions with whole squares of `spacing`.
int lattice_extent(int pixels, int spacing);

}  // namespace vista
