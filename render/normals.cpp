// Octahedral normal quantisation and the gradient pass that fills a NormalVolume.
#include "render/normals.h"

#include <algorithm>
#include <cmath>

#include "render/worker_pool.h"

namespace vista {
namespace {
double sign_not_zero(double v) {
  return v >= 0.0 ? 1.0 : -1.0;
}

// std::lround for 0 <= v < 2^31, without the library call (half of the normals pass's time):
// truncation is floor there, and v - floor(v) is exact.
int round_non_negative(double v) {
  const int f = int(v);
  return f + (v - double(f) >= 0.5 ? 1 : 0);
}

}  // namespace

uint16_t encode_normal(const glm::dvec3& n, int bits_per_axis) {
  const double l1 = std::abs(n.x) + std::abs(n.y) + std::abs(n.z);
  if (!(l1 > 0.0) || !std::isfinite(l1)) return kNoNormal;
  double x = n.x / l1, y = n.y / l1;
  if (n.z < 0.0) {
    const double ox = x;
    x = (1.0 - std::abs(y)) * sign_not_zero(ox);
    y = (1.0 - std::abs(ox)) * sign_not_zero(y);
  }
  const int levels = (1 << kNormalCodeBits) - 1;
  const int coarse = (1 << std::clamp(bits_per_axis, 1, kNormalCodeBits)) - 1;
  // Quantised to `coarse` levels, then placed in the full code space.
  auto quantise = [&](double u) {
    const int q =
        std::clamp(round_non_negative(std::max(0.0, (u * 0.5 + 0.5) * coarse)), 0, coarse);
    return coarse == levels ? q : round_non_negative(double(q) * levels / coarse);
  };
  const int qx = quantise(x), qy = quantise(y);
  uint16_t code = uint16_t(qx | (qy << kNormalCodeBits));
  // (0,0) is a -z corner; its neighbour on the other axis of the same corner set is (0,255).
  if (code == kNoNormal) code = uint16_t(levels << kNormalCodeBits);
  return code;
}

glm::dvec3 decode_normal(uint16_t code) {
  if (code == kNoNormal) return glm::dvec3(0.0);
  const int levels = (1 << kNormalCodeBits) - 1;
  const double x = double(code & levels) / levels * 2.0 - 1.0;
  const double y = double(code >> kNormalCodeBits) / levels * 2.0 - 1.0;
  glm::dvec3 n(x, y, 1.0 - std::abs(x) - std::abs(y));
  if (n.z < 0.0) {
    const double ox = n.x;
    n.x = (1.0 - std::abs(n.y)) * sign_not_zero(ox);
    n.y = (1.0 - std::abs(ox)) * sign_not_zero(n.y);
  }
  return glm::normalize(n);
}

NormalVolume NormalVolume::compute(const RenderVolume& v, int bits_per_axis, int threads) {
  const glm::ivec3 d = v.geometry().dims;
  const glm::dmat3 to_patient = glm::transpose(glm::dmat3(v.T_index_patient()));
  NormalVolume out;
  out.bricks_ = v.bricks().bricks;
  const glm::ivec3 nb = out.bricks_;
  // Past the last voxel (partial bricks) the apron stays unread.
  out.codes_.assign(size_t(nb.x) * nb.y * nb.z * kApron * kApron * kApron, kNoNormal);
  // Each voxel's code goes straight into every block that holds it (up to two per axis: the
  // brick it starts and the apron of the brick below), with no x-fastest copy between.
  auto store = [&](int i, int j, int k, uint16_t code) {
    auto holders = [](int c, int n, int* out_b) {
      const int b = std::min(c / kBrickCells, n - 1);
      out_b[0] = b;
      return (c == b * kBrickCells && b > 0) ? (out_b[1] = b - 1, 2) : 1;
    };
    int bx[2], by[2], bz[2];
    const int nx = holders(i, nb.x, bx), ny = holders(j, nb.y, by), nz = holders(k, nb.z, bz);
    for (int c = 0; c < nz; ++c)
      for (int b = 0; b < ny; ++b)
        for (int a = 0; a < nx; ++a)
          out.codes_[out.block(bx[a], by[b], bz[c]) + size_t(i - bx[a] * kBrickCells) +
                     size_t(j - by[b] * kBrickCells) * kApron +
                     size_t(k - bz[c] * kBrickCells) * kApron * kApron] = code;
  };
  WorkerPool pool(threads);
  // Slices in parallel: each voxel's code is its own.
  parallel_for(pool, d.z, [&](int k) {
    for (int j = 0; j < d.y; ++j) {
      for (int i = 0; i < d.x; ++i) {
        // Relative to the values the differences are taken of, in double: a threshold scaled
        // by the whole volume's range would let one outlier (a NODATA -FLT_MAX) flatten every
        // normal, and that range can overflow a float.
        double magnitude = 1.0;
        auto diff = [&](int axis) {
          glm::ivec3 a(i, j, k), b(i, j, k);
          a[axis] = std::max(a[axis] - 1, 0);
          b[axis] = std::min(b[axis] + 1, d[axis] - 1);
          const double va = v.at(a.x, a.y, a.z), vb = v.at(b.x, b.y, b.z);
          magnitude = std::max({magnitude, std::abs(va), std::abs(vb)});
          return (vb - va) / double(b[axis] - a[axis]);
        };
        const glm::dvec3 per_voxel(diff(0), diff(1), diff(2));
        if (per_voxel == glm::dvec3(0.0)) {  // flat (most of a CT's air): no normal
          store(i, j, k, kNoNormal);
          continue;
        }
        const glm::dvec3 g = to_patient * per_voxel;
        const double len = glm::length(g);
        // Differences per voxel below this are numerical noise in a flat region (per voxel,
        // not per mm, so the grid's spacing does not move the threshold).
        const bool flat = !(glm::length(per_voxel) > 1e-6 * magnitude);
        store(i, j, k,
              flat || !(len > 0.0) || !std::isfinite(len) ? kNoNormal
                                                          : encode_normal(g / len, bits_per_axis));
      }
    }
  });
  return out;
}

}  // namespace vista
