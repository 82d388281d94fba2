// Highway with runtime dispatch: each function is compiled for every target Highway builds
// (SSE4, AVX2, AVX-512, NEON, ...) and the best one the CPU has is called.
#include "render/simd_minmax.h"

#include <algorithm>
#include <vector>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/simd_minmax.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void MinmaxRun(const float* v, size_t n, float* lo, float* hi) {
  const hn::ScalableTag<float> d;
  const size_t lanes = hn::Lanes(d);
  size_t i = 0;
  float mn = v[0], mx = v[0];
  if (n >= lanes) {
    auto vmin = hn::LoadU(d, v), vmax = vmin;
    for (i = lanes; i + lanes <= n; i += lanes) {
      const auto x = hn::LoadU(d, v + i);
      vmin = hn::Min(vmin, x);
      vmax = hn::Max(vmax, x);
    }
    mn = hn::GetLane(hn::MinOfLanes(d, vmin));
    mx = hn::GetLane(hn::MaxOfLanes(d, vmax));
  }
  for (; i < n; ++i) {
    mn = std::min(mn, v[i]);
    mx = std::max(mx, v[i]);
  }
  *lo = mn;
  *hi = mx;
}

void CornerRange(const float* c, float* lo, float* hi) {
#if HWY_TARGET == HWY_SCALAR
  MinmaxRun(c, 8, lo, hi);
#else
  const hn::FixedTag<float, 4> d;  // two halves of four: every vector target has them
  const auto a = hn::LoadU(d, c), b = hn::LoadU(d, c + 4);
  *lo = hn::GetLane(hn::MinOfLanes(d, hn::Min(a, b)));
  *hi = hn::GetLane(hn::MaxOfLanes(d, hn::Max(a, b)));
#endif
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(MinmaxRun);
HWY_EXPORT(CornerRange);

void minmax_run(const float* v, size_t n, float* lo, float* hi) {
  HWY_DYNAMIC_DISPATCH(MinmaxRun)(v, n, lo, hi);
}

void corner_range(const float c[8], float* lo, float* hi) {
  HWY_DYNAMIC_DISPATCH(CornerRange)(c, lo, hi);
}

const char* simd_target() {
  // The best target both compiled in and supported by this CPU: what dispatch picks.
  const std::vector<int64_t> targets = hwy::SupportedAndGeneratedTargets();
  return targets.empty() ? "scalar" : hwy::TargetName(targets.front());
}

}  // namespace vista
#endif
