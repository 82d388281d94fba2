// How far a ray travels before it can meet anatomy that may change its pixel: a lower bound per
// screen tile from the projections of the bricks that matter, so rays start at their first
// brick instead of stepping through the empty space in front of it; and, for the rays through
// pixel centres, where each enters its first box of cells that matter and leaves its last.
#pragma once

#include <algorithm>
#include <cstdint>
#include <type_traits>
#include <vector>

#include "render/camera.h"
#include "render/entry_pixel_lanes.h"
#include "render/volume.h"

namespace vista {

// The cells of a brick that matter, as a box of brick-local cell indices (inclusive).
struct BrickCellBox {
  glm::ivec3 lo{0}, hi{kBrickCells - 1};
};

// The smallest box holding the set bits of a brick's cell mask (bit x + 8 y + 64 z, eight
// words, CellMasks::cell_bit); false when no bit is set.
bool cell_mask_box(const uint64_t* words, BrickCellBox* box);

class EntryMap {
 public:
  static constexpr int kTile = 4;  // pixels a side

  // For this camera, over the grid's bricks for which matters(b) holds, or matters(b, &box),
  // which may narrow the box of the brick's cells that matter (a surface's crossings in a
  // corner of its brick bound the rays from there, not from the brick's nearest face).
  // Perspective views from outside the grid's box only: for others (orthographic, an eye
  // inside the box, a brick that matters reaching behind the eye) every bound is 0. Allocates
  // only when the number of tiles grows.
  // With `pixels`, the boxes are kept too, and build_pixels_part(p, n) must then be called for
  // every p in [0, n) (on any threads, before any ray is looked up) to test each pixel centre's
  // ray against them: a slab test in SIMD lanes, exact but for margins far beyond its float
  // rounding. A frame that casts most of its pixels repays it (a millisecond on CThead).
  template <class Matters>
  void build(const RenderVolume& grid, const Camera& camera, Matters&& matters,
             bool pixels = false);
  void build_pixels_part(int part, int parts);
  // Whether this build has per-pixel bounds (build_pixels_part to be called).
  bool has_pixels() const { return enabled_ && pixels_; }
  void disable() { enabled_ = false; }
  // Makes room for this camera's tiles (and with `pixels_of`, its per-pixel bounds over that
  // grid's bricks) without building, so that a later build for an image of this size allocates
  // nothing: frames that go without bounds (coarse moving ones) call it, so the first still
  // frame after start-up does not allocate on the render thread.
  void reserve(const Camera& camera, const RenderVolume* pixels_of = nullptr);
  bool enabled() const { return enabled_; }

  // No brick that matters lies closer than this along the ray (patient mm from its origin):
  // 0 when unknown, INFINITY when the ray meets none. The ray is one of the camera's.
  double entry(const Ray& ray) const;
  // The same for the camera's ray through the centre of pixel (x, y) of its image, with x and
  // y inside it, looked up without the ray.
  double pixel_entry(int x, int y) const {
    if (!enabled_) return 0.0;
    const double tile = tile_entry(x, y);
    return pixels_ ? std::max(tile, double(near_[pixel_index(x, y)])) : tile;
  }
  // The bound of the tile holding pixel (x, y) alone (no pixel's ray beyond it meets a brick
  // that matters: INFINITY for all when it is), looked up once for the tile's pixels of a row.
  double tile_entry(int x, int y) const {
    if (!enabled_) return 0.0;
    return t_[size_t(std::min(tiles_y_ - 1, y / kTile)) * size_t(tiles_x_) +
              size_t(std::min(tiles_x_ - 1, x / kTile))];
  }
  // Both bounds of the camera's ray through the centre of pixel (x, y), inside the image,
  // looked up without the ray: entry() and exit() of that ray.
  void pixel_span(int x, int y, double* entry, double* exit) const {
    pixel_span_in_tile(x, y, tile_entry(x, y), entry, exit);
  }
  // The same for a pixel whose tile's bound (tile_entry) the caller has looked up already.
  void pixel_span_in_tile(int x, int y, double tile, double* entry, double* exit) const {
    if (!enabled_) {
      *entry = 0.0;
      *exit = INFINITY;
    } else if (!pixels_) {
      *entry = tile;
      *exit = INFINITY;
    } else {
      const size_t i = pixel_index(x, y);
      *entry = std::max(tile, double(near_[i]));
      *exit = double(far_[i]);
    }
  }
  // Beyond this no brick that matters lies along the ray (patient mm from its origin): known
  // for the rays through pixel centres of a build with pixels, INFINITY for others.
  double exit(const Ray& ray) const;

 private:
  // Starts a build; false when bounds cannot be had for this camera and grid.
  bool begin(const RenderVolume& grid, const Camera& camera);
  // Lowers the tiles that the projection of the brick's cells in `box` may cover to their
  // distance bound; false when they reach behind the eye.
  bool add_brick(const RenderVolume& grid, const glm::ivec3& brick, const BrickCellBox& box);
  // The pixel (x, y) whose centre the ray was made through, if it is one of the camera's rays
  // through a pixel centre.
  bool centre_pixel(const Ray& ray, int* x, int* y) const;
  size_t pixel_index(int x, int y) const { return size_t(y) * size_t(stride_) + size_t(x); }

  bool enabled_ = false;
  Camera camera_;
  glm::dmat4 T_patient_index_{1.0};
  // The grid's axes are orthogonal in patient space (any spacing, rotated or flipped): a box's
  // nearest point to the eye is then the eye clamped to it in index space.
  bool orthogonal_ = false;
  glm::dvec3 eye_index_{0.0};
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<double> t_;  // per tile, row-major

  // A box of cells that matter, widened, relative to the eye in index space, and the pixels its
  // projection may cover.
  struct PixelBox {
    float lo[3], hi[3];
    int x0, y0, x1, y1;
  };
  bool pixels_ = false;
  PixelRays rays_{};
  int stride_ = 0;  // floats per pixel row: the width rounded up to whole SIMD vectors
  std::vector<PixelBox> boxes_;
  // Per pixel: the ray's line from the eye in index space (1 / u per axis, |u| in patient mm),
  // then where it enters the first box and leaves the last (patient mm).
  std::vector<float> inv_[3], length_, near_, far_;
};

template <class Matters>
void EntryMap::build(const RenderVolume& grid, const Camera& camera, Matters&& matters,
                     bool pixels) {
  pixels_ = pixels;
  if (!begin(grid, camera)) return;
  const glm::ivec3 n = grid.bricks().bricks;
  size_t b = 0;
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x, ++b) {
        BrickCellBox box;
        bool m;
        if constexpr (std::is_invocable_v<Matters&, size_t, BrickCellBox*>)
          m = matters(b, &box);
        else
          m = matters(b);
        if (m && !add_brick(grid, {x, y, z}, box)) {
          enabled_ = false;
          return;
        }
      }
}

}  // namespace vista
