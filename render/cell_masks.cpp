// Building the per-cell isosurface masks from the bricked voxels, one brick at a time.
#include "render/cell_masks.h"

#include <algorithm>

#include "render/render_scene.h"
#include "render/worker_pool.h"

namespace vista {

CellMasks CellMasks::build(const RenderVolume& volume, const std::vector<float>& isovalues) {
  CellMasks m;
  m.volume_ = &volume;
  m.isovalues_ = isovalues;
  const glm::ivec3 dims = volume.geometry().dims;
  const glm::ivec3 nb = volume.bricks().bricks;
  const size_t n = isovalues.size();
  m.bits_.assign(size_t(nb.x) * nb.y * nb.z * n * 16, 0);
  WorkerPool pool;
  // Brick layers in parallel: each brick's words are its own.
  parallel_for(pool, nb.z, [&](int bz) {
    for (int by = 0; by < nb.y; ++by)
      for (int bx = 0; bx < nb.x; ++bx) {
        const glm::ivec3 first = glm::ivec3(bx, by, bz) * kBrickCells;
        const size_t b = volume.bricks().index(first);
        const glm::ivec3 last = glm::min(first + kBrickCells, dims - 1);
        for (int k = first.z; k < last.z; ++k)
          for (int j = first.y; j < last.y; ++j)
            for (int i = first.x; i < last.x; ++i) {
              float c[8];
              volume.cell_corners(i, j, k, c);
              const float lo = *std::min_element(c, c + 8), hi = *std::max_element(c, c + 8);
              const int bit = cell_bit({i, j, k});
              for (size_t s = 0; s < n; ++s) {
                uint64_t* words = m.bits_.data() + (b * n + s) * 16;
                const int8_t side = side_without_solving(lo, hi, isovalues[s]);
                if (side == 0) words[bit >> 6] |= uint64_t(1) << (bit & 63);
                if (side > 0) words[8 + (bit >> 6)] |= uint64_t(1) << (bit & 63);
              }
            }
      }
  });
  return m;
}

bool CellMasks::matches(const RenderVolume* volume, const std::vector<IsoSurface>& surfaces) const {
  if (volume != volume_ || surfaces.size() != isovalues_.size()) return false;
  for (size_t i = 0; i < surfaces.size(); ++i)
    if (surfaces[i].value != isovalues_[i]) return false;
  return true;
}

}  // namespace vista
