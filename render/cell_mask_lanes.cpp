// Highway with runtime dispatch: a brick's cell ranges and a slice's cells classified, a vector
// at a time.
#include "render/cell_mask_lanes.h"

#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/cell_mask_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// std::min(a, b) and std::max(a, b), NaN included: b where b < a (a < b), else a.
template <class V>
V MinAsStd(V a, V b) {
  return hn::IfThenElse(hn::Lt(b, a), b, a);
}
template <class V>
V MaxAsStd(V a, V b) {
  return hn::IfThenElse(hn::Lt(a, b), b, a);
}

// Pass x reads the block's rows of 9 in vectors of at most 8 (two loads a step, one voxel
// apart); passes y and z then pair whole runs of rows, contiguous, at full width.
template <class LoadRow>
void CellRanges(LoadRow&& load_row, float* lo, float* hi) {
  constexpr int A = 9, B = 8;
  const hn::CappedTag<float, 8> d8;
  const size_t n8 = hn::Lanes(d8);
  HWY_ALIGN float lo_x[A * A * B], hi_x[A * A * B], lo_y[A * B * B], hi_y[A * B * B];
  for (int zy = 0; zy < A * A; ++zy)
    for (size_t x = 0; x < B; x += n8) {
      const auto a = load_row(d8, zy * A + int(x)), b = load_row(d8, zy * A + int(x) + 1);
      hn::StoreU(MinAsStd(a, b), d8, lo_x + zy * B + x);
      hn::StoreU(MaxAsStd(a, b), d8, hi_x + zy * B + x);
    }
  const hn::ScalableTag<float> d;
  const size_t n = hn::Lanes(d);
  for (int z = 0; z < A; ++z)  // rows y and y + 1 of slice z: the slice's run, and one row on
    for (size_t i = 0; i < B * B; i += n) {
      const size_t at = size_t(z) * A * B + i;
      hn::StoreU(MinAsStd(hn::LoadU(d, lo_x + at), hn::LoadU(d, lo_x + at + B)), d,
                 lo_y + z * B * B + i);
      hn::StoreU(MaxAsStd(hn::LoadU(d, hi_x + at), hn::LoadU(d, hi_x + at + B)), d,
                 hi_y + z * B * B + i);
    }
  for (size_t i = 0; i < B * B * B; i += n) {  // slices z and z + 1
    hn::StoreU(MinAsStd(hn::LoadU(d, lo_y + i), hn::LoadU(d, lo_y + i + B * B)), d, lo + i);
    hn::StoreU(MaxAsStd(hn::LoadU(d, hi_y + i), hn::LoadU(d, hi_y + i + B * B)), d, hi + i);
  }
}

void BrickCellRanges(const float* block, float* lo, float* hi) {
  CellRanges([&](auto d, int at) { return hn::LoadU(d, block + at); }, lo, hi);
}

void IsoSliceMasks(const float* lo, const float* hi, float iso, uint64_t* inside, uint64_t* solve) {
  const hn::ScalableTag<float> d;
  const size_t lanes = hn::Lanes(d);
  const auto v_iso = hn::Set(d, iso);
  uint64_t in_bits = 0, solve_bits = 0;
  for (size_t i = 0; i < 64; i += lanes) {
    const auto in = hn::Ge(hn::LoadU(d, lo + i), v_iso);
    // Not inside, and not hi < iso: a comparison with NaN is false, so NaN is to solve.
    const auto cross = hn::Not(hn::Or(in, hn::Lt(hn::LoadU(d, hi + i), v_iso)));
    uint8_t a[8] = {}, b[8] = {};
    hn::StoreMaskBits(d, in, a);
    hn::StoreMaskBits(d, cross, b);
    uint64_t wa, wb;
    std::memcpy(&wa, a, 8);
    std::memcpy(&wb, b, 8);
    in_bits |= wa << i;
    solve_bits |= wb << i;
  }
  *inside = in_bits;
  *solve = solve_bits;
}

uint64_t ShownSliceMask(const float* lo, const float* hi, const std::pair<float, float>* runs,
                        size_t n_runs) {
  const hn::ScalableTag<float> d;
  const size_t lanes = hn::Lanes(d);
  uint64_t shown = 0;
  for (size_t i = 0; i < 64; i += lanes) {
    const auto l = hn::LoadU(d, lo + i), h = hn::LoadU(d, hi + i);
    auto transparent = hn::Lt(l, l);  // none; a comparison with NaN is false: NaN is shown
    for (size_t r = 0; r < n_runs; ++r)
      transparent = hn::Or(transparent, hn::And(hn::Le(hn::Set(d, runs[r].first), l),
                                                hn::Le(h, hn::Set(d, runs[r].second))));
    uint8_t bits[8] = {};
    hn::StoreMaskBits(d, hn::Not(transparent), bits);
    uint64_t w;
    std::memcpy(&w, bits, 8);
    shown |= w << i;
  }
  return shown;
}

