// Per-cell occupancy of the anatomy's isosurfaces and transfer function: for every 8^3-cell
// brick, which cells a surface may cross and which lie wholly inside, or which cells the
// transfer function may show, so rays step through the rest of an active brick without reading
// a voxel.
#pragma once

#include <cstdint>
#include <vector>

#include "render/brick_grid.h"
#include "render/transfer_function.h"
#include "render/volume.h"

namespace vista {

struct IsoSurface;
class WorkerPool;

// Which side of a surface a cell lies on when its corners all lie on one side (+1: all >=
// iso, -1: all < iso), or 0 when the cell must be solved. The side is f >= iso, so corners
// equal to the iso count as inside: a plateau at the isovalue (a mask at its label value,
// integer CT at an integer iso) lies inside, and its surface is where the plateau begins, a
// flip of the carried side at that face, never a root of a constant cubic decided by
// rounding. `at_eye`: the ray starts in this cell with no side carried yet; a corner at the iso
// is then solved, so an eye exactly on the surface sees it at depth 0.
inline int8_t side_without_solving(float lo, float hi, float iso, bool at_eye = false) {
  if (lo > iso || (lo == iso && !at_eye)) return 1;
  return hi < iso ? -1 : 0;
}

// Exact-safe: a trilinear cell never leaves its corners' range, so a cell whose bit in
// `solve` is clear holds no crossing, and its side is its bit in `inside`.
class CellMasks {
 public:
  // For the volume's current voxels and these isovalues; rebuild after either changes. On
  // `pool`'s threads where given (an edit's rebuild on the renderer's, which are idle between
  // frames), else on threads of its own.
  static CellMasks build(const RenderVolume& volume, const std::vector<float>& isovalues,
                         WorkerPool* pool = nullptr);
  // The same in place, in the memory these masks already hold where it suffices: an edit's
  // rebuild then takes no page faults (on these machines' VMs they cost more than the work).
  void rebuild(const RenderVolume& volume, const std::vector<float>& isovalues,
               WorkerPool* pool = nullptr);
  // Whether these masks answer for this volume and these surfaces (same values, same order).
  bool matches(const RenderVolume* volume, const std::vector<IsoSurface>& surfaces) const;

  // Bit (x + 8 y + 64 z) of the brick's cell (x, y, z) for surface i: 8 words each.
  const uint64_t* solve(size_t brick, size_t surface) const { return record(brick) + surface * 16; }
  const uint64_t* inside(size_t brick, size_t surface) const { return solve(brick, surface) + 8; }
  // The cells any of the surfaces may cross in the brick: the OR of their solve words.
  void solve_any(size_t brick, uint64_t out[8]) const {
    for (int w = 0; w < 8; ++w) out[w] = solve(brick, 0)[w];
    for (size_t s = 1; s < isovalues_.size(); ++s)
      for (int w = 0; w < 8; ++w) out[w] |= solve(brick, s)[w];
  }
  static int cell_bit(const glm::ivec3& cell) {
    return (cell.x % kBrickCells) + kBrickCells * (cell.y % kBrickCells) +
           kBrickCells * kBrickCells * (cell.z % kBrickCells);
  }
  static bool test(const uint64_t* words, int bit) { return (words[bit >> 6] >> (bit & 63)) & 1u; }
  // The brick's columns of cells along `axis` that hold a cell some surface may cross, as bits
  // u + 8 v (BrickColumns): a ray whose columns miss them solves nothing in the brick.
  uint64_t solve_columns(size_t brick, int axis) const {
    return record(brick)[isovalues_.size() * 16 + size_t(axis)];
  }
  // The cells any surface may cross, every brick's 8 words in turn (solve_any's, brick b at
  // 8 b): for walks in SIMD lanes (iso_skip_lanes), which then gather one word a cell instead
  // of a brick's record and then its word. 64 bytes a brick, 1/8 byte a voxel.
  const uint64_t* solve_any_words() const { return solve_any_.data(); }

 private:
  // A brick's record: each surface's solve and inside words, then its three columns. Bricks
  // that lie wholly outside every surface share record 0, whole bricks wholly inside every
  // surface record 1; only the others (a fifth of CThead's bricks at its bone) have their
  // own, so an edit writes a fifth of the words and the walk's masks stay in cache.
  const uint64_t* record(size_t brick) const {
    return words_.data() + size_t(record_of_[brick]) * record_words_;
  }
  const RenderVolume* volume_ = nullptr;
  std::vector<float> isovalues_;
  size_t record_words_ = 0;
  std::vector<uint32_t> record_of_;
  std::vector<uint64_t> words_;
  std::vector<uint64_t> solve_any_;
};

// Exact-safe like CellMasks: a cell whose bit is clear lies wholly in a transparent run of the
// transfer function (TransferFunction::transparent_over its corners' range), so nothing along
// any ray through it is shown.
class TransferMasks {
 public:
  // For the volume's current voxels and this transfer function; rebuild after either changes.
  static TransferMasks build(const RenderVolume& volume, const TransferFunction& tf,
                             WorkerPool* pool = nullptr);
  void rebuild(const RenderVolume& volume, const TransferFunction& tf,
               WorkerPool* pool = nullptr);  // in place, as CellMasks::rebuild
  bool matches(const RenderVolume* volume, const TransferFunction& tf) const;

  // The brick's cell bits: 8 words, CellMasks::cell_bit.
  const uint64_t* cells(size_t brick) const {
    return words_.data() + size_t(record_of_[brick]) * 8;
  }
  // Whether the brick has a cell shown at all.
  bool any(size_t brick) const { return any_[brick] != 0; }

 private:
  const RenderVolume* volume_ = nullptr;
  std::vector<TransferPoint> points_;
  std::vector<uint32_t> record_of_;  // as CellMasks: bricks with nothing shown share record 0
  std::vector<uint64_t> words_;
  std::vector<uint8_t> any_;
};

// Exact-safe for MIP on a 16-bit volume: per brick, the largest corner of its cells in each
// column of cells along each axis (three 8 x 8 projections). A ray crosses a brick within a
// few columns along the axis it travels most, so where those lie at or below the maximum it
// has found, the brick is passed over though it holds higher values elsewhere (bone beside
// the ray). Built only for scenes that show MIP: 0.75 bytes a voxel.
class MipColumns {
 public:
  static MipColumns build(const RenderVolume& volume);  // a 16-bit volume (holds_u16)
  bool matches(const RenderVolume* volume) const { return volume == volume_; }
  // Brick b's columns along `axis`, indexed u + 8 v by the cell's place in the brick along the
  // other two axes in order (x: y, z; y: x, z; z: x, y).
  const uint16_t* along(size_t brick, int axis) const {
    return max_.data() + (brick * 3 + size_t(axis)) * 64;
  }

 private:
  const RenderVolume* volume_ = nullptr;
  std::vector<uint16_t> max_;
};

}  // namespace vista
