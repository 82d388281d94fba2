// Building the per-cell isosurface masks from the bricked voxels, one brick at a time.
#include "render/cell_masks.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstring>
#include <optional>

#include "core/error.h"
#include "core/rt/worker_pool.h"
#include "render/cell_mask_lanes.h"
#include "render/render_scene.h"

namespace vista {
namespace {

constexpr int kB = kBrickCells;
using BrickRanges = float[kB][kB][kB];  // [z][y][x] of a brick's cells
constexpr int kCells = kB * kB * kB;

// Calls row(bricks) with the indices of each row of bricks, then brick(b, n, at) for every brick
// b of it with reads(b) and settle(b, n) for the others (n: how many of its cells per axis are
// the volume's; at: its place in the grid), rows in parallel, handed out one at a time (the
// bricks that read their voxels gather where the surface is): each brick's words are its own.
// A brick that is not read is settled from its range alone.
struct BrickAt {
  size_t index;
  glm::ivec3 cells;  // how many of its cells per axis are the volume's
  glm::ivec3 at;     // its place in the grid
};

template <class Row, class Reads, class Brick, class Settle>
void for_each_brick(const RenderVolume& volume, WorkerPool* pool, Row&& row, Reads&& reads,
                    Brick&& brick, Settle&& settle) {
  const glm::ivec3 dims = volume.geometry().dims;
  const glm::ivec3 nb = volume.bricks().bricks;
  std::optional<WorkerPool> own;
  if (pool == nullptr) pool = &own.emplace();
  std::atomic<int> next_row{0};
  auto rows = [&](int) {
    std::vector<BrickAt> bricks(size_t(nb.x));  // set-up, not the render path
    for (int r; (r = next_row.fetch_add(1)) < nb.y * nb.z;) {
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 at(bx, r % nb.y, r / nb.y), first = at * kB;
        bricks[size_t(bx)] = {volume.bricks().index(first), glm::min(first + kB, dims - 1) - first,
                              at};
      }
      row(bricks);
      for (const BrickAt& b : bricks) {
        if (reads(b.index))
          brick(b.index, b.cells, b.at);
        else
          settle(b.index, b.cells);
      }
    }
  };
  pool->run(rows);
}

// Gives the bricks of each row that need one a record of their own, a block of the row's at a
// time from one counter, so the rows' workers share no serial pass; the shared records are
// the first `shared`.
class RecordBlocks {
 public:
  explicit RecordBlocks(uint32_t shared) : next_(shared) {}
  // record(b) is the shared record brick b reads, or kOwn where it needs its own.
  template <class Record>
  void assign(const std::vector<BrickAt>& row, Record&& record, uint32_t* record_of) {
    uint32_t count = 0;
    for (const BrickAt& b : row) count += (record_of[b.index] = record(b)) == kOwn;
    uint32_t at = next_.fetch_add(count);
    for (const BrickAt& b : row)
      if (record_of[b.index] == kOwn) record_of[b.index] = at++;
  }
  static constexpr uint32_t kOwn = ~0u;

