// Construction of the renderer's bricked copies of volumes, and their sampling.
#include "render/volume.h"

#include <algorithm>
#include <cmath>
#include <type_traits>

#include "core/error.h"
#include "core/rt/worker_pool.h"
#include "render/simd_minmax.h"
#include "render/trilinear.h"

namespace vista {

RenderVolume::RenderVolume(const ScalarVolume& source) : geometry_(source.geometry) {
  u16_ = source.type() != VoxelType::f32;
  std::visit(
      [&](const auto& v) {
        const size_t sy = size_t(geometry_.dims.x), sz = sy * size_t(geometry_.dims.y);
        init([&](int i, int j, int k) {
          return float(v[size_t(i) + size_t(j) * sy + size_t(k) * sz]);
        });
      },
      source.voxels);
}

RenderVolume::RenderVolume(const GridGeometry& geometry, std::span<const float> voxels)
    : geometry_(geometry) {
  if (!voxels.empty() && int64_t(voxels.size()) != geometry_.voxel_count())
    throw InputError("render volume", std::to_string(voxels.size()) + " voxels for a grid of " +
                                          std::to_string(geometry_.voxel_count()));
  if (voxels.empty()) {
    init(nullptr);
    return;
  }
  const size_t sy = size_t(geometry_.dims.x), sz = sy * size_t(geometry_.dims.y);
  init([&](int i, int j, int k) { return voxels[size_t(i) + size_t(j) * sy + size_t(k) * sz]; });
}

template <class Voxel>
void RenderVolume::init(Voxel&& voxel) {
  T_index_patient_ = geometry_.T_index_patient();
  gradient_to_patient_ = glm::transpose(glm::dmat3(T_index_patient_));
  stride_y_ = geometry_.dims.x;
  stride_z_ = int64_t(geometry_.dims.x) * geometry_.dims.y;
  if constexpr (!std::is_same_v<std::decay_t<Voxel>, std::nullptr_t>) {
    if (geometry_.voxel_count() <= 0) return;
    const glm::ivec3 d = geometry_.dims;
    bricks_.bricks = (d - 1 + kBrickCells - 1) / kBrickCells;
    const glm::ivec3 nb = bricks_.bricks;
    const size_t n = size_t(nb.x) * nb.y * nb.z;
    bricks_.lo.assign(n, 0.0f);
    bricks_.hi.assign(n, 0.0f);
    if (holds_u16())
      bricked16_.resize(n * size_t(kApron2 * kApron));
    else
      bricked_.resize(n * size_t(kApron2 * kApron));
    // Brick layers are independent: on every hardware thread for a large grid (a CT), on
    // this one for a small one (a dose, where starting threads would cost more).
    auto layer = [&](int bz) {
      for (int c = 0; c < kApron; ++c) fill_bricked_plane(bz, c, voxel);
      const size_t per_layer = size_t(nb.x) * size_t(nb.y);
      for (size_t b = size_t(bz) * per_layer; b < size_t(bz + 1) * per_layer; ++b) update_range(b);
    };
    if (geometry_.voxel_count() >= (int64_t(1) << 22)) {
      WorkerPool pool;
      parallel_for(pool, nb.z, layer);
    } else {
      for (int bz = 0; bz < nb.z; ++bz) layer(bz);
    }
    update_min_max();
  }
}

std::vector<float> RenderVolume::linear() const {
  std::vector<float> out(size_t(std::max<int64_t>(0, geometry_.voxel_count())));
  if (bricks_.lo.empty()) return out;
  const glm::ivec3 d = geometry_.dims;
  for (int k = 0; k < d.z; ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) out[size_t(offset(i, j, k))] = at(i, j, k);
  return out;
}

void RenderVolume::put(size_t index, float v) {
  if (holds_u16())
    bricked16_[index] = uint16_t(v);  // a u8 or u16 source's value: exact
  else
    bricked_[index] = v;
}

void RenderVolume::refuse_writes_to_u16() const {
  if (holds_u16())
    throw InputError("render volume",
                     "voxel writes go to float volumes (a dose, a reconstruction), not to a "
                     "16-bit one loaded from a u8 or u16 grid");
}

void RenderVolume::update_range(size_t b) {
  // A block holds exactly the voxels its brick's cells read (the apron of a partial brick
  // repeats the last one), so its range is the brick's.
  const size_t n = size_t(kApron2 * kApron), first = b * n;
  if (holds_u16()) {
    const uint16_t* p = bricked16_.data() + first;
    uint16_t lo = p[0], hi = p[0];
    for (size_t i = 1; i < n; ++i) lo = std::min(lo, p[i]), hi = std::max(hi, p[i]);
    bricks_.lo[b] = float(lo);
    bricks_.hi[b] = float(hi);
  } else {
    minmax_run(bricked_.data() + first, n, &bricks_.lo[b], &bricks_.hi[b]);
  }
}

void RenderVolume::update_min_max() {
  min_ = *std::min_element(bricks_.lo.begin(), bricks_.lo.end());
  max_ = *std::max_element(bricks_.hi.begin(), bricks_.hi.end());
}

template <class Voxel>
void RenderVolume::fill_bricked_plane(int bz, int c, Voxel&& voxel) {
  const glm::ivec3 nb = bricks_.bricks, d = geometry_.dims;
  // Past the volume's last voxel (partial bricks) the apron repeats it; no cell reads it.
  const int k = std::min(bz * kBrickCells + c, d.z - 1);
  for (int by = 0; by < nb.y; ++by)
    for (int bx = 0; bx < nb.x; ++bx) {
      const size_t out = brick_base(bx, by, bz) + size_t(c) * kApron2;
      for (int b = 0; b < kApron; ++b)
        for (int a = 0; a < kApron; ++a)
          put(out + size_t(a + b * kApron), voxel(std::min(bx * kBrickCells + a, d.x - 1),
                                                  std::min(by * kBrickCells + b, d.y - 1), k));
    }
}

template <class Voxel>
void RenderVolume::fill_brick(size_t b, Voxel&& voxel) {
  const glm::ivec3 d = geometry_.dims, nb = bricks_.bricks;
  const glm::ivec3 bc(int(b % size_t(nb.x)), int(b / size_t(nb.x) % size_t(nb.y)),
                      int(b / (size_t(nb.x) * size_t(nb.y))));
  const glm::ivec3 lo = bc * kBrickCells;
  const size_t out = brick_base(bc.x, bc.y, bc.z);
  for (int c = 0; c < kApron; ++c)
    for (int bb = 0; bb < kApron; ++bb)
      for (int a = 0; a < kApron; ++a)
        put(out + size_t(c) * kApron2 + size_t(bb) * kApron + size_t(a),
            voxel(std::min(lo.x + a, d.x - 1), std::min(lo.y + bb, d.y - 1),
                  std::min(lo.z + c, d.z - 1)));
  update_range(b);
}

void RenderVolume::write_slices(int k0, int count, const float* slices) {
  const glm::ivec3 d = geometry_.dims;
  k0 = std::clamp(k0, 0, d.z);
  count = std::clamp(count, 0, d.z - k0);
  if (count == 0 || bricks_.lo.empty()) return;
  refuse_writes_to_u16();
  const int k_hi = k0 + count - 1;
  const size_t sy = size_t(d.x), sz = sy * size_t(d.y);
  auto voxel = [&](int i, int j, int k) {
    return slices[size_t(i) + size_t(j) * sy + size_t(k - k0) * sz];
  };
  // Brick layer bz reads slices bz*B .. bz*B + B: the planes among [k0, k_hi] are rewritten.
  const glm::ivec3 nb = bricks_.bricks;
  const int first = std::max(0, (k0 - 1) / kBrickCells);
  for (int bz = first; bz < nb.z && bz * kBrickCells <= k_hi; ++bz) {
    bool touched = false;
    for (int c = 0; c < kApron; ++c) {
      const int k = std::min(bz * kBrickCells + c, d.z - 1);
      if (k < k0 || k > k_hi) continue;
      fill_bricked_plane(bz, c, voxel);
      touched = true;
    }
    if (!touched) continue;
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx)
        update_range(size_t(bx) + size_t(nb.x) * (size_t(by) + size_t(nb.y) * size_t(bz)));
  }
  update_min_max();
}

