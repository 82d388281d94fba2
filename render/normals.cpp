// Octahedral normal quantisation and the gradient pass that fills a NormalVolume.
#include "render/normals.h"

#include <algorithm>
#include <cmath>

#include "core/rt/worker_pool.h"
#include "render/normal_codes_simd.h"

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

// Inlined into the gradient pass, where it was a fifth of the load as a call. With `near_tie`,
// any positive multiple of a direction may be given: the code is the same as the unit
// vector's, except within rounding of a tie between two levels, which sets *near_tie (and the
// caller codes the unit vector instead, so ties break as encode_normal breaks them).
[[gnu::always_inline]] inline uint16_t encode_octahedral(const glm::dvec3& n, int bits_per_axis,
                                                         bool* near_tie = nullptr) {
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
    const double level = std::max(0.0, (u * 0.5 + 0.5) * coarse);
    // Far beyond the few ulps by which a multiple's rounding differs from the unit vector's.
    // A zero (an axis-aligned gradient, the common tie) is zero in both, so it is no tie.
    if (near_tie && u != 0.0 && std::abs(level - double(int(level)) - 0.5) < 1e-9) *near_tie = true;
    const int q = std::clamp(round_non_negative(level), 0, coarse);
    return coarse == levels ? q : round_non_negative(double(q) * levels / coarse);
  };
  const int qx = quantise(x), qy = quantise(y);
  uint16_t code = uint16_t(qx | (qy << kNormalCodeBits));
  // (0,0) is a -z corner; its neighbour on the other axis of the same corner set is (0,255).
  if (code == kNoNormal) code = uint16_t(levels << kNormalCodeBits);
  return code;
}

}  // namespace