 private:
  std::atomic<uint32_t> next_;
};

// The same with the float corner ranges of every cell of each brick read (brick_cell_ranges):
// brick(b, n, lo, hi).
template <class Row, class Reads, class Brick, class Settle>
void for_each_brick_ranges(const RenderVolume& volume, WorkerPool* pool, Row&& row, Reads&& reads,
                           Brick&& brick, Settle&& settle) {
  for_each_brick(
      volume, pool, row, reads,
      [&](size_t b, const glm::ivec3& n, const glm::ivec3& at) {
        float v[kB + 1][kB + 1][kB + 1];
        BrickRanges lo, hi;
        volume.brick_block(at.x, at.y, at.z, &v[0][0][0]);
        brick_cell_ranges(&v[0][0][0], &lo[0][0][0], &hi[0][0][0]);
        brick(b, n, lo, hi);
      },
      settle);
}

// The 16-bit range [lo, hi] of whole numbers v with a <= v <= b, false where none is.
bool whole_range(float a, float b, uint16_t* lo, uint16_t* hi) {
  if (!(a <= b) || a > 65535.0f || b < 0.0f) return false;
  const float l = a <= 0.0f ? 0.0f : std::ceil(a), h = b >= 65535.0f ? 65535.0f : std::floor(b);
  if (l > h) return false;
  *lo = uint16_t(l);
  *hi = uint16_t(h);
  return true;
}

// The bits x + 8 y of a brick's slice that are the volume's cells (`cells` per axis).
uint64_t slice_in_volume(const glm::ivec3& cells) {
  const uint64_t row = (uint64_t(1) << cells.x) - 1;
  const uint64_t rows = cells.y == kB ? ~uint64_t(0) : (uint64_t(1) << (8 * cells.y)) - 1;
  return row * 0x0101010101010101u & rows;
}

// A brick's 8 words (a slice's 64 bits each) kept where they are the volume's cells, the rest
// cleared.
void keep_in_volume(uint64_t* slices, const glm::ivec3& cells) {
  const uint64_t in_volume = slice_in_volume(cells);
  for (int z = 0; z < kB; ++z) slices[z] = z < cells.z ? slices[z] & in_volume : 0;
}

// The same, then stored into a record's words (the caller keeps the masked slices for what it
// derives from them: the columns, whether any cell is shown).
void store_in_volume(uint64_t* slices, const glm::ivec3& cells, uint64_t* words) {
  keep_in_volume(slices, cells);
  std::copy_n(slices, kB, words);
}

}  // namespace

CellMasks CellMasks::build(const RenderVolume& volume, const std::vector<float>& isovalues,
                           WorkerPool* pool) {
  CellMasks m;
  m.rebuild(volume, isovalues, pool);
  return m;
}

