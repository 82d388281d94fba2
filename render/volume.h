// The renderer's copies of voxel volumes in patient space, brick by brick.
#pragma once

#include <algorithm>
#include <cstdint>
#include <span>
#include <string>
#include <variant>
#include <vector>

#include "core/bulk_allocator.h"
#include "core/grid_geometry.h"
#include "core/scalar_volume.h"
#include "render/brick_grid.h"

namespace vista {

// The renderer's copy of a scalar grid: its voxels plus the transform from patient space into
// index space, held once, brick by brick, so one cell's eight corners are fixed offsets apart.
// No x-fastest copy is kept (it would be 4 more bytes a voxel), and a u8 or u16 grid stays 16
// bits a voxel (every such value is exact in float, so what the caster reads is the same).
class RenderVolume {
 public:
  RenderVolume() = default;
  explicit RenderVolume(const ScalarVolume& source);
  RenderVolume(const GridGeometry& geometry, std::span<const float> voxels);

  const GridGeometry& geometry() const { return geometry_; }
  const glm::dmat4& T_index_patient() const { return T_index_patient_; }
  // The x-fastest index of voxel (i, j, k), for grids laid out beside this one.
  int64_t offset(int i, int j, int k) const { return i + j * stride_y_ + k * stride_z_; }
  float at(int i, int j, int k) const {
    // A voxel on a brick face is in two blocks; the lower brick's apron holds the last one.
    const int bi = std::min(i / kBrickCells, bricks_.bricks.x - 1),
              bj = std::min(j / kBrickCells, bricks_.bricks.y - 1),
              bk = std::min(k / kBrickCells, bricks_.bricks.z - 1);
    return value(brick_base(bi, bj, bk) + size_t(i - bi * kBrickCells) +
                 size_t(j - bj * kBrickCells) * kApron + size_t(k - bk * kBrickCells) * kApron2);
  }
  // The block of brick (bx, by, bz): the (kBrickCells + 1)^3 voxels its cells read, x fastest
  // (past the last voxel of a partial brick, the last one repeated), as floats.
  void brick_block(int bx, int by, int bz, float* out) const {
    const size_t base = brick_base(bx, by, bz);
    constexpr size_t kBlockVoxels = size_t(kApron2 * kApron);
    if (holds_u16()) {  // one loop per type, so each converts or copies in SIMD lanes
      const uint16_t* p = bricked16_.data() + base;
      for (size_t n = 0; n < kBlockVoxels; ++n) out[n] = float(p[n]);
    } else {
      const float* p = bricked_.data() + base;
      for (size_t n = 0; n < kBlockVoxels; ++n) out[n] = p[n];
    }
  }
  // Whether the voxels are held as 16-bit whole numbers (a u8 or u16 source).
  bool holds_u16() const { return u16_; }
  // The bricked blocks as they lie, brick after brick ((8 + 1)^3 voxels each, x fastest), for
  // walks in SIMD lanes: uint16_t where holds_u16(), else float.
  const void* bricked_voxels() const {
    return holds_u16() ? static_cast<const void*>(bricked16_.data())
                       : static_cast<const void*>(bricked_.data());
  }
  size_t bricked_voxel_count() const { return holds_u16() ? bricked16_.size() : bricked_.size(); }
  // A brick's block is (kBrickCells + 1)^3 voxels, x fastest: its cells and the one-voxel apron
  // their corners need (1.4 times the memory, for locality in the ray caster). Corner c of a
  // cell lies kBrickCorner[c] voxels past the cell's first corner, cell_base.
  static constexpr int kApron = kBrickCells + 1, kApron2 = kApron * kApron;
  static constexpr int kBrickCorner[8] = {
      0, 1, kApron, kApron + 1, kApron2, kApron2 + 1, kApron2 + kApron, kApron2 + kApron + 1};
  // Where cell (i, j, k)'s first corner lies in bricked_voxels().
  size_t cell_base(int i, int j, int k) const {
    // Cells are never negative: as unsigned, the divisions and remainders by 8 are shifts and
    // masks, without the rounding fix-ups signed ones carry.
    constexpr unsigned kSide = kBrickCells;
    const unsigned u = unsigned(i), v = unsigned(j), w = unsigned(k);
    return brick_base(int(u / kSide), int(v / kSide), int(w / kSide)) + size_t(u % kSide) +
           size_t(v % kSide) * kApron + size_t(w % kSide) * kApron2;
  }
  // The voxels x-fastest, for the few that need them so (tests, other software).
  std::vector<float> linear() const;
  // Corner c of cell (i,j,k): bit 0 of c steps in i, bit 1 in j, bit 2 in k. Read from the
  // bricked copy, where a cell's eight corners share one 9^3 block: a ray's corner loads stay
  // within a few kilobytes per brick instead of striding across slices (cache misses).
  void cell_corners(int i, int j, int k, float out[8]) const {
    const size_t base = cell_base(i, j, k);
    if (holds_u16()) {
      const uint16_t* p = bricked16_.data() + base;
      for (int c = 0; c < 8; ++c) out[c] = float(p[kBrickCorner[c]]);
    } else {
      const float* p = bricked_.data() + base;
      for (int c = 0; c < 8; ++c) out[c] = p[kBrickCorner[c]];
    }
  }
  // The largest of cell (i, j, k)'s corners in a 16-bit volume (holds_u16()), compared as
  // whole numbers: a MIP walk's test of a cell against its maximum so far, without converting
  // eight corners to float.
  uint16_t cell_max_u16(int i, int j, int k) const {
    return block_cell_max_u16(bricked16_.data() + cell_base(i, j, k), 0, 0, 0);
  }
  // The same for a walk inside one brick, which finds the brick's block (brick_block16) once:
  // the cell at place (x, y, z) in the brick.
  const uint16_t* brick_block16(const glm::ivec3& brick) const {
    return bricked16_.data() + brick_base(brick.x, brick.y, brick.z);
  }
  static uint16_t block_cell_max_u16(const uint16_t* block, int x, int y, int z) {
    const uint16_t* p = block + x + y * kApron + z * kApron2;
    uint16_t hi = p[0];
    for (int c = 1; c < 8; ++c) hi = std::max(hi, p[kBrickCorner[c]]);
    return hi;
  }
  float min_value() const { return min_; }
  // Value range per brick, rebuilt whenever the voxels are (re)set.
  const BrickGrid& bricks() const { return bricks_; }
  float max_value() const { return max_; }

