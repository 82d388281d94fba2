// Trilinear upsampling of a scalar grid, slice layers split among a worker pool.
#include "render/volume_upsampling.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "render/worker_pool.h"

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
          return double(in[size_t(i) + size_t(d.x) * (size_t(j) + size_t(d.y) * size_t(k))]);
        };
        // Per axis: the source voxel below the fine one and the weight of the one above.
        auto split = [&](int fine, int axis, int* lo, double* w) {
          *lo = std::min(fine / factor, d[axis] - 2 < 0 ? 0 : d[axis] - 2);
          *w = double(fine) / factor - *lo;
        };
        WorkerPool pool(threads);
        parallel_for(pool, n.z, [&](int k) {
          {
            int k0;
            double wz;
            split(k, 2, &k0, &wz);
            const int k1 = std::min(k0 + 1, d.z - 1);
            for (int j = 0; j < n.y; ++j) {
              int j0;
              double wy;
              split(j, 1, &j0, &wy);
              const int j1 = std::min(j0 + 1, d.y - 1);
              for (int i = 0; i < n.x; ++i) {
                int i0;
                double wx;
                split(i, 0, &i0, &wx);
                const int i1 = std::min(i0 + 1, d.x - 1);
                auto along_x = [&](int jj, int kk) {
                  return src(i0, jj, kk) + (src(i1, jj, kk) - src(i0, jj, kk)) * wx;
                };
                const double y0 = along_x(j0, k0) + (along_x(j1, k0) - along_x(j0, k0)) * wy;
                const double y1 = along_x(j0, k1) + (along_x(j1, k1) - along_x(j0, k1)) * wy;
                const double v = y0 + (y1 - y0) * wz;
                T& o = voxels[size_t(i) + size_t(n.x) * (size_t(j) + size_t(n.y) * size_t(k))];
                if constexpr (std::is_same_v<T, float>)
                  o = float(v);
                else
                  o = T(v + 0.5);  // between two whole values >= 0: rounded, in range
              }
            }
          }
        });
        out.voxels = std::move(voxels);
      },
      source.voxels);
  return out;
}

}  // namespace vista
