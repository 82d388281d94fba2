// Highway with runtime dispatch: premultiplied RGBA floats over a background, clamped and
// quantised exactly as image.cpp's scalar loop does (no fused multiply-adds: see CMakeLists).
#include "render/resolve_lanes.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/resolve_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// std::clamp(v, 0, 1): v < 0 gives 0, 1 < v gives 1, anything else (NaN included) v.
template <class D, class V>
V ClampAsStd(D d, V v) {
  const auto zero = hn::Zero(d), one = hn::Set(d, 1.0f);
  return hn::IfThenElse(hn::Lt(v, zero), zero, hn::IfThenElse(hn::Lt(one, v), one, v));
}

// quantise(): the clamped value times 255, plus one half, truncated.
template <class D, class V>
auto Quantise(D d, V v) {
  const hn::Rebind<int32_t, D> di;
  const hn::Rebind<uint8_t, D> du8;
  const auto scaled = hn::Add(hn::Mul(ClampAsStd(d, v), hn::Set(d, 255.0f)), hn::Set(d, 0.5f));
  return hn::DemoteTo(du8, hn::ConvertTo(di, scaled));
}

template <class Background>
int ResolveRow(const glm::vec4* row, int count, Background&& background, uint8_t* out) {
  const hn::ScalableTag<float> d;
  const hn::Rebind<uint8_t, decltype(d)> du8;
  const int lanes = int(hn::Lanes(d));
  const float* in = &row[0].x;
  int x = 0;
  for (; x + lanes <= count; x += lanes) {
    hn::Vec<decltype(d)> r, g, b, a;
    hn::LoadInterleaved4(d, in + 4 * x, r, g, b, a);
    hn::Vec<decltype(d)> br, bg, bb, keep;
    background(d, x, ClampAsStd(d, a), br, bg, bb, keep);
    hn::StoreInterleaved3(Quantise(d, hn::Add(r, hn::Mul(br, keep))),
                          Quantise(d, hn::Add(g, hn::Mul(bg, keep))),
                          Quantise(d, hn::Add(b, hn::Mul(bb, keep))), du8, out + 3 * x);
  }
  return x;
}

int ResolveRowColour(const glm::vec4* row, int count, const glm::vec3& background, uint8_t* out) {
  // c = p + background * (1 - clamp(a)), as glm's vec3 arithmetic takes it channel by channel.
  return ResolveRow(
      row, count,
      [&](auto d, int, auto a, auto& br, auto& bg, auto& bb, auto& keep) {
        br = hn::Set(d, background.x);
        bg = hn::Set(d, background.y);
        bb = hn::Set(d, background.z);
        keep = hn::Sub(hn::Set(d, 1.0f), a);
      },
      out);
}

int ResolveRowImage(const glm::vec4* row, int count, const uint8_t* background, uint8_t* out) {
  // p + float(b) * ((1 - clamp(a)) / 255).
  return ResolveRow(
      row, count,
      [&](auto d, int x, auto a, auto& br, auto& bg, auto& bb, auto& keep) {
        const hn::Rebind<uint8_t, decltype(d)> du8;
        const hn::Rebind<int32_t, decltype(d)> di;
        hn::Vec<decltype(du8)> r8, g8, b8;
        hn::LoadInterleaved3(du8, background + 3 * x, r8, g8, b8);
        br = hn::ConvertTo(d, hn::PromoteTo(di, r8));
        bg = hn::ConvertTo(d, hn::PromoteTo(di, g8));
        bb = hn::ConvertTo(d, hn::PromoteTo(di, b8));
        keep = hn::Div(hn::Sub(hn::Set(d, 1.0f), a), hn::Set(d, 255.0f));
      },
      out);
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(ResolveRowColour);
HWY_EXPORT(ResolveRowImage);

int resolve_row_lanes(const glm::vec4* row, int count, const glm::vec3& background, uint8_t* out) {
  return HWY_DYNAMIC_DISPATCH(ResolveRowColour)(row, count, background, out);
}

int resolve_row_lanes(const glm::vec4* row, int count, const uint8_t* background, uint8_t* out) {
  return HWY_DYNAMIC_DISPATCH(ResolveRowImage)(row, count, background, out);
}

}  // namespace vista
#endif
