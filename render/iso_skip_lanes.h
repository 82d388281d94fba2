// Where each ray of a packet may first meet an isosurface, walked cell by cell in SIMD lanes: the
// cells the surface cannot cross (clear in its solve mask) and those whose cubic along the ray
// stays clear of the isovalue by far more than float rounding are passed over, and the scalar
// walk takes each ray on from the cell before the first one the lanes could not pass.
#pragma once

#include <cstdint>

namespace vista {

// What the lanes read of an anatomy grid and its cell masks for one surface.
struct IsoSkipGrid {
  // The cells the surface may cross (CellMasks::solve_any_words), as 32-bit halves: brick b's
  // 16 at 16 b, cell bit x + 8 y + 64 z.
  const uint32_t* solve = nullptr;
  // The bricked blocks of (8 + 1)^3 voxels, brick after brick (RenderVolume): uint16_t when
  // `u16` (a cell's corners read in pairs along x, each pair in one 32-bit load), else float.
  const void* voxels = nullptr;
  bool u16 = false;
  int cells[3] = {0, 0, 0};   // cells per axis
  int bricks[3] = {0, 0, 0};  // bricks per axis
  float iso = 0.0f;
};

// A packet of rays. Ray k is q + s d over s in [0, len[k]] mm: q its point where the scalar walk
// would start it (index space), d its direction in index units per mm; len < 0 for a lane that
// holds no ray.
constexpr int kIsoSkipLanes = 16;
struct IsoSkipRays {
  alignas(64) float qx[kIsoSkipLanes], qy[kIsoSkipLanes], qz[kIsoSkipLanes];
  alignas(64) float dx[kIsoSkipLanes], dy[kIsoSkipLanes], dz[kIsoSkipLanes];
  alignas(64) float len[kIsoSkipLanes];
};

// Where each lane's ray goes on in the scalar walk. A ray meets no crossing before `cell`, and
// `side` is the side of the surface it carries into it (f >= iso: 1, f < iso: -1) when a cell
// it passed showed it (0: unknown). A walk that starts at the face it entered `cell` by (`axis`;
// -1 when `cell` is its first) with that side finds the same crossings as one from the start.
// `from`: a parameter no later than the entry of the cell before `cell` (mm from q), so that a
// walk starting there with no side carried does the same; INFINITY: no crossing anywhere along
// the span (then the rest says nothing); 0 for a lane without a ray.
struct IsoSkipStops {
  alignas(64) float from[kIsoSkipLanes];
  alignas(64) int32_t cell[3][kIsoSkipLanes];
  alignas(64) int32_t axis[kIsoSkipLanes];
  alignas(64) int32_t side[kIsoSkipLanes];
};

// Exact-safe: where float rounding could make the lanes' cells differ from the scalar walk's (a
// ray passing within rounding of a cell edge), or a cubic come within rounding of the isovalue,
// the lane stops there. Allocates nothing.
void iso_skip(const IsoSkipGrid& grid, const IsoSkipRays& rays, IsoSkipStops* stops);

}  // namespace vista
