// Highway with runtime dispatch: the isosurface stop cells' single crossings, solved in lanes
// with ray_cubic_crossings' arithmetic (trilinear.cpp), operation for operation.
#include "render/iso_root_lanes.h"

#include <cmath>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/iso_root_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void IsoFirstRoots(const IsoRootCells& in, float iso_value, IsoRoots* out) {
  const hn::ScalableTag<double> d;
  using V = hn::Vec<decltype(d)>;
  using M = hn::Mask<decltype(d)>;
  const int N = int(hn::Lanes(d));
  const V zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);
  const V iso = hn::Set(d, double(iso_value)), abs_iso = hn::Abs(iso);
  const V inf = hn::Set(d, HUGE_VAL);
  for (int i0 = 0; i0 < kIsoSkipLanes; i0 += N) {
    const V len = hn::LoadU(d, in.len + i0), side = hn::LoadU(d, in.side + i0);
    M ok = hn::Ge(len, zero);  // !(s_end >= 0): no root, as the scalar returns
    ok = hn::And(ok, hn::Lt(len, inf));
    V c[8];
    V lo = inf, hi = hn::Neg(inf);
    for (int k = 0; k < 8; ++k) {
      c[k] = hn::LoadU(d, in.corner[k] + i0);
      ok = hn::And(ok, hn::Lt(hn::Abs(c[k]), inf));  // NaN and infinities: the scalar's
      lo = hn::Min(lo, c[k]);
      hi = hn::Max(hi, c[k]);
    }
    // side_without_solving (not at the eye): a range the isovalue does not straddle is carried.
    ok = hn::AndNot(hn::Or(hn::Ge(lo, iso), hn::Lt(hi, iso)), ok);
    // crossing_tolerance(max(-lo, hi), iso).
    const V tolerance = hn::Mul(hn::Set(d, 1e-10), hn::Add(hn::Max(hn::Neg(lo), hi), abs_iso));

    // trilinear_along_ray, in its order of operations.
    const V k0 = c[0], k1 = hn::Sub(c[1], c[0]), k2 = hn::Sub(c[2], c[0]), k3 = hn::Sub(c[4], c[0]);
    const V k4 = hn::Add(hn::Sub(hn::Sub(c[3], c[2]), c[1]), c[0]);
    const V k5 = hn::Add(hn::Sub(hn::Sub(c[5], c[4]), c[1]), c[0]);
    const V k6 = hn::Add(hn::Sub(hn::Sub(c[6], c[4]), c[2]), c[0]);
    const V k7 = hn::Sub(
        hn::Add(hn::Add(hn::Add(hn::Sub(hn::Sub(hn::Sub(c[7], c[6]), c[5]), c[3]), c[4]), c[2]),
                c[1]),
        c[0]);
    const V ua = hn::LoadU(d, in.p0[0] + i0), va = hn::LoadU(d, in.p0[1] + i0),
            wa = hn::LoadU(d, in.p0[2] + i0);
    const V ub = hn::LoadU(d, in.d[0] + i0), vb = hn::LoadU(d, in.d[1] + i0),
            wb = hn::LoadU(d, in.d[2] + i0);
    const auto mul = [](V a, V b) { return hn::Mul(a, b); };
    const auto add = [](V a, V b) { return hn::Add(a, b); };
    V a0 = add(k0, mul(k1, ua));
    a0 = add(a0, mul(k2, va));
    a0 = add(a0, mul(k3, wa));
    a0 = add(a0, mul(mul(k4, ua), va));
    a0 = add(a0, mul(mul(k5, ua), wa));
    a0 = add(a0, mul(mul(k6, va), wa));
    a0 = add(a0, mul(mul(mul(k7, ua), va), wa));
    V a1 = add(mul(k1, ub), mul(k2, vb));
    a1 = add(a1, mul(k3, wb));
    a1 = add(a1, mul(k4, add(mul(ua, vb), mul(ub, va))));
    a1 = add(a1, mul(k5, add(mul(ua, wb), mul(ub, wa))));
    a1 = add(a1, mul(k6, add(mul(va, wb), mul(vb, wa))));
    a1 = add(a1,
             mul(k7, add(add(mul(mul(ub, va), wa), mul(mul(ua, vb), wa)), mul(mul(ua, va), wb))));
    V a2 = add(mul(mul(k4, ub), vb), mul(mul(k5, ub), wb));
    a2 = add(a2, mul(mul(k6, vb), wb));
    a2 = add(a2,
             mul(k7, add(add(mul(mul(ua, vb), wb), mul(mul(ub, va), wb)), mul(mul(ub, vb), wa))));
    const V a3 = mul(mul(mul(k7, ub), vb), wb);
    ok = hn::And(ok, hn::Lt(hn::Abs(a0), inf));
    ok = hn::And(ok, hn::Lt(hn::Abs(a1), inf));
    ok = hn::And(ok, hn::Lt(hn::Abs(a2), inf));
    ok = hn::And(ok, hn::Lt(hn::Abs(a3), inf));
    const auto f = [&](V s) { return add(mul(add(mul(add(mul(a3, s), a2), s), a1), s), a0); };
    const V three_a3 = mul(hn::Set(d, 3.0), a3), two_a2 = mul(hn::Set(d, 2.0), a2);
    const auto derivative = [&](V s) { return add(mul(add(mul(three_a3, s), two_a2), s), a1); };

    // bernstein_range: a cell clear of the isovalue on the carried side holds no root.
    const V c1 = mul(a1, len), c2 = mul(mul(a2, len), len), c3 = mul(mul(mul(a3, len), len), len);
    const V third = hn::Set(d, 1.0 / 3.0);
    const V b1 = add(a0, mul(c1, third));
    const V b2 = add(a0, mul(add(mul(hn::Set(d, 2.0), c1), c2), third));
    const V b3 = add(add(add(a0, c1), c2), c3);
    const V b_lo = hn::Min(hn::Min(a0, b1), hn::Min(b2, b3));
    const V b_hi = hn::Max(hn::Max(a0, b1), hn::Max(b2, b3));
    const V b_margin =
        mul(hn::Set(d, 1e-9),
            add(add(add(add(hn::Abs(a0), hn::Abs(c1)), hn::Abs(c2)), hn::Abs(c3)), one));
    const M clear_above = hn::Gt(hn::Sub(b_lo, b_margin), iso);
    const M clear_below = hn::AndNot(clear_above, hn::Lt(hn::Add(b_hi, b_margin), iso));
    const M side_up = hn::Gt(side, zero);
    ok = hn::AndNot(hn::Or(hn::And(clear_above, side_up), hn::AndNot(side_up, clear_below)), ok);

    // critical_points' test that f' keeps one sign over the cell: else the scalar splits it.
    {
      const V a = three_a3, b = two_a2, cc = a1;
      const V d0 = cc, d1 = add(mul(add(mul(a, len), b), len), cc);
      const V margin =
          mul(hn::Set(d, 1e-8), add(mul(add(mul(hn::Abs(a), len), hn::Abs(b)), len), hn::Abs(cc)));
      const M one_sign = hn::And(hn::Gt(hn::Min(hn::Abs(d0), hn::Abs(d1)), margin),
                                 hn::Not(hn::Xor(hn::Gt(d0, zero), hn::Gt(d1, zero))));
      const V two_a_vertex = hn::Neg(b), two_a_end = mul(mul(hn::Set(d, 2.0), a), len);
      const M a_up = hn::Gt(a, zero);
      const M out_up = hn::Or(hn::Le(two_a_vertex, zero), hn::Ge(two_a_vertex, two_a_end));
      const M out_down = hn::Or(hn::Ge(two_a_vertex, zero), hn::Le(two_a_vertex, two_a_end));
      const M vertex_out =
          hn::Or(hn::Eq(a, zero), hn::Or(hn::And(a_up, out_up), hn::AndNot(a_up, out_down)));
      ok = hn::And(ok, hn::And(one_sign, vertex_out));
    }

    // The one piece [0, len]: the carried side trusted within the tolerance, a crossing at the
    // entry face left to the scalar, and a side change at the end a root.
    V ga = hn::Sub(f(zero), iso);
    const M near = hn::Le(hn::Abs(ga), tolerance);
    ga = hn::IfThenElse(
        near, hn::IfThenElse(side_up, zero, hn::Sub(hn::Neg(tolerance), hn::Set(d, 1e-300))), ga);
    const M prev_up = hn::Or(hn::And(near, side_up), hn::AndNot(near, hn::Ge(ga, zero)));
    ok = hn::AndNot(hn::Xor(prev_up, side_up), ok);
    const V gb = hn::Sub(f(len), iso);
    ok = hn::AndNot(hn::Not(hn::Xor(hn::Ge(gb, zero), prev_up)), ok);

    // refine_root(f, iso, 0, len, ga, gb): safeguarded Newton from the chord, lane by lane.
    V root = len;  // gb == 0: the root is the knot
    M busy = hn::And(ok, hn::Ne(gb, zero));
    if (!hn::AllFalse(d, busy)) {
      V r_lo = zero, r_hi = len;
      const M rising = hn::Lt(ga, zero);
      const V chord = add(zero, mul(hn::Sub(len, zero), hn::Div(ga, hn::Sub(ga, gb))));
      V s = hn::IfThenElse(hn::And(hn::Gt(chord, r_lo), hn::Lt(chord, r_hi)), chord,
                           mul(half, add(r_lo, r_hi)));
      for (int it = 0; it < 60 && !hn::AllFalse(d, busy); ++it) {
        const V g = hn::Sub(f(s), iso);
        const M exact = hn::And(busy, hn::Eq(g, zero));
        root = hn::IfThenElse(exact, s, root);
        busy = hn::AndNot(exact, busy);
        const M below = hn::Not(hn::Xor(hn::Lt(g, zero), rising));
        r_lo = hn::IfThenElse(below, s, r_lo);
        r_hi = hn::IfThenElse(below, r_hi, s);
        const V dg = derivative(s);
        const V mid = mul(half, add(r_lo, r_hi));
        V next = hn::IfThenElse(hn::Ne(dg, zero), hn::Sub(s, hn::Div(g, dg)), mid);
        next = hn::IfThenElse(hn::And(hn::Gt(next, r_lo), hn::Lt(next, r_hi)), next, mid);
        const M done = hn::And(
            busy,
            hn::Or(hn::Le(hn::Abs(hn::Sub(next, s)), mul(hn::Set(d, 1e-12), add(one, hn::Abs(s)))),
                   hn::Le(hn::Sub(r_hi, r_lo), mul(hn::Set(d, 1e-13), add(one, r_hi)))));
        root = hn::IfThenElse(done, next, root);
        busy = hn::AndNot(done, busy);
        s = hn::IfThenElse(busy, next, s);
      }
      root = hn::IfThenElse(busy, s, root);  // 60 steps: the scalar's last point
    }
    hn::StoreU(root, d, out->s + i0);
    hn::StoreU(hn::IfThenElseZero(ok, one), d, out->solved + i0);
    hn::StoreU(hn::IfThenElseZero(hn::Gt(derivative(root), zero), one), d, out->rising + i0);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(IsoFirstRoots);

void iso_first_roots(const IsoRootCells& cells, float iso, IsoRoots* roots) {
  HWY_DYNAMIC_DISPATCH(IsoFirstRoots)(cells, iso, roots);
}

}  // namespace vista
#endif  // HWY_ONCE
