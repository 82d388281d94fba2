// The cell masks' inner loops in SIMD lanes: a brick's cell ranges from its block of voxels, and
// a slice's 8 x 8 cells classified against an isovalue or a transfer function's transparent
// runs. Masks are rebuilt before the first frame after an edit, so these are its cost.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>

namespace vista {

// The corner ranges of a brick's 8^3 cells (lo, hi indexed [z][y][x]) from its (8 + 1)^3 block
// of voxels (x fastest): pairwise along x, then y, then z, each pair taken as std::min and
// std::max take it (NaN included), so three min and max a cell instead of eight.
void brick_cell_ranges(const float* block, float* lo, float* hi);

// For the 64 cells of one slice of a brick (corner ranges lo, hi; cell x + 8 y at index
// x + 8 y), bit x + 8 y of *inside where lo >= iso and of *solve where neither that nor hi < iso
// holds: side_without_solving's classification, NaN included (a NaN range is to solve).
void iso_slice_masks(const float* lo, const float* hi, float iso, uint64_t* inside,
                     uint64_t* solve);

// The same slice's bits where no transparent run [a, c] holds the cell's range (a <= lo and
// hi <= c): TransferFunction::transparent_over's test, NaN included (a NaN range is shown).
uint64_t shown_slice_mask(const float* lo, const float* hi, const std::pair<float, float>* runs,
                          size_t n_runs);

// A 16-bit brick's cells whole-number throughout: their corner ranges (lo, hi, 512 each, cell
// x + 8 y + 64 z) from the 9^3 block (RenderVolume::brick_block16), never converted to float;
// then the cells' bits (8 words, bit x + 8 y of word z), as the float classifiers give them for
// the same whole numbers.
void brick_cell_ranges16(const uint16_t* block, uint16_t* lo, uint16_t* hi);
// Inside where lo >= t, to solve where hi >= t but not lo >= t: side_without_solving for a
// surface at any iso with ceil(iso) == t.
void iso_cell_masks16(const uint16_t* lo, const uint16_t* hi, uint16_t t, uint64_t* inside,
                      uint64_t* solve);
// Shown where no run [a, c] holds the cell's range (a <= lo and hi <= c).
void shown_cell_masks16(const uint16_t* lo, const uint16_t* hi,
                        const std::pair<uint16_t, uint16_t>* runs, size_t n_runs, uint64_t* shown);

}  // namespace vista
