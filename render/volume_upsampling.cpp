// Trilinear upsampling of a scalar grid, slice layers split among a worker pool.
#include "render/volume_upsampling.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/rt/worker_pool.h"
#include "render/trilinear.h"

namespace vista {

ScalarVolume upsample_volume(const ScalarVolume& source, int factor, int threads) {
  if (factor < 1 || factor > 4)
    throw InputError("upsample", "factor " + std::to_string(factor) + " is outside 1 to 4");
  if (factor == 1) return source;
  const GridGeometry& g = source.geometry;
  ScalarVolume out;
  out.geometry = g;
  out.geometry.dims = (g.dims - 1) * factor + 1;
  out.geometry.spacing = g.spacing / double(factor);
  const glm::ivec3 d = g.dims, n = out.geometry.dims;
  std::visit(
      [&](const auto& in) {
        using T = typename std::decay_t<decltype(in)>::value_type;
        std::vector<T> voxels(size_t(n.x) * size_t(n.y) * size_t(n.z));
        auto src = [&](int i, int j, int k) {
          return float(in[size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k))]);
        };
        // Per axis: the source voxel below the fine one and the weight of the one above.
        auto split = [&](int fine, int axis, int* lo, double* w) {
          *lo = std::min(fine / factor, std::max(d[axis] - 2, 0));
          *w = double(fine) / factor - *lo;
        };
        WorkerPool pool(threads);
        parallel_for(pool, n.z, [&](int k) {
          int c0[3];
          glm::dvec3 w;
          split(k, 2, &c0[2], &w.z);
          for (int j = 0; j < n.y; ++j) {
            split(j, 1, &c0[1], &w.y);
            for (int i = 0; i < n.x; ++i) {
              split(i, 0, &c0[0], &w.x);
              float corners[8];  // indexed as RenderVolume::cell_corners does
              for (int q = 0; q < 8; ++q)
                corners[q] = src(std::min(c0[0] + (q & 1), d.x - 1),
                                 std::min(c0[1] + ((q >> 1) & 1), d.y - 1),
                                 std::min(c0[2] + ((q >> 2) & 1), d.z - 1));
              const double v = trilinear(corners, w);
              T& o = voxels[size_t(i) + size_t(n.x) * (size_t(j) + size_t(n.y) * size_t(k))];
              if constexpr (std::is_same_v<T, float>)
                o = float(v);
              else
                o = T(v + 0.5);  // between two whole values >= 0: rounded, in range
            }
          }
        });
        out.voxels = std::move(voxels);
      },
      source.voxels);
  return out;
}

}  // namespace vista