  // Overwrites slices [k0, k0 + count) from x-fastest `slices` and refreshes what reads them
  // (value ranges of the touched bricks, the bricked copy, min and max) without allocating:
  // a dose arriving slice by slice over the link. Writes are for float volumes (a dose, an
  // ultrasound reconstruction): a 16-bit volume refuses them (InputError).
  void write_slices(int k0, int count, const float* slices);
  // Overwrites every voxel the listed bricks read (BrickGrid indices; brick b reads voxels
  // [b*B, b*B + B] per axis) from the x-fastest grid `source` of the same dims, and refreshes
  // those bricks' value ranges and bricked copies, and min and max, without allocating. The
  // caller lists every brick that reads a changed voxel (a freehand reconstruction's bricks).
  void write_bricks(std::span<const uint32_t> bricks, const float* source);
  // Slices [k0, k0 + count) x-fastest into `out`, without allocating.
  void read_slices(int k0, int count, float* out) const;
  // Every voxel from a volume on the same dims, without allocating.
  void copy_voxels_from(const RenderVolume& other);

  // Trilinear value at a patient-space point; false outside the voxel-centre box.
  bool sample(const glm::dvec3& p_patient, float* value) const;
  // Trilinear value and its patient-space gradient; false outside.
  bool sample_with_gradient(const glm::dvec3& p_patient, float* value, glm::dvec3* gradient) const;

 private:
  // Lays out the bricks from voxel(i, j, k) and sets the ranges.
  template <class Voxel>
  void init(Voxel&& voxel);
  // The corners of the cell holding a patient-space point and the point's local coordinates.
  bool corners_at(const glm::dvec3& p_patient, float corners[8], glm::dvec3* local) const;

  GridGeometry geometry_;
  glm::dmat4 T_index_patient_{1.0};
  glm::dmat3 gradient_to_patient_{1.0};  // inverse transpose of the index->patient linear part
  int64_t stride_y_ = 0, stride_z_ = 0;
  float min_ = 0, max_ = 0;
  BrickGrid bricks_;
  // The voxels brick by brick, each brick's block with its apron (kApron). Filled whole by
  // init's parallel layers: no zero fill first.
  std::vector<float, BulkAllocator<float>> bricked_;          // float sources
  std::vector<uint16_t, BulkAllocator<uint16_t>> bricked16_;  // u8 and u16 sources: 2 bytes
                                                              // a voxel instead of 4
  bool u16_ = false;                                          // which of the two holds the voxels
  float value(size_t index) const {
    return holds_u16() ? float(bricked16_[index]) : bricked_[index];
  }
  size_t brick_base(int bx, int by, int bz) const {
    return (size_t(bx) +
            size_t(bricks_.bricks.x) * (size_t(by) + size_t(bricks_.bricks.y) * size_t(bz))) *
           size_t(kApron2 * kApron);
  }
  // Plane c of the apron copy of every brick in brick layer bz, from voxel(i, j, k).
  template <class Voxel>
  void fill_bricked_plane(int bz, int c, Voxel&& voxel);
  // Brick b's block, from voxel(i, j, k), and its range.
  template <class Voxel>
  void fill_brick(size_t b, Voxel&& voxel);
  void update_range(size_t b);
  void put(size_t index, float v);
  void refuse_writes_to_u16() const;
  void update_min_max();
};

}  // namespace vista
