// Highway with runtime dispatch: the positions, cells and mask bits of DVR steps in lanes.
#include "render/dvr_step_scan.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/dvr_step_scan.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

int ScanDvrSteps(const DvrStepRun& r, double k0, double t_end, uint8_t* shown_offsets,
                 uint16_t* shown_cells, int* n_shown) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<int32_t, decltype(d)> di;
  const size_t lanes = hn::Lanes(d);
  const auto one = hn::Set(d, 1.0), half = hn::Set(d, 0.5), h = hn::Set(d, r.h);
  const auto t_in = hn::Set(d, r.t_in), t_out = hn::Set(d, r.t_out), end_t = hn::Set(d, t_end);
  const auto seven = hn::Set(di, 7);
  HWY_ALIGN int32_t bits[HWY_MAX_BYTES / sizeof(double)];
  int n = 0, steps = 0;
  for (int base = 0; base < kDvrStepScan; base += int(lanes)) {
    const auto k = hn::Add(hn::Set(d, k0 + double(base)), hn::Iota(d, 0.0));
    // DvrSteps::mid: 0.5 (begin + end), end cut at t_out.
    const auto begin = hn::Add(t_in, hn::Mul(k, h));
    const auto end = hn::Min(hn::Add(t_in, hn::Mul(hn::Add(k, one), h)), t_out);
    const auto mid = hn::Mul(half, hn::Add(begin, end));
    // Middles rise with k, so the steps before t_end are the first lanes.
    const int valid = int(hn::CountTrue(d, hn::Lt(mid, end_t)));
    auto cell_of = [&](int a) {
      const auto p = hn::Add(hn::Set(d, r.o[a]), hn::Mul(hn::Set(d, r.d[a]), mid));
      const auto c = hn::DemoteTo(di, hn::Floor(p));
      return hn::And(hn::Min(hn::Max(c, hn::Set(di, r.lo[a])), hn::Set(di, r.hi[a])), seven);
    };
    const auto bit =
        hn::Add(hn::Add(cell_of(0), hn::ShiftLeft<3>(cell_of(1))), hn::ShiftLeft<6>(cell_of(2)));
    hn::Store(bit, di, bits);
    for (int i = 0; i < valid; ++i) {
      shown_offsets[n] = uint8_t(base + i);
      shown_cells[n] = uint16_t(bits[i]);
      n += int((r.shown[bits[i] >> 6] >> (bits[i] & 63)) & 1u);
    }
    steps += valid;
    if (valid < int(lanes)) break;
  }
  *n_shown = n;
  return steps;
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(ScanDvrSteps);

int scan_dvr_steps(const DvrStepRun& run, double k0, double t_end,
                   uint8_t shown_offsets[kDvrStepScan], uint16_t shown_cells[kDvrStepScan],
                   int* n_shown) {
  return HWY_DYNAMIC_DISPATCH(ScanDvrSteps)(run, k0, t_end, shown_offsets, shown_cells, n_shown);
}

}  // namespace vista
#endif
