// Validation of loaded volumes and construction of the renderer's float copies.
#include "render/volume.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "render/trilinear.h"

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

RenderVolume::RenderVolume(const ScalarVolume& source) : geometry_(source.geometry) {
  voxels_.resize(source.size());
  std::visit([&](const auto& v) { std::copy(v.begin(), v.end(), voxels_.begin()); }, source.voxels);
  init();
}

RenderVolume::RenderVolume(const GridGeometry& geometry, std::vector<float> voxels)
    : geometry_(geometry), voxels_(std::move(voxels)) {
  init();
}

void RenderVolume::init() {
  T_index_patient_ = geometry_.T_index_patient();
  gradient_to_patient_ = glm::transpose(glm::dmat3(T_index_patient_));
  stride_y_ = geometry_.dims.x;
  stride_z_ = int64_t(geometry_.dims.x) * geometry_.dims.y;
  for (int c = 0; c < 8; ++c)
    corner_offset_[c] = (c & 1) + ((c >> 1) & 1) * stride_y_ + ((c >> 2) & 1) * stride_z_;
  if (!voxels_.empty()) {
    auto [lo, hi] = std::minmax_element(voxels_.begin(), voxels_.end());
    min_ = *lo;
    max_ = *hi;
    bricks_ = BrickGrid::build(voxels_.data(), geometry_.dims);
    build_bricked();
  }
}

void RenderVolume::build_bricked() {
  const glm::ivec3 nb = bricks_.bricks;
  bricked_.assign(size_t(nb.x) * nb.y * nb.z * size_t(kApron2 * kApron), 0.0f);
  for (int bz = 0; bz < nb.z; ++bz)
    for (int c = 0; c < kApron; ++c) fill_bricked_plane(bz, c);
}

void RenderVolume::fill_bricked_plane(int bz, int c) {
  const glm::ivec3 nb = bricks_.bricks, d = geometry_.dims;
  // Past the volume's last voxel (partial bricks) the apron repeats it; no cell reads it.
  const int k = std::min(bz * kBrickCells + c, d.z - 1);
  for (int by = 0; by < nb.y; ++by)
    for (int bx = 0; bx < nb.x; ++bx) {
      float* out = bricked_.data() + brick_base(bx, by, bz) + size_t(c) * kApron2;
      for (int b = 0; b < kApron; ++b)
        for (int a = 0; a < kApron; ++a)
          out[a + b * kApron] = at(std::min(bx * kBrickCells + a, d.x - 1),
                                   std::min(by * kBrickCells + b, d.y - 1), k);
    }
}

void RenderVolume::write_slices(int k0, int count, const float* slices) {
  const glm::ivec3 d = geometry_.dims;
  k0 = std::clamp(k0, 0, d.z);
  count = std::clamp(count, 0, d.z - k0);
  if (count == 0 || voxels_.empty()) return;
  std::copy(slices, slices + size_t(count) * size_t(stride_z_), voxels_.begin() + k0 * stride_z_);
  const int k_hi = k0 + count - 1;
  bricks_.update_slices(voxels_.data(), d, k0, k_hi);
  for (int bz = std::max(0, (k0 - 1) / kBrickCells);
       bz < bricks_.bricks.z && bz * kBrickCells <= k_hi; ++bz)
    for (int c = 0; c < kApron; ++c) {
      const int k = std::min(bz * kBrickCells + c, d.z - 1);
      if (k >= k0 && k <= k_hi) fill_bricked_plane(bz, c);
    }
  min_ = *std::min_element(bricks_.lo.begin(), bricks_.lo.end());
  max_ = *std::max_element(bricks_.hi.begin(), bricks_.hi.end());
}

void RenderVolume::write_bricks(std::span<const uint32_t> bricks, const float* source) {
  if (voxels_.empty()) return;
  const glm::ivec3 d = geometry_.dims, nb = bricks_.bricks;
  for (const uint32_t b : bricks) {
    if (size_t(b) >= bricks_.lo.size()) continue;
    const glm::ivec3 bc(int(b % uint32_t(nb.x)), int(b / uint32_t(nb.x) % uint32_t(nb.y)),
                        int(b / uint32_t(nb.x * nb.y)));
    const glm::ivec3 lo = bc * kBrickCells, hi = glm::min(lo + kBrickCells, d - 1);
    for (int k = lo.z; k <= hi.z; ++k)
      for (int j = lo.y; j <= hi.y; ++j) {
        const int64_t o = offset(lo.x, j, k);
        std::copy(source + o, source + o + (hi.x - lo.x + 1), voxels_.begin() + o);
      }
    bricks_.update_brick(voxels_.data(), d, b);
    // The brick's apron block, as fill_bricked_plane lays it out.
    float* out = bricked_.data() + brick_base(bc.x, bc.y, bc.z);
    for (int c = 0; c < kApron; ++c)
      for (int bb = 0; bb < kApron; ++bb)
        for (int a = 0; a < kApron; ++a)
          out[size_t(c) * kApron2 + size_t(bb) * kApron + size_t(a)] =
              at(std::min(lo.x + a, d.x - 1), std::min(lo.y + bb, d.y - 1),
                 std::min(lo.z + c, d.z - 1));
  }
  min_ = *std::min_element(bricks_.lo.begin(), bricks_.lo.end());
  max_ = *std::max_element(bricks_.hi.begin(), bricks_.hi.end());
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