void BrickCellRanges16u(const uint16_t* block, uint16_t* lo, uint16_t* hi) {
  constexpr int A = 9, B = 8;
  const hn::CappedTag<uint16_t, 8> d8;  // a row's 8 cells: loads one voxel apart
  HWY_ALIGN uint16_t lo_x[A * A * B], hi_x[A * A * B], lo_y[A * B * B], hi_y[A * B * B];
  for (int zy = 0; zy < A * A; ++zy) {
    const auto a = hn::LoadU(d8, block + zy * A), b = hn::LoadU(d8, block + zy * A + 1);
    hn::Store(hn::Min(a, b), d8, lo_x + zy * B);
    hn::Store(hn::Max(a, b), d8, hi_x + zy * B);
  }
  const hn::ScalableTag<uint16_t> d;
  const size_t n = hn::Lanes(d);
  for (int z = 0; z < A; ++z)
    for (size_t i = 0; i < B * B; i += n) {
      const size_t at = size_t(z) * A * B + i;
      hn::Store(hn::Min(hn::LoadU(d, lo_x + at), hn::LoadU(d, lo_x + at + B)), d,
                lo_y + z * B * B + i);
      hn::Store(hn::Max(hn::LoadU(d, hi_x + at), hn::LoadU(d, hi_x + at + B)), d,
                hi_y + z * B * B + i);
    }
  for (size_t i = 0; i < B * B * B; i += n) {
    hn::StoreU(hn::Min(hn::Load(d, lo_y + i), hn::Load(d, lo_y + i + B * B)), d, lo + i);
    hn::StoreU(hn::Max(hn::Load(d, hi_y + i), hn::Load(d, hi_y + i + B * B)), d, hi + i);
  }
}

void IsoCellMasks16(const uint16_t* lo, const uint16_t* hi, uint16_t t, uint64_t* inside,
                    uint64_t* solve) {
  const hn::ScalableTag<uint16_t> d;
  const size_t lanes = hn::Lanes(d);
  const auto v_t = hn::Set(d, t);
  auto* in_bytes = reinterpret_cast<uint8_t*>(inside);
  auto* solve_bytes = reinterpret_cast<uint8_t*>(solve);
  for (size_t i = 0; i < 512; i += lanes) {
    const auto l = hn::LoadU(d, lo + i), h = hn::LoadU(d, hi + i);
    const auto in = hn::Eq(hn::Max(l, v_t), l);  // lo >= t
    hn::StoreMaskBits(d, in, in_bytes + i / 8);
    hn::StoreMaskBits(d, hn::AndNot(in, hn::Eq(hn::Max(h, v_t), h)), solve_bytes + i / 8);
  }
}

void ShownCellMasks16(const uint16_t* lo, const uint16_t* hi,
                      const std::pair<uint16_t, uint16_t>* runs, size_t n_runs, uint64_t* shown) {
  const hn::ScalableTag<uint16_t> d;
  const size_t lanes = hn::Lanes(d);
  auto* bytes = reinterpret_cast<uint8_t*>(shown);
  for (size_t i = 0; i < 512; i += lanes) {
    const auto l = hn::LoadU(d, lo + i), h = hn::LoadU(d, hi + i);
    auto transparent = hn::FirstN(d, 0);  // none
    for (size_t r = 0; r < n_runs; ++r) {
      const auto a = hn::Set(d, runs[r].first), c = hn::Set(d, runs[r].second);
      transparent =
          hn::Or(transparent, hn::And(hn::Eq(hn::Max(l, a), l), hn::Eq(hn::Min(h, c), h)));
    }
    hn::StoreMaskBits(d, hn::Not(transparent), bytes + i / 8);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(BrickCellRanges);
HWY_EXPORT(IsoSliceMasks);
HWY_EXPORT(ShownSliceMask);
HWY_EXPORT(BrickCellRanges16u);
HWY_EXPORT(IsoCellMasks16);
HWY_EXPORT(ShownCellMasks16);

void brick_cell_ranges(const float* block, float* lo, float* hi) {
  HWY_DYNAMIC_DISPATCH(BrickCellRanges)(block, lo, hi);
}

void iso_slice_masks(const float* lo, const float* hi, float iso, uint64_t* inside,
                     uint64_t* solve) {
  HWY_DYNAMIC_DISPATCH(IsoSliceMasks)(lo, hi, iso, inside, solve);
}

uint64_t shown_slice_mask(const float* lo, const float* hi, const std::pair<float, float>* runs,
                          size_t n_runs) {
  return HWY_DYNAMIC_DISPATCH(ShownSliceMask)(lo, hi, runs, n_runs);
}

void brick_cell_ranges16(const uint16_t* block, uint16_t* lo, uint16_t* hi) {
  HWY_DYNAMIC_DISPATCH(BrickCellRanges16u)(block, lo, hi);
}

void iso_cell_masks16(const uint16_t* lo, const uint16_t* hi, uint16_t t, uint64_t* inside,
                      uint64_t* solve) {
  HWY_DYNAMIC_DISPATCH(IsoCellMasks16)(lo, hi, t, inside, solve);
}

void shown_cell_masks16(const uint16_t* lo, const uint16_t* hi,
                        const std::pair<uint16_t, uint16_t>* runs, size_t n_runs, uint64_t* shown) {
  HWY_DYNAMIC_DISPATCH(ShownCellMasks16)(lo, hi, runs, n_runs, shown);
}

}  // namespace vista
#endif
