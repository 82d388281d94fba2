// Building the per-cell isosurface masks from the bricked voxels, one brick at a time.
#include "render/cell_masks.h"

#include <algorithm>
#include <atomic>

#include "core/error.h"
#include "render/cell_mask_lanes.h"
#include "render/render_scene.h"
#include "render/worker_pool.h"

namespace vista {
namespace {

constexpr int kB = kBrickCells;
using BrickRanges = float[kB][kB][kB];  // [z][y][x] of a brick's cells

// Calls brick(b, first, n, lo, hi) with the corner ranges of every cell of each brick b (the
// first n per axis are the volume's; first is its first cell), rows of bricks in parallel,
// handed out one at a time (the bricks that need it gather where the surface is): each brick's
// words are its own. A brick's ranges come from its block (brick_cell_ranges).
// Bricks for which needs(b) is false are passed over: the caller settles them from the
// brick's range alone.
template <class Needs, class Brick>
void for_each_brick_ranges(const RenderVolume& volume, Needs&& needs, Brick&& brick) {
  constexpr int A = kB + 1;
  const glm::ivec3 dims = volume.geometry().dims;
  const glm::ivec3 nb = volume.bricks().bricks;
  WorkerPool pool;
  std::atomic<int> next_row{0};
  auto rows = [&](int) {
    float v[A][A][A];
    BrickRanges lo, hi;
    for (int row; (row = next_row.fetch_add(1)) < nb.y * nb.z;) {
      const int by = row % nb.y, bz = row / nb.y;
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 first = glm::ivec3(bx, by, bz) * kBrickCells;
        const size_t b = volume.bricks().index(first);
        if (!needs(b)) continue;
        if (volume.holds_u16()) {
          brick_cell_ranges(volume.brick_block16({bx, by, bz}), &lo[0][0][0], &hi[0][0][0]);
        } else {
          volume.brick_block(bx, by, bz, &v[0][0][0]);
          brick_cell_ranges(&v[0][0][0], &lo[0][0][0], &hi[0][0][0]);
        }
        brick(b, first, glm::min(first + kBrickCells, dims - 1) - first, lo, hi);
      }
    }
  };
  pool.run(rows);
}

// The same, cell by cell: cell(brick, cell, lo, hi) for each of the volume's cells.
template <class Needs, class Cell>
void for_each_cell_range(const RenderVolume& volume, Needs&& needs, Cell&& cell) {
  for_each_brick_ranges(volume, needs,
                        [&](size_t b, const glm::ivec3& first, const glm::ivec3& n,
                            const BrickRanges& lo, const BrickRanges& hi) {
                          for (int z = 0; z < n.z; ++z)
                            for (int y = 0; y < n.y; ++y)
                              for (int x = 0; x < n.x; ++x)
                                cell(b, first + glm::ivec3(x, y, z), lo[z][y][x], hi[z][y][x]);
                        });
}

// The bits x + 8 y of a brick's slice that are the volume's cells (`cells` per axis).
uint64_t slice_in_volume(const glm::ivec3& cells) {
  const uint64_t row = (uint64_t(1) << cells.x) - 1;
  const uint64_t rows = cells.y == kB ? ~uint64_t(0) : (uint64_t(1) << (8 * cells.y)) - 1;
  return row * 0x0101010101010101u & rows;
}

void set_bit(uint64_t* words, int bit) {
  words[bit >> 6] |= uint64_t(1) << (bit & 63);
}

}  // namespace

