// Highway with runtime dispatch: a brick slice's cells classified a vector at a time.
#include "render/slice_masks.h"

#include <cstring>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/slice_masks.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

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

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(IsoSliceMasks);
HWY_EXPORT(ShownSliceMask);

void iso_slice_masks(const float* lo, const float* hi, float iso, uint64_t* inside,
                     uint64_t* solve) {
  HWY_DYNAMIC_DISPATCH(IsoSliceMasks)(lo, hi, iso, inside, solve);
}

uint64_t shown_slice_mask(const float* lo, const float* hi, const std::pair<float, float>* runs,
                          size_t n_runs) {
  return HWY_DYNAMIC_DISPATCH(ShownSliceMask)(lo, hi, runs, n_runs);
}

}  // namespace vista
#endif
