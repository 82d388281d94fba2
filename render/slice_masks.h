// A brick slice's 8 x 8 cells classified in SIMD lanes, against an isovalue or a transfer
// function's transparent runs: the cell masks' inner loops, which packed a bit at a time cost as
// much as finding the cells' ranges.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

namespace vista {

// For the 64 cells of one slice of a brick (corner ranges lo, hi; cell x + 8 y at index
// x + 8 y), bit x + 8 y of *inside where lo >= iso and of *solve where neither that nor hi < iso
// holds: side_without_solving's classification, NaN included (a NaN range is to solve).
void iso_slice_masks(const float* lo, const float* hi, float iso, uint64_t* inside,
                     uint64_t* solve);

// The same slice's bits where no transparent run [a, c] holds the cell's range (a <= lo and
// hi <= c): TransferFunction::transparent_over's test, NaN included (a NaN range is shown).
uint64_t shown_slice_mask(const float* lo, const float* hi, const std::pair<float, float>* runs,
                          size_t n_runs);

}  // namespace vista