CellMasks CellMasks::build(const RenderVolume& volume, const std::vector<float>& isovalues) {
  CellMasks m;
  m.volume_ = &volume;
  m.isovalues_ = isovalues;
  const glm::ivec3 nb = volume.bricks().bricks;
  const size_t n = isovalues.size();
  m.bits_.assign(size_t(nb.x) * nb.y * nb.z * n * 16, 0);
  // A cell's range lies within its brick's: where the brick's lies on one side of every
  // surface, so does each of its cells (most bricks: an edit rebuilds only the others' cells).
  const BrickGrid& bricks = volume.bricks();
  const glm::ivec3 dims = volume.geometry().dims;
  auto straddles = [&](size_t b) {
    for (size_t s = 0; s < n; ++s)
      if (side_without_solving(bricks.lo[b], bricks.hi[b], isovalues[s]) == 0) return true;
    return false;
  };
  for (int bz = 0; bz < nb.z; ++bz)
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 first = glm::ivec3(bx, by, bz) * kBrickCells;
        const size_t b = bricks.index(first);
        if (straddles(b)) continue;
        const glm::ivec3 last = glm::min(first + kBrickCells, dims - 1) - 1;
        for (size_t s = 0; s < n; ++s) {
          if (side_without_solving(bricks.lo[b], bricks.hi[b], isovalues[s]) < 0) continue;
          uint64_t* inside = m.bits_.data() + (b * n + s) * 16 + 8;
          if (last - first == glm::ivec3(kBrickCells - 1)) {
            std::fill(inside, inside + 8, ~uint64_t(0));
            continue;
          }
          for (int z = first.z; z <= last.z; ++z)
            for (int y = first.y; y <= last.y; ++y)
              for (int x = first.x; x <= last.x; ++x) set_bit(inside, cell_bit({x, y, z}));
        }
      }
  // Each slice's 64 cells at once, as side_without_solving decides one (NaN included): inside
  // where lo >= iso, to solve where neither that nor hi < iso holds. Then the brick's columns:
  // word z of its mask is its slice z, bit x + 8 y, so the projection along z ORs the words,
  // along y ORs each word's bytes into byte z, along x marks byte y of word z. (A brick no
  // surface crosses has nothing to solve: no columns.)
  const size_t brick_count = size_t(nb.x) * nb.y * nb.z;
  m.columns_.assign(brick_count * 3, 0);
  for_each_brick_ranges(volume, straddles,
                        [&](size_t b, const glm::ivec3&, const glm::ivec3& cells,
                            const BrickRanges& lo, const BrickRanges& hi) {
                          const uint64_t in_volume = slice_in_volume(cells);
                          for (size_t s = 0; s < n; ++s) {
                            uint64_t* words = m.bits_.data() + (b * n + s) * 16;
                            for (int z = 0; z < cells.z; ++z) {
                              uint64_t inside, solve;
                              iso_slice_masks(&lo[z][0][0], &hi[z][0][0], isovalues[s], &inside,
                                              &solve);
                              words[z] = solve & in_volume;
                              words[8 + z] = inside & in_volume;
                            }
                          }
                          uint64_t* col = m.columns_.data() + b * 3;
                          for (int z = 0; z < kBrickCells; ++z) {
                            uint64_t w = 0;
                            for (size_t s = 0; s < n; ++s)
                              w |= m.bits_[(b * n + s) * 16 + size_t(z)];
                            col[2] |= w;
                            for (int y = 0; y < kBrickCells; ++y) {
                              const uint64_t x_bits = (w >> (8 * y)) & 0xffu;
                              col[1] |= x_bits << (8 * z);
                              if (x_bits != 0) col[0] |= uint64_t(1) << (y + 8 * z);
                            }
                          }
                        });
  return m;
}

TransferMasks TransferMasks::build(const RenderVolume& volume, const TransferFunction& tf) {
  TransferMasks m;
  m.volume_ = &volume;
  m.points_ = tf.points();
  const glm::ivec3 nb = volume.bricks().bricks;
  const size_t n = size_t(nb.x) * nb.y * nb.z;
  m.bits_.assign(n * 8, 0);
  m.any_.assign(n, 0);
  const BrickGrid& bricks = volume.bricks();
  auto may_show = [&](size_t b) { return !tf.transparent_over(bricks.lo[b], bricks.hi[b]); };
  // Each slice's 64 cells at once, as transparent_over decides one (NaN included: shown).
  const std::vector<std::pair<float, float>>& runs = tf.transparent_runs();
  const bool none_shown = tf.points().empty();
  for_each_brick_ranges(
      volume, may_show,
      [&](size_t b, const glm::ivec3&, const glm::ivec3& cells, const BrickRanges& lo,
          const BrickRanges& hi) {
        uint64_t* words = m.bits_.data() + b * 8;
        uint64_t any = 0;
        const uint64_t in_volume = slice_in_volume(cells);
        for (int z = 0; z < cells.z && !none_shown; ++z) {
          const uint64_t shown =
              shown_slice_mask(&lo[z][0][0], &hi[z][0][0], runs.data(), runs.size()) & in_volume;
          words[z] = shown;
          any |= shown;
        }
        m.any_[b] = any != 0;
      });
  return m;
}

MipColumns MipColumns::build(const RenderVolume& volume) {
  if (!volume.holds_u16()) throw InputError("MIP columns", "the volume is not 16-bit");
  MipColumns m;
  m.volume_ = &volume;
  const glm::ivec3 nb = volume.bricks().bricks;
  m.max_.assign(size_t(nb.x) * nb.y * nb.z * 3 * 64, 0);
  for_each_cell_range(
      volume, [](size_t) { return true; },
      [&](size_t b, const glm::ivec3& cell, float, float hi) {
        const glm::ivec3 c = cell % kBrickCells;
        const uint16_t h = uint16_t(hi);  // a 16-bit voxel, exact in float
        uint16_t* col = m.max_.data() + b * 3 * 64;
        const int at[3] = {c.y + 8 * c.z, 64 + c.x + 8 * c.z, 128 + c.x + 8 * c.y};
        for (int i : at) col[i] = std::max(col[i], h);
      });
  return m;
}

bool TransferMasks::matches(const RenderVolume* volume, const TransferFunction& tf) const {
  if (volume != volume_ || tf.points().size() != points_.size()) return false;
  for (size_t i = 0; i < points_.size(); ++i) {
    const TransferPoint &a = points_[i], &b = tf.points()[i];
    if (a.value != b.value || a.color != b.color || a.extinction_per_mm != b.extinction_per_mm)
      return false;
  }
  return true;
}

bool CellMasks::matches(const RenderVolume* volume, const std::vector<IsoSurface>& surfaces) const {
  if (volume != volume_ || surfaces.size() != isovalues_.size()) return false;
  for (size_t i = 0; i < surfaces.size(); ++i)
    if (surfaces[i].value != isovalues_[i]) return false;
  return true;
}

}  // namespace vista
