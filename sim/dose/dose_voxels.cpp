// SIMD lanes over a line of voxels: gathers from the depth and aperture tables.
#include "sim/dose/dose_voxels.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sim/dose/dose_voxels.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

template <class D, class V>
V Lerp(D, V a, V b, V t) {
  return hn::MulAdd(hn::Sub(b, a), t, a);
}

// The largest float below n - 1: a coordinate clamped to it keeps its cell index at most n - 2
// (n - 1.000001 would round to n - 1 in float for n above a few hundred).
inline float Below(int n) {
  return std::nextafter(float(n - 1), 0.0f);
}

// Index and fraction of a clamped table coordinate.
template <class D, class DI, class V>
void Cell(D d, DI di, V f, float top, decltype(hn::Zero(DI()))* i, V* u) {
  const V c = hn::Min(hn::Max(f, hn::Zero(d)), hn::Set(d, top));
  *i = hn::ConvertTo(di, c);
  *u = hn::Sub(c, hn::ConvertTo(d, *i));
}

template <class D, class DI, class V>
V Aperture(D d, DI di, const ApertureTableView& t, V X, V Y, V q) {
  using VI = decltype(hn::Zero(di));
  VI ix, iy, iq;
  V ux, uy, uq;
  Cell(d, di, hn::Mul(hn::Add(X, hn::Set(d, t.half)), hn::Set(d, t.inv_h)), Below(t.n), &ix, &ux);
  Cell(d, di, hn::Mul(hn::Add(Y, hn::Set(d, t.half)), hn::Set(d, t.inv_h)), Below(t.n), &iy, &uy);
  if (t.levels > 1) {
    Cell(d, di, hn::Mul(hn::Sub(q, hn::Set(d, t.q0)), hn::Set(d, t.inv_dq)), Below(t.levels), &iq,
         &uq);
  } else {
    iq = hn::Zero(di);
    uq = hn::Zero(d);
  }
  const VI L = hn::Set(di, t.levels), row = hn::Set(di, t.n * t.levels), one = hn::Set(di, 1);
  const VI p = hn::Add(hn::Mul(hn::Add(hn::Mul(iy, hn::Set(di, t.n)), ix), L), iq);
  auto at = [&](VI idx) {
    return Lerp(d, hn::GatherIndex(d, t.v, idx), hn::GatherIndex(d, t.v, hn::Add(idx, one)), uq);
  };
  const V a = Lerp(d, at(p), at(hn::Add(p, L)), ux);
  const VI pr = hn::Add(p, row);
  const V b = Lerp(d, at(pr), at(hn::Add(pr, L)), ux);
  return Lerp(d, a, b, uy);
}

