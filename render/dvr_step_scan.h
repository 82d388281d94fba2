// Which DVR steps in a brick take their sample from a cell the transfer masks show, 8 at a time.
#pragma once

#include <cstdint>

namespace vista {

// A ray's DVR steps (DvrSteps: step k covers [t_in + k h, min(t_in + (k + 1) h, t_out)] and
// samples at its middle) through one brick of cells [lo, hi], whose 512 cells' transfer-mask
// bits are `shown` (CellMasks::cell_bit order). The ray is o + t d in index space.
struct DvrStepRun {
  double t_in, t_out, h;
  double o[3], d[3];
  int lo[3], hi[3];
  const uint64_t* shown;
};
inline constexpr int kDvrStepScan = 64;

// From step k0 on, the steps whose middles lie before t_end, at most kDvrStepScan of them: returns
// how many there are, and lists in `shown_offsets` (k - k0, in order) the *n_shown of them whose
// middle's cell (floor of its point, clamped into the brick) the masks show, and in
// `shown_cells` those cells' bits (CellMasks::cell_bit: the cell within the brick). The
// arithmetic is the scalar walk's, operation for operation (no fused multiply-adds), so the
// cells are the same; the steps the masks clear are passed over without a branch each.
int scan_dvr_steps(const DvrStepRun& run, double k0, double t_end,
                   uint8_t shown_offsets[kDvrStepScan], uint16_t shown_cells[kDvrStepScan],
                   int* n_shown);

}  // namespace vista
