// How far a ray travels before it can meet anatomy that may change its pixel: a lower bound per
// screen tile from the projections of the bricks that matter, so rays start at their first
// brick instead of stepping through the empty space in front of it.
#pragma once

#include <cstdint>
#include <vector>

#include "render/camera.h"
#include "render/volume.h"

namespace vista {

class EntryMap {
 public:
  static constexpr int kTile = 4;  // pixels a side

  // For this camera, over the grid's bricks for which matters(b) holds. Perspective views from
  // outside the grid's box only: for others (orthographic, an eye inside the box, a brick
  // that matters reaching behind the eye) every bound is 0. Allocates only when the number of
  // tiles grows.
  template <class Matters>
  void build(const RenderVolume& grid, const Camera& camera, Matters&& matters);
  void disable() { enabled_ = false; }
  // Makes room for this camera's tiles without building, so that a later build for an image
  // of this size allocates nothing: frames that go without bounds (coarse moving ones) call
  // it, so the first still frame after start-up does not allocate on the render thread.
  void reserve(const Camera& camera);
  bool enabled() const { return enabled_; }

  // No brick that matters lies closer than this along the ray (patient mm from its origin):
  // 0 when unknown, INFINITY when the ray meets none. The ray is one of the camera's.
  double entry(const Ray& ray) const;

 private:
  // Starts a build; false when bounds cannot be had for this camera and grid.
  bool begin(const RenderVolume& grid, const Camera& camera);
  // Lowers the tiles that brick b's projection may cover to its distance bound; false when
  // the brick reaches behind the eye.
  bool add_brick(const RenderVolume& grid, const glm::ivec3& brick);

  bool enabled_ = false;
  Camera camera_;
  glm::dmat4 T_patient_index_{1.0};
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<double> t_;  // per tile, row-major
};

template <class Matters>
void EntryMap::build(const RenderVolume& grid, const Camera& camera, Matters&& matters) {
  if (!begin(grid, camera)) return;
  const glm::ivec3 n = grid.bricks().bricks;
  size_t b = 0;
  for (int z = 0; z < n.z; ++z)
    for (int y = 0; y < n.y; ++y)
      for (int x = 0; x < n.x; ++x, ++b)
        if (matters(b) && !add_brick(grid, {x, y, z})) {
          enabled_ = false;
          return;
        }
}

}  // namespace vista