void DoseAlongLine(const VoxelModel& m, float z0, float x0, float y0, float dz, float dx, float dy,
                   int count, float* out) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  using V = decltype(hn::Zero(d));
  using VI = decltype(hn::Zero(di));
  const int N = int(hn::Lanes(d));
  const V lane = hn::Iota(d, 0.0f);
  const VI one = hn::Set(di, 1), samples = hn::Set(di, m.samples), rays = hn::Set(di, m.rays);
  const VI stride_b = hn::Set(di, m.rays * m.samples);
  for (int n0 = 0; n0 < count; n0 += N) {
    const V nn = hn::Add(lane, hn::Set(d, float(n0)));
    const V z = hn::MulAdd(nn, hn::Set(d, dz), hn::Set(d, z0));
    const V xs = hn::MulAdd(nn, hn::Set(d, dx), hn::Set(d, x0));
    const V ys = hn::MulAdd(nn, hn::Set(d, dy), hn::Set(d, y0));
    const auto ahead = hn::Gt(z, hn::Zero(d));  // behind the source: no dose
    // Kept finite in every lane (masked ones too) so no gather index is wild.
    const V sc = hn::Div(hn::Set(d, m.sad), hn::Max(z, hn::Set(d, 1e-3f)));
    const V X = hn::Mul(xs, sc), Y = hn::Mul(ys, sc);
    const V r = hn::Sqrt(hn::MulAdd(z, z, hn::MulAdd(xs, xs, hn::Mul(ys, ys))));
    // Depth: trilinear in the ray table.
    VI ia, ib, ik;
    V ua, ub, uk;
    const V rpm = hn::Set(d, m.rays_per_mm), half = hn::Set(d, m.half);
    Cell(d, di, hn::Mul(hn::Add(X, half), rpm), Below(m.rays), &ia, &ua);
    Cell(d, di, hn::Mul(hn::Add(Y, half), rpm), Below(m.rays), &ib, &ub);
    Cell(d, di, hn::Mul(hn::Sub(r, hn::Set(d, m.t0)), hn::Set(d, m.samples_per_mm)),
         Below(m.samples), &ik, &uk);
    // [row b][sample k][ray a]
    const VI base = hn::Add(hn::Mul(hn::Add(hn::Mul(ib, samples), ik), rays), ia);
    auto ray = [&](VI idx) {
      return Lerp(d, hn::GatherIndex(d, m.cum, idx), hn::GatherIndex(d, m.cum, hn::Add(idx, rays)),
                  uk);
    };
    const V d0 = Lerp(d, ray(base), ray(hn::Add(base, one)), ua);
    const VI base_b = hn::Add(base, stride_b);
    const V d1 = Lerp(d, ray(base_b), ray(hn::Add(base_b, one)), ua);
    const V depth = Lerp(d, d0, d1, ub);
    // Depth factors.
    VI id;
    V ud;
    Cell(d, di, hn::Mul(depth, hn::Set(d, m.per_mm)), float(m.factor_entries) - 2.0f, &id, &ud);
    const VI f0 = hn::Mul(id, hn::Set(di, 3)), f1 = hn::Add(f0, hn::Set(di, 3));
    auto factor = [&](int c) {
      const VI o = hn::Set(di, c);
      return Lerp(d, hn::GatherIndex(d, m.factors, hn::Add(f0, o)),
                  hn::GatherIndex(d, m.factors, hn::Add(f1, o)), ud);
    };
    const V mag = m.inverse_square ? sc : hn::Set(d, 1.0f);
    const V grow = hn::Mul(hn::Set(d, m.scatter_growth), depth);
    V lateral = hn::Mul(factor(0), Aperture(d, di, m.primary, X, Y,
                                            hn::Mul(hn::MulAdd(hn::Set(d, m.electron_growth), depth,
                                                               hn::Set(d, m.electron_sigma)),
                                                    mag)));
    if (m.scatter) {
      lateral = hn::MulAdd(
          factor(1),
          Aperture(d, di, m.near, X, Y, hn::Mul(hn::Add(hn::Set(d, m.sigma_near), grow), mag)),
          lateral);
      lateral = hn::MulAdd(
          factor(2),
          Aperture(d, di, m.far, X, Y, hn::Mul(hn::Add(hn::Set(d, m.sigma_far), grow), mag)),
          lateral);
    }
    const V horn =
        hn::MulAdd(hn::Set(d, m.horn_per_mm2), hn::MulAdd(X, X, hn::Mul(Y, Y)), hn::Set(d, 1.0f));
    const V dose = hn::Mul(hn::Mul(hn::Set(d, m.scale * m.gy_per_mu), hn::Mul(mag, mag)),
                           hn::Mul(lateral, horn));
    const V value = hn::IfThenElseZero(ahead, dose);
    if (n0 + N <= count) {
      hn::StoreU(value, d, out + n0);
    } else {
      HWY_ALIGN float tail[hn::MaxLanes(d)];
      hn::Store(value, d, tail);
      std::copy(tail, tail + (count - n0), out + n0);
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(DoseAlongLine);

void dose_along_line(const VoxelModel& m, float z0, float x0, float y0, float dz, float dx,
                     float dy, int count, float* out) {
  if (count <= 0) return;
  HWY_DYNAMIC_DISPATCH(DoseAlongLine)(m, z0, x0, y0, dz, dx, dy, count, out);
}

}  // namespace vista
#endif
