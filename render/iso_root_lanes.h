// The crossing of the cell each isosurface ray's lanes stopped at, solved in SIMD lanes to the
// bit as ray_cubic_crossings solves it, for the cells where the surface crosses once.
#pragma once

#include <cstdint>

#include "render/iso_skip_lanes.h"

namespace vista {

// A packet's stop cells, one a lane: the ray over [0, len] from p0 (index space, local to the
// cell: what trilinear_along_ray takes) along d, the cell's corners (bits as trilinear's), and
// the side carried into it (1: f >= iso, -1: f < iso). len < 0: no cell in that lane.
struct IsoRootCells {
  alignas(64) double p0[3][kIsoSkipLanes];
  alignas(64) double d[3][kIsoSkipLanes];
  alignas(64) double len[kIsoSkipLanes];
  alignas(64) double corner[8][kIsoSkipLanes];
  alignas(64) double side[kIsoSkipLanes];
};

// Per lane: `solved` where ray_cubic_crossings on that cell, with the side carried and
// crossing_tolerance of its corners, would return exactly one root, `s`, with the side then
// -side; `rising`, whether the cubic's derivative there is positive (the event's normal). Where
// not solved (the corners' range leaves the surface aside, a critical point inside the cell,
// no crossing, a crossing at the entry face, a value that is not finite) the scalar solver
// decides, as before.
struct IsoRoots {
  alignas(64) double s[kIsoSkipLanes];
  alignas(64) double solved[kIsoSkipLanes];  // 1 or 0, as are the flags below
  alignas(64) double rising[kIsoSkipLanes];
};

// Rounds as the scalar solver: the same operations in the same order, no fused multiply-adds.
// Allocates nothing.
void iso_first_roots(const IsoRootCells& cells, float iso, IsoRoots* roots);

}  // namespace vista
