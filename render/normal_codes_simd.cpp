// Highway with runtime dispatch: the gradient pass's per-voxel arithmetic in double lanes.
#include "render/normal_codes_simd.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/normal_codes_simd.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// In double, as the scalar pass: the codes must be the same (see normals.cpp for each step).
void EncodeGradientRow(const GradientRow& r, uint16_t* codes, bool* redo) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<float, decltype(d)> df;
  const size_t lanes = hn::Lanes(d);
  const auto zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);
  const auto levels = hn::Set(d, 255.0);
  const double* m = r.to_patient;
  for (size_t x = 0; x < 8; x += lanes) {
    const auto xl = hn::PromoteTo(d, hn::LoadU(df, r.x_lo + x));
    const auto xh = hn::PromoteTo(d, hn::LoadU(df, r.x_hi + x));
    const auto yl = hn::PromoteTo(d, hn::LoadU(df, r.y_lo + x));
    const auto yh = hn::PromoteTo(d, hn::LoadU(df, r.y_hi + x));
    const auto zl = hn::PromoteTo(d, hn::LoadU(df, r.z_lo + x));
    const auto zh = hn::PromoteTo(d, hn::LoadU(df, r.z_hi + x));
    const auto px = hn::Mul(hn::Sub(xh, xl), hn::LoadU(d, r.inv_span_x + x));
    const auto py = hn::Mul(hn::Sub(yh, yl), hn::Set(d, r.inv_span_y));
    const auto pz = hn::Mul(hn::Sub(zh, zl), hn::Set(d, r.inv_span_z));
    const auto flat = hn::And(hn::Eq(px, zero), hn::And(hn::Eq(py, zero), hn::Eq(pz, zero)));
    const auto magnitude =
        hn::Max(hn::Max(hn::Max(one, hn::Abs(xl)), hn::Max(hn::Abs(xh), hn::Abs(yl))),
                hn::Max(hn::Max(hn::Abs(yh), hn::Abs(zl)), hn::Abs(zh)));
    const auto noise = hn::Mul(hn::Set(d, 1e-6), magnitude);
    const auto len2 = hn::Add(hn::Add(hn::Mul(px, px), hn::Mul(py, py)), hn::Mul(pz, pz));
    const auto strong = hn::Gt(len2, hn::Mul(noise, noise));
    auto row = [&](int i) {
      return hn::Add(
          hn::Add(hn::Mul(hn::Set(d, m[3 * i]), px), hn::Mul(hn::Set(d, m[3 * i + 1]), py)),
          hn::Mul(hn::Set(d, m[3 * i + 2]), pz));
    };
    const auto gx = row(0), gy = row(1), gz = row(2);
    const auto l1 = hn::Add(hn::Add(hn::Abs(gx), hn::Abs(gy)), hn::Abs(gz));
    const auto finite = hn::And(hn::Gt(l1, zero), hn::Le(l1, hn::Set(d, 1.7976931348623157e308)));
    const auto ux = hn::Div(gx, l1), uy = hn::Div(gy, l1);
    // The lower hemisphere folded over the diagonals; sign_not_zero(v) is +1 for v >= 0.
    auto sign_not_zero = [&](const decltype(ux)& v) {
      return hn::IfThenElse(hn::Ge(v, zero), one, hn::Neg(one));
    };
    const auto lower = hn::Lt(gz, zero);
    const auto fx =
        hn::IfThenElse(lower, hn::Mul(hn::Sub(one, hn::Abs(uy)), sign_not_zero(ux)), ux);
    const auto fy =
        hn::IfThenElse(lower, hn::Mul(hn::Sub(one, hn::Abs(ux)), sign_not_zero(uy)), uy);
    auto tie = hn::FirstN(d, 0);
    auto quantise = [&](const decltype(ux)& u) {
      const auto level = hn::Max(zero, hn::Mul(hn::Add(hn::Mul(u, half), half), levels));
      const auto whole = hn::Floor(level), frac = hn::Sub(level, whole);
      tie = hn::Or(
          tie, hn::And(hn::Ne(u, zero), hn::Lt(hn::Abs(hn::Sub(frac, half)), hn::Set(d, 1e-9))));
      const auto q = hn::Add(whole, hn::IfThenElseZero(hn::Ge(frac, half), one));
      return hn::Min(hn::Max(q, zero), levels);
    };
    const auto qx = quantise(fx), qy = quantise(fy);
    auto code = hn::Add(qx, hn::Mul(qy, hn::Set(d, 256.0)));
    // (0, 0) is the reserved code; the same -z corner is also (0, 255).
    code = hn::IfThenElse(hn::Eq(code, zero), hn::Set(d, 255.0 * 256.0), code);
    const auto none = hn::Or(flat, hn::Not(hn::And(strong, finite)));
    code = hn::IfThenZeroElse(none, code);
    tie = hn::AndNot(none, tie);
    HWY_ALIGN double c[8], t[8];
    hn::Store(code, d, c);
    hn::Store(hn::IfThenElseZero(tie, one), d, t);
    for (size_t i = 0; i < lanes && x + i < 8; ++i) {
      codes[x + i] = uint16_t(c[i]);
      redo[x + i] = t[i] != 0.0;
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(EncodeGradientRow);

void encode_gradient_row(const GradientRow& row, uint16_t codes[8], bool redo[8]) {
  HWY_DYNAMIC_DISPATCH(EncodeGradientRow)(row, codes, redo);
}

}  // namespace vista
#endif