void CellMasks::rebuild(const RenderVolume& volume, const std::vector<float>& isovalues,
                        WorkerPool* pool) {
  volume_ = &volume;
  isovalues_ = isovalues;
  const size_t n = isovalues.size(), brick_count = volume.bricks().lo.size();
  record_words_ = n * 16 + 3;
  // A cell's range lies within its brick's: where the brick's lies on one side of every
  // surface, so does each of its cells (most bricks: an edit reads only the others' voxels).
  const BrickGrid& bricks = volume.bricks();
  auto straddles = [&](size_t b) {
    for (size_t s = 0; s < n; ++s)
      if (side_without_solving(bricks.lo[b], bricks.hi[b], isovalues[s]) == 0) return true;
    return false;
  };
  // Each brick's record: the shared ones where it is outside every surface, or whole and
  // inside every one. Room for every brick's own record: words_ keeps its size, so an edit
  // touches no fresh memory, and only the records in use are written or read.
  record_of_.resize(brick_count);
  words_.resize((brick_count + 2) * record_words_);
  std::fill_n(words_.begin(), 2 * record_words_, 0);
  solve_any_.resize(brick_count * kB);
  std::fill(solve_any_.begin(), solve_any_.end(), 0);
  for (size_t s = 0; s < n; ++s) std::fill_n(words_.begin() + record_words_ + s * 16 + 8, 8, ~0ull);
  auto record = [&](const BrickAt& b) -> uint32_t {
    bool outside = true, inside = b.cells == glm::ivec3(kB);
    for (size_t s = 0; s < n; ++s) {
      const int8_t side =
          side_without_solving(bricks.lo[b.index], bricks.hi[b.index], isovalues[s]);
      outside = outside && side < 0;
      inside = inside && side > 0;
    }
    return outside ? 0 : inside ? 1 : RecordBlocks::kOwn;
  };
  RecordBlocks blocks(2);
  auto row = [&](const std::vector<BrickAt>& row_bricks) {
    blocks.assign(row_bricks, record, record_of_.data());
  };
  auto own = [&](size_t b) { return words_.data() + size_t(record_of_[b]) * record_words_; };
  auto settle = [&](size_t b, const glm::ivec3& cells) {
    if (record_of_[b] < 2) return;
    uint64_t* words = own(b);
    for (size_t s = 0; s < n; ++s) {
      uint64_t none[kB] = {}, inside[kB];
      const bool in = side_without_solving(bricks.lo[b], bricks.hi[b], isovalues[s]) > 0;
      std::fill_n(inside, kB, in ? ~0ull : 0);
      store_in_volume(none, cells, words + s * 16);
      store_in_volume(inside, cells, words + s * 16 + 8);
    }
    std::fill_n(words + n * 16, 3, 0);
  };
  // The brick's columns from the OR of its surfaces' solve words: word z is its slice z, bit
  // x + 8 y, so the projection along z ORs the words, along y ORs each word's bytes into byte
  // z, along x marks byte y of word z.
  auto store_columns = [&](const uint64_t* solve_any, uint64_t* words) {
    uint64_t col[3] = {};
    for (int z = 0; z < kB; ++z) {
      const uint64_t w = solve_any[z];
      col[2] |= w;
      for (int y = 0; y < kB; ++y) {
        const uint64_t x_bits = (w >> (8 * y)) & 0xffu;
        col[1] |= x_bits << (8 * z);
        if (x_bits != 0) col[0] |= uint64_t(1) << (y + 8 * z);
      }
    }
    std::copy_n(col, 3, words + n * 16);
  };
  const bool any_nan =
      std::any_of(isovalues.begin(), isovalues.end(), [](float v) { return std::isnan(v); });
  if (volume.holds_u16() && !any_nan) {
    // Whole numbers: v >= iso is v >= ceil(iso), so the cells' ranges stay 16-bit. Each
    // surface's threshold once, not per brick; none where no 16-bit value reaches the iso.
    std::vector<std::pair<bool, uint16_t>> thresholds(n);
    for (size_t s = 0; s < n; ++s) {
      uint16_t top;
      thresholds[s].first = whole_range(isovalues[s], INFINITY, &thresholds[s].second, &top);
    }
    auto brick = [&](size_t b, const glm::ivec3& cells, const glm::ivec3& at) {
      alignas(64) uint16_t lo[kCells], hi[kCells];
      brick_cell_ranges16(volume.brick_block16(at), lo, hi);
      uint64_t* words = own(b);
      uint64_t solve_any[kB] = {};
      for (size_t s = 0; s < n; ++s) {
        uint64_t inside[kB] = {}, solve[kB] = {};
        if (thresholds[s].first) iso_cell_masks16(lo, hi, thresholds[s].second, inside, solve);
        store_in_volume(solve, cells, words + s * 16);
        store_in_volume(inside, cells, words + s * 16 + 8);
        for (int z = 0; z < kB; ++z) solve_any[z] |= solve[z];
      }
      store_in_volume(solve_any, cells, solve_any_.data() + b * kB);
      store_columns(solve_any, words);
    };
    for_each_brick(volume, pool, row, straddles, brick, settle);
    return;
  }
  // Each slice's 64 cells at once, as side_without_solving decides one (NaN included): inside
  // where lo >= iso, to solve where neither that nor hi < iso holds.
  auto brick = [&](size_t b, const glm::ivec3& cells, const BrickRanges& lo,
                   const BrickRanges& hi) {
    uint64_t* words = own(b);
    uint64_t solve_any[kB] = {};
    for (size_t s = 0; s < n; ++s) {
      uint64_t inside[kB] = {}, solve[kB] = {};
      for (int z = 0; z < cells.z; ++z)
        iso_slice_masks(&lo[z][0][0], &hi[z][0][0], isovalues[s], &inside[z], &solve[z]);
      store_in_volume(solve, cells, words + s * 16);
      store_in_volume(inside, cells, words + s * 16 + 8);
      for (int z = 0; z < kB; ++z) solve_any[z] |= solve[z];
    }
    store_in_volume(solve_any, cells, solve_any_.data() + b * kB);
    store_columns(solve_any, words);
  };
  for_each_brick_ranges(volume, pool, row, straddles, brick, settle);
}

TransferMasks TransferMasks::build(const RenderVolume& volume, const TransferFunction& tf,
                                   WorkerPool* pool) {
  TransferMasks m;
  m.rebuild(volume, tf, pool);
  return m;
}