void RenderVolume::write_bricks(std::span<const uint32_t> bricks, const float* source) {
  if (bricks_.lo.empty()) return;
  refuse_writes_to_u16();
  const size_t sy = size_t(geometry_.dims.x), sz = sy * size_t(geometry_.dims.y);
  auto voxel = [&](int i, int j, int k) {
    return source[size_t(i) + size_t(j) * sy + size_t(k) * sz];
  };
  for (const uint32_t b : bricks)
    if (size_t(b) < bricks_.lo.size()) fill_brick(b, voxel);
  update_min_max();
}

void RenderVolume::read_slices(int k0, int count, float* out) const {
  const glm::ivec3 d = geometry_.dims;
  for (int k = std::max(0, k0); k < std::min(d.z, k0 + count); ++k)
    for (int j = 0; j < d.y; ++j)
      for (int i = 0; i < d.x; ++i) *out++ = at(i, j, k);
}

void RenderVolume::copy_voxels_from(const RenderVolume& other) {
  if (other.geometry_.dims != geometry_.dims)
    throw InputError("render volume", "copying voxels between grids of different dims");
  bricked_ = other.bricked_;  // same sizes: no allocation
  bricked16_ = other.bricked16_;
  u16_ = other.u16_;
  bricks_.lo = other.bricks_.lo;
  bricks_.hi = other.bricks_.hi;
  min_ = other.min_;
  max_ = other.max_;
}

namespace {
// Splits a continuous index into a cell and local coordinates; false outside the box.
bool locate(const glm::ivec3& dims, const glm::dvec3& ijk, glm::ivec3* cell, glm::dvec3* local) {
  for (int a = 0; a < 3; ++a) {
    // A small tolerance keeps points on the box faces (up to rounding) inside.
    if (!(ijk[a] >= -1e-9 && ijk[a] <= dims[a] - 1 + 1e-9)) return false;
    int c = std::clamp(int(std::floor(ijk[a])), 0, dims[a] - 2);
    (*cell)[a] = c;
    (*local)[a] = std::clamp(ijk[a] - c, 0.0, 1.0);
  }
  return true;
}
}  // namespace

bool RenderVolume::corners_at(const glm::dvec3& p_patient, float corners[8],
                              glm::dvec3* local) const {
  glm::ivec3 cell;
  if (!locate(geometry_.dims, glm::dvec3(T_index_patient_ * glm::dvec4(p_patient, 1.0)), &cell,
              local))
    return false;
  cell_corners(cell.x, cell.y, cell.z, corners);
  return true;
}

bool RenderVolume::sample(const glm::dvec3& p_patient, float* value) const {
  float c[8];
  glm::dvec3 local;
  if (!corners_at(p_patient, c, &local)) return false;
  *value = float(trilinear(c, local));
  return true;
}

bool RenderVolume::sample_with_gradient(const glm::dvec3& p_patient, float* value,
                                        glm::dvec3* gradient) const {
  float c[8];
  glm::dvec3 local;
  if (!corners_at(p_patient, c, &local)) return false;
  *value = float(trilinear(c, local));
  *gradient = gradient_to_patient_ * trilinear_gradient(c, local);
  return true;
}

}  // namespace vista