uint16_t encode_normal(const glm::dvec3& n, int bits_per_axis) {
  return encode_octahedral(n, bits_per_axis);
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
  static_assert(kSide == kBrickCells, "normal blocks align with the voxels' bricks");
  const glm::dmat3 to_patient = glm::transpose(glm::dmat3(v.T_index_patient()));
  double patient_rows[9];  // to_patient row-major, for the lanes
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) patient_rows[3 * i + j] = to_patient[j][i];
  NormalVolume out;
  const glm::ivec3 nb = v.bricks().bricks;  // the voxels' bricks, of 9^3 with their apron
  const glm::ivec3 blocks = (d + int(kSide) - 1) / int(kSide);
  out.stride_y_ = size_t(blocks.x) * kBlock;
  out.stride_z_ = out.stride_y_ * size_t(blocks.y);
  // Every code is written below, so the blocks need no zero fill first (a tenth of the load).
  out.codes_.resize(out.stride_z_ * size_t(blocks.z));
  WorkerPool pool(threads);
  // Each block from a tile of its voxels with one more on each side: central differences,
  // one-sided at the volume's faces (where the tile repeats the face voxel, and the two voxels
  // differenced are 1 apart, or 0 on a one-voxel axis: NaN, no normal). Past the volume's last
  // voxel (a partial block) the codes are never read, and are left as no normal.
  constexpr int kTile = int(kSide) + 2;
  parallel_for(pool, blocks.y * blocks.z, [&](int row) {
    const glm::ivec3 b0(0, row % blocks.y, row / blocks.y);
    float voxels[(kSide + 1) * (kSide + 1) * (kSide + 1)];
    float tile[kTile][kTile][kTile];  // [z][y][x]: voxels o - 1 .. o + kSide, clamped
    for (int bx = 0; bx < blocks.x; ++bx) {
      const glm::ivec3 b(bx, b0.y, b0.z), o = b * int(kSide);
      const glm::ivec3 e = glm::min(glm::ivec3(int(kSide)), d - o);  // voxels in the block
      auto clamped = [&](int i, int j, int k) {
        return v.at(std::clamp(i, 0, d.x - 1), std::clamp(j, 0, d.y - 1),
                    std::clamp(k, 0, d.z - 1));
      };
      if (glm::all(glm::lessThan(b, nb))) {
        // The voxels' own brick holds o .. o + kSide (clamped past the end); only the faces
        // before it are read from the bricks below. A voxel's differences step along one
        // axis, so the tile's edges are never read.
        constexpr int A = int(kSide) + 1;
        v.brick_block(b.x, b.y, b.z, voxels);
        for (int z = 0; z < A; ++z)
          for (int y = 0; y < A; ++y)
            for (int x = 0; x < A; ++x) tile[z + 1][y + 1][x + 1] = voxels[x + A * (y + A * z)];
        for (int p = 1; p < kTile; ++p)
          for (int q = 1; q < kTile; ++q) {
            tile[p][q][0] = clamped(o.x - 1, o.y + q - 1, o.z + p - 1);
            tile[p][0][q] = clamped(o.x + q - 1, o.y - 1, o.z + p - 1);
            tile[0][p][q] = clamped(o.x + q - 1, o.y + p - 1, o.z - 1);
          }
      } else {
        // The last voxel layer alone past the bricks (a dimension of 8 n + 1): all looked up.
        for (int z = 0; z < kTile; ++z)
          for (int y = 0; y < kTile; ++y)
            for (int x = 0; x < kTile; ++x)
              tile[z][y][x] = clamped(o.x + x - 1, o.y + y - 1, o.z + z - 1);
      }
      double inv_span[3][kSide];
      for (int a = 0; a < 3; ++a)
        for (int q = 0; q < int(kSide); ++q) {
          const int p = o[a] + q, span = std::min(p + 1, d[a] - 1) - std::max(p - 1, 0);
          inv_span[a][q] = span > 0 ? 1.0 / double(span) : NAN;
        }
      uint16_t* codes = out.codes_.data() + out.along_x(o.x) + out.along_y(o.y) + out.along_z(o.z);
      if (e != glm::ivec3(int(kSide))) std::fill(codes, codes + kBlock, kNoNormal);
      auto scalar_code = [&](int x, int y, int z) -> uint16_t {
        const double v0[3] = {tile[z + 1][y + 1][x], tile[z + 1][y][x + 1], tile[z][y + 1][x + 1]};
        const double v1[3] = {tile[z + 1][y + 1][x + 2], tile[z + 1][y + 2][x + 1],
                              tile[z + 2][y + 1][x + 1]};
        const glm::dvec3 per_voxel((v1[0] - v0[0]) * inv_span[0][x],
                                   (v1[1] - v0[1]) * inv_span[1][y],
                                   (v1[2] - v0[2]) * inv_span[2][z]);
        if (per_voxel == glm::dvec3(0.0)) return kNoNormal;  // flat (most of a CT's air)
        // Relative to the values the differences are taken of, in double: a threshold scaled
        // by the whole volume's range would let one outlier (a NODATA -FLT_MAX) flatten every
        // normal, and that range can overflow a float.
        double magnitude = 1.0;
        for (int a = 0; a < 3; ++a)
          magnitude = std::max({magnitude, std::abs(v0[a]), std::abs(v1[a])});
        // Differences per voxel below this are numerical noise in a flat region (per voxel,
        // not per mm, so the grid's spacing does not move the threshold).
        const double noise = 1e-6 * magnitude;
        if (!(glm::dot(per_voxel, per_voxel) > noise * noise)) return kNoNormal;
        // Coded without being normalised (two square roots and three divisions less a voxel),
        // but for the exact ties integer grids make, where the unit vector's rounding decides
        // as in encode_normal.
        const glm::dvec3 g = to_patient * per_voxel;
        bool near_tie = false;
        const uint16_t code = encode_octahedral(g, bits_per_axis, &near_tie);
        if (!near_tie) return code;
        const double len = glm::length(g);
        return !(len > 0.0) || !std::isfinite(len) ? kNoNormal
                                                   : encode_octahedral(g / len, bits_per_axis);
      };
      // Rows of eight in SIMD lanes (the same arithmetic, so the same codes); the ninth voxel
      // of a last brick, partial rows and coarse codes by the scalar path.
      const bool lanes = e.x >= int(kSide) && bits_per_axis >= kNormalCodeBits;
      for (int z = 0; z < e.z; ++z)
        for (int y = 0; y < e.y; ++y) {
          uint16_t* row_codes = codes + (y + int(kSide) * z) * int(kSide);
          int x = 0;
          if (lanes) {
            const GradientRow gr{&tile[z + 1][y + 1][0],
                                 &tile[z + 1][y + 1][2],
                                 &tile[z + 1][y][1],
                                 &tile[z + 1][y + 2][1],
                                 &tile[z][y + 1][1],
                                 &tile[z + 2][y + 1][1],
                                 inv_span[0],
                                 inv_span[1][y],
                                 inv_span[2][z],
                                 patient_rows};
            bool redo[int(kSide)];
            encode_gradient_row(gr, row_codes, redo);
            for (int i = 0; i < int(kSide); ++i)
              if (redo[i]) row_codes[i] = scalar_code(i, y, z);
            x = int(kSide);
          }
          for (; x < e.x; ++x) row_codes[x] = scalar_code(x, y, z);
        }
    }
  });
  return out;
}

}  // namespace vista
