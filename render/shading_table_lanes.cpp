// Highway with runtime dispatch: the shading table's codes decoded and lit a vector at a time.
#include "render/shading_table_lanes.h"

#include <algorithm>

#include "render/normals.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/shading_table_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void ShadingTableLanes(int first, int last, const TableLight* lights, size_t n_lights,
                       double ambient, unsigned exponent, float* out) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<float, decltype(d)> df;
  using V = hn::Vec<decltype(d)>;
  const int N = int(hn::Lanes(d));
  constexpr int kLevels = (1 << kNormalCodeBits) - 1;
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), two = hn::Set(d, 2.0);
  const V levels = hn::Set(d, double(kLevels)), minus_one = hn::Set(d, -1.0);
  // std::max(0.0, e) and sign_not_zero, as the scalar code takes them (signed zeros included).
  auto max0 = [&](V e) { return hn::IfThenElse(hn::Lt(zero, e), e, zero); };
  auto sign = [&](V v) { return hn::IfThenElse(hn::Ge(v, zero), one, minus_one); };
  HWY_ALIGN float terms[4][HWY_MAX_BYTES / sizeof(double)];
  int code = first;
  // A vector of codes shares its row (code >> bits) where it does not cross one: one at a time
  // where it would.
  auto lit = [&](int c0, int count) {
    const V x = hn::Sub(hn::Mul(hn::Div(hn::Iota(d, double(c0 & kLevels)), levels), two), one);
    const V y =
        hn::Sub(hn::Mul(hn::Div(hn::Set(d, double(c0 >> kNormalCodeBits)), levels), two), one);
    V nx = x, ny = y;
    const V nz = hn::Sub(hn::Sub(one, hn::Abs(x)), hn::Abs(y));
    const auto folded = hn::Lt(nz, zero);
    nx = hn::IfThenElse(folded, hn::Mul(hn::Sub(one, hn::Abs(y)), sign(x)), nx);
    ny = hn::IfThenElse(folded, hn::Mul(hn::Sub(one, hn::Abs(x)), sign(y)), ny);
    const V len2 = hn::Add(hn::Add(hn::Mul(nx, nx), hn::Mul(ny, ny)), hn::Mul(nz, nz));
    const V inv = hn::Div(one, hn::Sqrt(len2));
    const V n[3] = {hn::Mul(nx, inv), hn::Mul(ny, inv), hn::Mul(nz, inv)};
    V diff[2] = {hn::Set(d, ambient), hn::Set(d, ambient)}, spec[2] = {zero, zero};
    for (size_t i = 0; i < n_lights; ++i) {
      const TableLight& L = lights[i];
      auto dot = [&](const double* v) {
        return hn::Add(hn::Add(hn::Mul(n[0], hn::Set(d, v[0])), hn::Mul(n[1], hn::Set(d, v[1]))),
                       hn::Mul(n[2], hn::Set(d, v[2])));
      };
      const V ndl = dot(L.l), ndh = dot(L.h);
      for (int side = 0; side < 2; ++side) {
        const V dl = side ? hn::Neg(ndl) : ndl, e = side ? hn::Neg(ndh) : ndh;
        const auto lit_side = hn::Not(hn::Le(dl, zero));  // as `d <= 0: skip` reads it
        diff[side] = hn::IfThenElse(
            lit_side, hn::Add(diff[side], hn::Mul(hn::Set(d, L.diffuse), dl)), diff[side]);
        V r = one, b = max0(e);
        for (unsigned k = exponent; k; k >>= 1, b = hn::Mul(b, b))
          if (k & 1u) r = hn::Mul(r, b);
        spec[side] = hn::IfThenElse(
            lit_side, hn::Add(spec[side], hn::Mul(hn::Set(d, L.specular), r)), spec[side]);
      }
    }
    hn::Store(hn::DemoteTo(df, diff[0]), df, terms[0]);
    hn::Store(hn::DemoteTo(df, spec[0]), df, terms[1]);
    hn::Store(hn::DemoteTo(df, diff[1]), df, terms[2]);
    hn::Store(hn::DemoteTo(df, spec[1]), df, terms[3]);
    float* o = out + 4 * size_t(c0 - first);
    for (int j = 0; j < count; ++j)
      for (int t = 0; t < 4; ++t) o[4 * j + t] = terms[t][j];
  };
  while (code < last) {
    const int row_end = (code | kLevels) + 1;  // the first code of the next row
    const int n = std::min({N, last - code, row_end - code});
    lit(code, n);
    code += n;
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(ShadingTableLanes);

void shading_table_lanes(int first, int last, const TableLight* lights, size_t n_lights,
                         double ambient, unsigned exponent, float* out) {
  HWY_DYNAMIC_DISPATCH(ShadingTableLanes)(first, last, lights, n_lights, ambient, exponent, out);
}

}  // namespace vista
#endif
