// Projecting the bricks that matter onto screen tiles, and a ray's tile lookup.
#include "render/entry_map.h"

#include <algorithm>
#include <cmath>

#include "render/brick_grid.h"

namespace vista {

void EntryMap::reserve(const Camera& camera) {
  const size_t n =
      size_t((camera.width + kTile - 1) / kTile) * size_t((camera.height + kTile - 1) / kTile);
  if (t_.capacity() < n) t_.reserve(n);
}

bool EntryMap::begin(const RenderVolume& grid, const Camera& camera) {
  enabled_ = false;
  if (camera.projection != Camera::Projection::perspective) return false;
  // The eye inside the box: rays start in the volume, where a surface at the eye is solved.
  const glm::dvec3 e(grid.T_index_patient() * glm::dvec4(camera.eye, 1.0));
  const glm::dvec3 top(grid.geometry().dims - 1);
  if (glm::all(glm::greaterThanEqual(e, glm::dvec3(-1.0))) &&
      glm::all(glm::lessThanEqual(e, top + 1.0)))
    return false;
  camera_ = camera;
  T_patient_index_ = grid.geometry().T_patient_index();  // once, not per brick
  eye_index_ = e;
  const glm::dmat3 A(T_patient_index_);
  orthogonal_ = true;
  for (int i = 0; i < 3; ++i)
    for (int j = i + 1; j < 3; ++j)
      orthogonal_ = orthogonal_ &&
                    std::abs(glm::dot(A[i], A[j])) <= 1e-12 * glm::length(A[i]) * glm::length(A[j]);
  tiles_x_ = (camera.width + kTile - 1) / kTile;
  tiles_y_ = (camera.height + kTile - 1) / kTile;
  t_.assign(size_t(tiles_x_) * size_t(tiles_y_), INFINITY);
  enabled_ = true;
  return true;
}

bool cell_mask_box(const uint64_t* words, BrickCellBox* box) {
  static_assert(kBrickCells == 8, "one word per z slice of a brick's cells");
  uint64_t rows = 0;
  int z0 = -1, z1 = -1;
  for (int z = 0; z < 8; ++z)
    if (words[z]) {
      if (z0 < 0) z0 = z;
      z1 = z;
      rows |= words[z];
    }
  if (z0 < 0) return false;
  uint8_t columns = 0;
  int y0 = -1, y1 = -1;
  for (int y = 0; y < 8; ++y)
    if (const uint8_t row = uint8_t(rows >> (8 * y))) {
      if (y0 < 0) y0 = y;
      y1 = y;
      columns |= row;
    }
  box->lo = {__builtin_ctz(columns), y0, z0};
  box->hi = {31 - __builtin_clz(columns), y1, z1};
  return true;
}

bool EntryMap::add_brick(const RenderVolume& grid, const glm::ivec3& brick,
                         const BrickCellBox& box) {
  const GridGeometry& g = grid.geometry();
  const glm::ivec3 cells = g.dims - 1;
  const glm::ivec3 first = brick * kBrickCells;
  const glm::dvec3 lo(glm::min(first + box.lo, cells)), hi(glm::min(first + box.hi + 1, cells));
  glm::dvec3 corner[8], centre(0.0);
  for (int q = 0; q < 8; ++q) {
    const glm::dvec3 ijk((q & 1) ? hi.x : lo.x, (q & 2) ? hi.y : lo.y, (q & 4) ? hi.z : lo.z);
    corner[q] = glm::dvec3(T_patient_index_ * glm::dvec4(ijk, 1.0));
    centre += corner[q] * 0.125;
  }
  double radius = 0.0;
  glm::dvec2 p_lo(INFINITY), p_hi(-INFINITY);
  for (const glm::dvec3& c : corner) {
    radius = std::max(radius, glm::length(c - centre));
    glm::dvec2 px;
    // A corner at or behind the eye: this brick's projection is unbounded.
    if (!camera_.project(c, &px)) return false;
    p_lo = glm::min(p_lo, px);
    p_hi = glm::max(p_hi, px);
  }
  // A ray meets the box no nearer than its point nearest the eye, or where the axes are not
  // orthogonal, its bounding sphere; the margin covers rounding.
  const double d = glm::length(centre - camera_.eye);
  const double nearest =
      orthogonal_ ? glm::length(glm::dvec3(T_patient_index_ *
                                           glm::dvec4(glm::clamp(eye_index_, lo, hi), 1.0)) -
                                camera_.eye)
                  : d - radius;
  const double t = std::max(0.0, nearest - 1e-6 * (d + radius) - 1e-3);
  // The box projects inside its corners' hull; a pixel of slack for rounding.
  const int x0 = std::max(0, int(std::floor((p_lo.x - 1.0) / kTile)));
  const int y0 = std::max(0, int(std::floor((p_lo.y - 1.0) / kTile)));
  const int x1 = std::min(tiles_x_ - 1, int(std::floor((p_hi.x + 1.0) / kTile)));
  const int y1 = std::min(tiles_y_ - 1, int(std::floor((p_hi.y + 1.0) / kTile)));
  for (int y = y0; y <= y1; ++y)
    for (int x = x0; x <= x1; ++x) {
      double& tile = t_[size_t(y) * size_t(tiles_x_) + size_t(x)];
      tile = std::min(tile, t);
    }
  return true;
}

double EntryMap::entry(const Ray& ray) const {
  // Bounds hold for rays from the eye the map was built for.
  if (!enabled_ || ray.origin != camera_.eye) return 0.0;
  // The camera's rays carry their pixel; any other is projected back (within a pixel of it,
  // the slack every brick's tiles were given).
  glm::dvec2 px = ray.pixel;
  if (!std::isfinite(px.x) || !std::isfinite(px.y))
    if (!camera_.project(ray.origin + ray.direction, &px)) return 0.0;
  // Outside the image no brick was recorded: unknown.
  if (!(px.x >= 0.0 && px.y >= 0.0 && px.x < camera_.width && px.y < camera_.height)) return 0.0;
  const int x = std::min(tiles_x_ - 1, int(px.x) / kTile);
  const int y = std::min(tiles_y_ - 1, int(px.y) / kTile);
  return t_[size_t(y) * size_t(tiles_x_) + size_t(x)];
}

}  // namespace vista