void TransferMasks::rebuild(const RenderVolume& volume, const TransferFunction& tf,
                            WorkerPool* pool) {
  volume_ = &volume;
  points_ = tf.points();
  const size_t brick_count = volume.bricks().lo.size();
  const BrickGrid& bricks = volume.bricks();
  auto may_show = [&](size_t b) { return !tf.transparent_over(bricks.lo[b], bricks.hi[b]); };
  record_of_.resize(brick_count);
  any_.resize(brick_count);
  words_.resize((brick_count + 1) * 8);  // as CellMasks: no fresh memory for a later edit
  std::fill_n(words_.begin(), 8, 0);
  RecordBlocks blocks(1);
  auto row = [&](const std::vector<BrickAt>& row_bricks) {
    blocks.assign(
        row_bricks, [&](const BrickAt& b) { return may_show(b.index) ? RecordBlocks::kOwn : 0; },
        record_of_.data());
  };
  // The row's records are assigned before its bricks are visited: a brick with its own record
  // is one that may show.
  auto has_record = [&](size_t b) { return record_of_[b] != 0; };
  auto settle = [&](size_t b, const glm::ivec3&) { any_[b] = 0; };
  auto store = [&](size_t b, const glm::ivec3& cells, uint64_t* shown) {
    store_in_volume(shown, cells, words_.data() + size_t(record_of_[b]) * 8);
    uint64_t any = 0;
    for (int z = 0; z < kB; ++z) any |= shown[z];
    any_[b] = any != 0;
  };
  const std::vector<std::pair<float, float>>& runs = tf.transparent_runs();
  if (volume.holds_u16()) {
    // Whole numbers: a run's ends rounded inwards hold the same voxels.
    std::vector<std::pair<uint16_t, uint16_t>> whole_runs;
    for (const auto& [a, c] : runs) {
      uint16_t lo, hi;
      if (whole_range(a, c, &lo, &hi)) whole_runs.push_back({lo, hi});
    }
    auto brick = [&](size_t b, const glm::ivec3& cells, const glm::ivec3& at) {
      alignas(64) uint16_t lo[kCells], hi[kCells];
      brick_cell_ranges16(volume.brick_block16(at), lo, hi);
      uint64_t shown[kB];
      shown_cell_masks16(lo, hi, whole_runs.data(), whole_runs.size(), shown);
      store(b, cells, shown);
    };
    for_each_brick(volume, pool, row, has_record, brick, settle);
    return;
  }
  // Each slice's 64 cells at once, as transparent_over decides one (NaN included: shown).
  auto brick = [&](size_t b, const glm::ivec3& cells, const BrickRanges& lo,
                   const BrickRanges& hi) {
    uint64_t shown[kB] = {};
    for (int z = 0; z < cells.z; ++z)
      shown[z] = shown_slice_mask(&lo[z][0][0], &hi[z][0][0], runs.data(), runs.size());
    store(b, cells, shown);
  };
  for_each_brick_ranges(volume, pool, row, has_record, brick, settle);
}

MipColumns MipColumns::build(const RenderVolume& volume) {
  if (!volume.holds_u16()) throw InputError("MIP columns", "the volume is not 16-bit");
  MipColumns m;
  m.volume_ = &volume;
  const glm::ivec3 nb = volume.bricks().bricks;
  m.max_.assign(size_t(nb.x) * nb.y * nb.z * 3 * 64, 0);
  auto brick = [&](size_t b, const glm::ivec3& n, const glm::ivec3& at) {
    alignas(64) uint16_t lo[kCells], hi[kCells];
    brick_cell_ranges16(volume.brick_block16(at), lo, hi);
    uint16_t* col = m.max_.data() + b * 3 * 64;
    for (int z = 0; z < n.z; ++z)
      for (int y = 0; y < n.y; ++y)
        for (int x = 0; x < n.x; ++x) {
          const uint16_t h = hi[x + kB * y + kB * kB * z];
          for (int i : {y + 8 * z, 64 + x + 8 * z, 128 + x + 8 * y}) col[i] = std::max(col[i], h);
        }
  };
  for_each_brick(
      volume, nullptr, [](const std::vector<BrickAt>&) {}, [](size_t) { return true; }, brick,
      [](size_t, const glm::ivec3&) {});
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
