// Projecting the bricks that matter onto screen tiles, and a ray's tile lookup.
#include "render/entry_map.h"

#include <algorithm>
#include <cmath>

#include "core/rt/worker_pool.h"
#include "render/brick_grid.h"
#include "render/entry_pixel_lanes.h"

namespace vista {

namespace {
// Pixel rows are padded to a multiple of the widest SIMD vector of floats any target has.
constexpr int kRowAlign = 64;
int padded_width(int width) {
  return (width + kRowAlign - 1) / kRowAlign * kRowAlign;
}
}  // namespace

void EntryMap::reserve(const Camera& camera, const RenderVolume* pixels_of) {
  const size_t n =
      size_t((camera.width + kTile - 1) / kTile) * size_t((camera.height + kTile - 1) / kTile);
  if (t_.capacity() < n) t_.reserve(n);
  if (!pixels_of) return;
  const glm::ivec3 bricks = pixels_of->bricks().bricks;
  const size_t n_bricks = size_t(bricks.x) * size_t(bricks.y) * size_t(bricks.z);
  if (boxes_.capacity() < n_bricks) boxes_.reserve(n_bricks);
  const size_t p = size_t(padded_width(camera.width)) * size_t(camera.height);
  for (std::vector<float>* v : {&inv_[0], &inv_[1], &inv_[2], &length_, &near_, &far_})
    if (v->size() < p) v->resize(p);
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
  if (pixels_) {
    reserve(camera, &grid);
    stride_ = padded_width(camera.width);
    boxes_.clear();
    // Pixel centre (px, py)'s ray leaves the eye along P0 + px Px + py Py (Camera::ray, before
    // it is made unit).
    const glm::dvec3 P0 =
        camera.forward * camera.focal + camera.right * camera.left + camera.up * camera.top;
    const glm::dvec3 Px = camera.right * ((camera.right_edge - camera.left) / camera.width);
    const glm::dvec3 Py = -camera.up * ((camera.top - camera.bottom) / camera.height);
    const glm::dmat3 to_index(grid.T_index_patient());
    const glm::dvec3 I0 = to_index * P0, Ix = to_index * Px, Iy = to_index * Py;
    for (int a = 0; a < 3; ++a) {
      rays_.base[a] = float(I0[a]);
      rays_.per_x[a] = float(Ix[a]);
      rays_.per_y[a] = float(Iy[a]);
      rays_.pbase[a] = float(P0[a]);
      rays_.pper_x[a] = float(Px[a]);
      rays_.pper_y[a] = float(Py[a]);
    }
  }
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
  // Widened by a fiftieth of a cell, a hundred times more than a ray's float rounding moves it
  // over a metre: a ray the per-pixel lanes find missing the box misses the cells in it.
  constexpr double kWiden = 0.02;
  const glm::dvec3 lo = glm::dvec3(glm::min(first + box.lo, cells)) - kWiden;
  const glm::dvec3 hi = glm::dvec3(glm::min(first + box.hi + 1, cells)) + kWiden;
  // The box's corners, in patient space and in the camera's frame, as one corner and its three
  // edges: each corner is then sums, not a matrix product and a projection.
  const glm::dmat3 L(T_patient_index_);
  const glm::dvec3 base(T_patient_index_ * glm::dvec4(lo, 1.0));
  const glm::dvec3 edge[3] = {L[0] * (hi.x - lo.x), L[1] * (hi.y - lo.y), L[2] * (hi.z - lo.z)};
  auto in_camera = [&](const glm::dvec3& v) {
    return glm::dvec3(glm::dot(v, camera_.right), glm::dot(v, camera_.up),
                      glm::dot(v, camera_.forward));
  };
  const glm::dvec3 c0 = in_camera(base - camera_.eye);
  const glm::dvec3 cedge[3] = {in_camera(edge[0]), in_camera(edge[1]), in_camera(edge[2])};
  const glm::dvec3 centre = base + 0.5 * (edge[0] + edge[1] + edge[2]);
  double radius = 0.0;
  glm::dvec2 p_lo(INFINITY), p_hi(-INFINITY);
  const double to_x = camera_.width / (camera_.right_edge - camera_.left);
  const double to_y = camera_.height / (camera_.top - camera_.bottom);
  for (int q = 0; q < 8; ++q) {
    glm::dvec3 corner = base, c = c0;
    for (int a = 0; a < 3; ++a)
      if (q & (1 << a)) corner += edge[a], c += cedge[a];
    radius = std::max(radius, glm::length(corner - centre));
    // A corner at or behind the eye: this brick's projection is unbounded.
    if (!(c.z > 1e-9)) return false;
    const double f = camera_.focal / c.z;
    const glm::dvec2 px((c.x * f - camera_.left) * to_x, (camera_.top - c.y * f) * to_y);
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
  if (pixels_) {
    PixelBox pb;
    for (int a = 0; a < 3; ++a) {
      pb.lo[a] = float(lo[a] - eye_index_[a]);
      pb.hi[a] = float(hi[a] - eye_index_[a]);
    }
    // Pixel x's centre is x + 0.5: a pixel of slack either side for the projection's rounding.
    pb.x0 = std::max(0, int(std::floor(p_lo.x - 1.0)));
    pb.y0 = std::max(0, int(std::floor(p_lo.y - 1.0)));
    pb.x1 = std::min(camera_.width - 1, int(std::floor(p_hi.x + 1.0)));
    pb.y1 = std::min(camera_.height - 1, int(std::floor(p_hi.y + 1.0)));
    if (pb.x0 <= pb.x1 && pb.y0 <= pb.y1) boxes_.push_back(pb);
  }
  return true;
}

void EntryMap::build_pixels_part(int part, int parts) {
  if (!has_pixels()) return;
  const int h = camera_.height;
  const Slice rows = slice_of(h, part, parts);
  const int y0 = rows.begin, y1 = rows.end;
  for (int y = y0; y < y1; ++y) {
    const size_t row = pixel_index(0, y);
    pixel_ray_inverses(rays_, 0, y, stride_, &inv_[0][row], &inv_[1][row], &inv_[2][row],
                       &length_[row]);
    std::fill_n(&near_[row], stride_, INFINITY);
    std::fill_n(&far_[row], stride_, -INFINITY);
  }
  for (const PixelBox& b : boxes_) {
    const int ya = std::max(b.y0, y0), yb = std::min(b.y1, y1 - 1);
    if (ya <= yb)
      pixel_box_spans(inv_[0].data(), inv_[1].data(), inv_[2].data(), size_t(stride_), b.lo, b.hi,
                      b.x0, b.x1, ya, yb, near_.data(), far_.data());
  }
  // From the line's parameter to patient mm, with margins (a relative 1e-5, and 1e-3 mm) far
  // beyond the float rounding of the lanes (a few 1e-7 relative).
  for (size_t i = pixel_index(0, y0), end = pixel_index(0, y1); i < end; ++i) {
    near_[i] = std::max(0.0f, near_[i] * length_[i] * (1.0f - 1e-5f) - 1e-3f);
    far_[i] = far_[i] * length_[i] * (1.0f + 1e-5f) + 1e-3f;
  }
}

bool EntryMap::centre_pixel(const Ray& ray, int* x, int* y) const {
  if (!has_pixels() || ray.origin != camera_.eye) return false;
  const double fx = ray.pixel.x - 0.5, fy = ray.pixel.y - 0.5;
  if (!(fx >= 0.0 && fy >= 0.0 && fx < camera_.width && fy < camera_.height)) return false;
  *x = int(fx);
  *y = int(fy);
  return double(*x) == fx && double(*y) == fy;
}

double EntryMap::exit(const Ray& ray) const {
  int x, y;
  return centre_pixel(ray, &x, &y) ? double(far_[pixel_index(x, y)]) : INFINITY;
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
  const double tile = t_[size_t(y) * size_t(tiles_x_) + size_t(x)];
  int cx, cy;
  return centre_pixel(ray, &cx, &cy) ? std::max(tile, double(near_[pixel_index(cx, cy)])) : tile;
}

}  // namespace vista
