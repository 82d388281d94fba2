// Highway with runtime dispatch: a packet of isosurface rays walked cell by cell in lanes, each
// stopping at the first cell it cannot prove holds no crossing.
#include "render/iso_skip_lanes.h"

#include <cmath>

#include "render/volume.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/iso_skip_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// Rounding allowed for, relative to the terms a value is made of: 16 times float's, since each
// position and crossing time below takes a few roundings of terms no larger than |q| + |d s| + 1.
constexpr float kRel = 1e-6f;
// Past this many cells a lane hands its ray to the scalar walk where it is.
constexpr int kMaxSteps = 1 << 14;

void IsoSkip(const IsoSkipGrid& g, const IsoSkipRays& rays, IsoSkipStops* out) {
  const hn::ScalableTag<float> df;
  const hn::RebindToSigned<decltype(df)> di;
  const hn::RebindToUnsigned<decltype(df)> du;
  using VF = hn::Vec<decltype(df)>;
  using VI = hn::Vec<decltype(di)>;
  using MF = hn::Mask<decltype(df)>;
  const int N = int(hn::Lanes(df));
  const VF zero = hn::Zero(df), one = hn::Set(df, 1.0f), inf = hn::Set(df, INFINITY);
  const VF rel = hn::Set(df, kRel), iso = hn::Set(df, g.iso), abs_iso = hn::Abs(iso);
  const VI seven = hn::Set(di, 7), i_zero = hn::Zero(di);
  const VI bricks_x = hn::Set(di, g.bricks[0]), bricks_y = hn::Set(di, g.bricks[1]);
  const uint32_t* solve_words = g.solve;

  for (int i0 = 0; i0 < kIsoSkipLanes; i0 += N) {
    const float* qp[3] = {rays.qx + i0, rays.qy + i0, rays.qz + i0};
    const float* dp[3] = {rays.dx + i0, rays.dy + i0, rays.dz + i0};
    const VF len = hn::LoadU(df, rays.len + i0);
    MF active = hn::Ge(len, zero);  // NaN too: no ray
    VF q[3], d[3], inv[3], E[3], t_next[3];
    MF moving[3], up[3];
    VI c[3], step[3], hi_cell[3], past_cell[3];
    VF q_max = zero, d_max = zero;
    for (int a = 0; a < 3; ++a) {
      q[a] = hn::LoadU(df, qp[a]);
      d[a] = hn::LoadU(df, dp[a]);
      moving[a] = hn::Gt(hn::Abs(d[a]), hn::Set(df, 1e-30f));
      up[a] = hn::Gt(d[a], zero);
      inv[a] = hn::IfThenElseZero(moving[a], hn::Div(one, d[a]));
      const VF q_terms = hn::Add(hn::Abs(q[a]), one);
      q_max = hn::Max(q_max, q_terms);
      d_max = hn::Max(d_max, hn::Abs(d[a]));
      // How far this axis' crossing times may lie from the scalar walk's (before the part that
      // grows with s, added where they are used).
      E[a] = hn::IfThenElseZero(moving[a], hn::Mul(hn::Mul(rel, q_terms), hn::Abs(inv[a])));
      // The first cell: on the near side of any face within rounding of q, so that the scalar
      // walk's first cell is this one or a later one.
      const VF back = hn::Mul(hn::Mul(hn::Set(df, 4.0f * kRel), q_terms),
                              hn::IfThenElse(up[a], one, hn::Neg(one)));
      const VF start = hn::Floor(hn::Sub(q[a], hn::IfThenElseZero(moving[a], back)));
      // A ray that never moves along this axis stays in the row of cells it starts in: where q
      // lies within rounding of a face, the scalar walk's row may be the other one, so the lane
      // leaves the ray to it. (One that moves too slowly to cross soon stops at its first step:
      // its crossing times' rounding then covers every other axis' crossing.)
      const MF on_face = hn::AndNot(moving[a], hn::Le(hn::Abs(hn::Sub(q[a], hn::Round(q[a]))),
                                                      hn::Mul(hn::Set(df, 4.0f * kRel), q_terms)));
      active = hn::AndNot(on_face, active);
      hi_cell[a] = hn::Set(di, g.cells[a] - 1);
      past_cell[a] = hn::Set(di, g.cells[a]);
      c[a] = hn::Min(hn::Max(hn::ConvertTo(di, start), i_zero), hi_cell[a]);
      step[a] = hn::IfThenElse(
          hn::RebindMask(di, moving[a]),
          hn::IfThenElse(hn::RebindMask(di, up[a]), hn::Set(di, 1), hn::Set(di, -1)), i_zero);
      t_next[a] = hn::IfThenElse(
          moving[a],
          hn::Mul(
              hn::Sub(hn::ConvertTo(df, hn::Add(c[a], hn::IfThenElseZero(hn::RebindMask(di, up[a]),
                                                                         hn::Set(di, 1)))),
                      q[a]),
              inv[a]),
          inf);
    }
    // The current cell's entry and how far it may lie from the scalar walk's; the same for the
    // cell before it (none yet: -infinity).
    VF s = zero, s_err = zero, pred = hn::Neg(inf), pred_err = zero;
    VF skip = hn::IfThenElse(active, inf, zero);
    VI side = i_zero, axis = hn::Set(di, -1), stop_side = i_zero, stop_axis = hn::Set(di, -1);
    VI stop_cell[3] = {i_zero, i_zero, i_zero};
    auto back_off = [&](const VF& at, const VF& err) {
      return hn::Max(hn::Sub(at, hn::Add(hn::Add(err, err), hn::Mul(rel, hn::Abs(at)))), zero);
    };
    for (int it = 0; it < kMaxSteps && !hn::AllFalse(df, active); ++it) {
      const VI b = hn::Add(hn::ShiftRight<3>(c[0]),
                           hn::Mul(bricks_x, hn::Add(hn::ShiftRight<3>(c[1]),
                                                     hn::Mul(bricks_y, hn::ShiftRight<3>(c[2])))));
      const VI bit = hn::Add(hn::And(c[0], seven), hn::Add(hn::ShiftLeft<3>(hn::And(c[1], seven)),
                                                           hn::ShiftLeft<6>(hn::And(c[2], seven))));
      const auto w =
          hn::GatherIndex(du, solve_words, hn::Add(hn::ShiftLeft<4>(b), hn::ShiftRight<5>(bit)));
      const auto bit_mask =
          hn::Shl(hn::Set(du, 1u), hn::BitCast(du, hn::And(bit, hn::Set(di, 31))));
      const MF solve = hn::RebindMask(df, hn::TestBit(w, bit_mask));

      // The axis the ray leaves the cell by, and how far that crossing may lie from the scalar's.
      const MF is_x = hn::And(hn::Le(t_next[0], t_next[1]), hn::Le(t_next[0], t_next[2]));
      const MF is_y = hn::AndNot(is_x, hn::Le(t_next[1], t_next[2]));
      const VF t_min = hn::Min(hn::Min(t_next[0], t_next[1]), t_next[2]);
      VF err[3];
      for (int a = 0; a < 3; ++a)
        err[a] = hn::IfThenElseZero(moving[a],
                                    hn::Add(E[a], hn::Mul(hn::Add(rel, rel), hn::Abs(t_next[a]))));
      const VF e_min = hn::IfThenElse(is_x, err[0], hn::IfThenElse(is_y, err[1], err[2]));

      MF cand = hn::And(active, solve);
      // The side each lane's cell showed where its cubic clears the isovalue: a solved cell that
      // holds no crossing, or (tested with them) one no surface crosses, all its corners on one
      // side. Testing every lane's cell whenever some lane has no side yet sends a fifth as many
      // rays back to the walk before their stop cell, but costs what it saves (measured).
      VI cleared_side = i_zero;
      if (!hn::AllFalse(df, cand)) {
        // The cubic along the ray over the cell's stretch, widened by the rounding of its ends:
        // clear of the isovalue where its Bernstein coefficients (from four samples) are, by
        // more than the samples' rounding.
        const VF s0 = hn::Sub(s, s_err);
        const VF s_end = hn::Min(t_min, len);
        const VF s1 = hn::Add(s_end, hn::Max(e_min, hn::Mul(rel, hn::Abs(len))));
        const VF h = hn::Mul(hn::Sub(s1, s0), hn::Set(df, 1.0f / 3.0f));
        // RenderVolume::cell_base.
        constexpr int kApron = RenderVolume::kApron, kApron2 = RenderVolume::kApron2;
        const VI base =
            hn::Add(hn::Mul(b, hn::Set(di, kApron2 * kApron)),
                    hn::Add(hn::And(c[0], seven),
                            hn::Add(hn::Mul(hn::And(c[1], seven), hn::Set(di, kApron)),
                                    hn::Mul(hn::And(c[2], seven), hn::Set(di, kApron2)))));
        VF v[8];
        if (g.u16) {
          // A corner and the next along x are adjacent 16-bit voxels: one 32-bit load each pair.
          const int32_t* vox = static_cast<const int32_t*>(g.voxels);
          for (int k = 0; k < 8; k += 2) {
            const VI at =
                hn::ShiftLeft<1>(hn::Add(base, hn::Set(di, RenderVolume::kBrickCorner[k])));
            const VI pair = hn::GatherOffset(di, vox, at);
            v[k] = hn::ConvertTo(df, hn::And(pair, hn::Set(di, 0xFFFF)));
            v[k + 1] =
                hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, pair))));
          }
        } else {
          const float* vox = static_cast<const float*>(g.voxels);
          for (int k = 0; k < 8; ++k)
            v[k] =
                hn::GatherIndex(df, vox, hn::Add(base, hn::Set(di, RenderVolume::kBrickCorner[k])));
        }
        VF lo = v[0], hi = v[0];
        for (int k = 1; k < 8; ++k) lo = hn::Min(lo, v[k]), hi = hn::Max(hi, v[k]);
        VF dx[4];
        for (int k = 0; k < 4; ++k) dx[k] = hn::Sub(v[2 * k + 1], v[2 * k]);
        VF local[3];
        for (int a = 0; a < 3; ++a) local[a] = hn::Sub(q[a], hn::ConvertTo(df, c[a]));
        VF f[4];
        for (int j = 0; j < 4; ++j) {
          const VF sj = hn::MulAdd(hn::Set(df, float(j)), h, s0);
          const VF x = hn::MulAdd(d[0], sj, local[0]), y = hn::MulAdd(d[1], sj, local[1]),
                   z = hn::MulAdd(d[2], sj, local[2]);
          const VF e0 = hn::MulAdd(x, dx[0], v[0]), e1 = hn::MulAdd(x, dx[1], v[2]),
                   e2 = hn::MulAdd(x, dx[2], v[4]), e3 = hn::MulAdd(x, dx[3], v[6]);
          const VF f0 = hn::MulAdd(y, hn::Sub(e1, e0), e0), f1 = hn::MulAdd(y, hn::Sub(e3, e2), e2);
          f[j] = hn::MulAdd(z, hn::Sub(f1, f0), f0);
        }
        const VF sixth = hn::Set(df, 1.0f / 6.0f);
        const VF b1 =
            hn::Mul(hn::Add(hn::MulAdd(hn::Set(df, -5.0f), f[0], hn::Mul(hn::Set(df, 18.0f), f[1])),
                            hn::MulAdd(hn::Set(df, -9.0f), f[2], hn::Add(f[3], f[3]))),
                    sixth);
        const VF b2 = hn::Mul(
            hn::Add(hn::MulAdd(hn::Set(df, 2.0f), f[0], hn::Mul(hn::Set(df, -9.0f), f[1])),
                    hn::MulAdd(hn::Set(df, 18.0f), f[2], hn::Mul(hn::Set(df, -5.0f), f[3]))),
            sixth);
        const VF b_lo = hn::Min(hn::Min(f[0], f[3]), hn::Min(b1, b2));
        const VF b_hi = hn::Max(hn::Max(f[0], f[3]), hn::Max(b1, b2));
        // A sample's error: its position's rounding times the slope, which no axis' exceeds the
        // corners' spread, and the interpolation's own; the Bernstein coefficients weigh the
        // samples by at most 34 / 6.
        const VF reach = hn::Add(hn::Abs(s0), hn::Abs(s1));
        const VF dp_err = hn::Mul(rel, hn::MulAdd(d_max, reach, q_max));
        const VF sample_err = hn::MulAdd(
            hn::Mul(hn::Set(df, 3.0f), dp_err), hn::Sub(hi, lo),
            hn::Mul(hn::Set(df, 4.0f * kRel), hn::Add(hn::Add(hn::Abs(lo), hn::Abs(hi)), abs_iso)));
        const VF margin = hn::Mul(hn::Set(df, 6.0f), sample_err);
        const MF above = hn::Gt(hn::Sub(b_lo, margin), iso);
        const MF below = hn::Lt(hn::Add(b_hi, margin), iso);
        cand = hn::AndNot(hn::Or(above, below), cand);
        cleared_side =
            hn::IfThenElse(hn::RebindMask(di, above), hn::Set(di, 1),
                           hn::IfThenElse(hn::RebindMask(di, below), hn::Set(di, -1), i_zero));
      }
      // Another axis' crossing within rounding of this one: the scalar walk may take the cells
      // about the edge in another order.
      MF near[3];
      for (int a = 0; a < 3; ++a)
        near[a] = hn::Le(hn::Sub(t_next[a], t_min), hn::Add(err[a], e_min));
      const MF ends = hn::Gt(t_min, hn::Add(len, hn::Max(e_min, hn::Mul(rel, hn::Abs(len)))));
      const MF ambiguous =
          hn::AndNot(ends, hn::Or(hn::And(near[0], near[1]),
                                  hn::Or(hn::And(near[0], near[2]), hn::And(near[1], near[2]))));
      // A candidate cell is the scalar walk's from the cell before it (which carries the sides
      // in); an ambiguous exit, from this cell.
      skip = hn::IfThenElse(cand, back_off(pred, pred_err), skip);
      const MF amb_only = hn::AndNot(cand, hn::And(active, ambiguous));
      skip = hn::IfThenElse(amb_only, back_off(s, s_err), skip);
      const MF stopping = hn::And(active, hn::Or(cand, ambiguous));
      const auto stop_i = hn::RebindMask(di, stopping);
      for (int a = 0; a < 3; ++a) stop_cell[a] = hn::IfThenElse(stop_i, c[a], stop_cell[a]);
      stop_axis = hn::IfThenElse(stop_i, axis, stop_axis);
      stop_side = hn::IfThenElse(stop_i, side, stop_side);
      // A cell a surface cannot cross leaves the side as it was (its corners on the face it
      // shares with the cell before lie on that side).
      side = hn::IfThenElse(hn::Eq(cleared_side, i_zero), side, cleared_side);
      active = hn::AndNot(hn::Or(cand, ambiguous), active);
      active = hn::AndNot(ends, active);  // past the span: no crossing (skip stays infinite)

      // On to the next cell: every lane, kept inside the grid, so that the cells (and the loads
      // they make) never wait for the loads before them; the lanes done keep their results.
      const MF which[3] = {is_x, is_y, hn::Not(hn::Or(is_x, is_y))};
      MF inside = active;
      for (int a = 0; a < 3; ++a) {
        const VI next = hn::Add(c[a], hn::IfThenElseZero(hn::RebindMask(di, which[a]), step[a]));
        inside = hn::And(inside, hn::RebindMask(df, hn::And(hn::Gt(next, hn::Set(di, -1)),
                                                            hn::Lt(next, past_cell[a]))));
        c[a] = hn::Min(hn::Max(next, i_zero), hi_cell[a]);
        const VF face = hn::ConvertTo(
            df, hn::Add(c[a], hn::IfThenElseZero(hn::RebindMask(di, up[a]), hn::Set(di, 1))));
        t_next[a] = hn::IfThenElse(which[a], hn::Mul(hn::Sub(face, q[a]), inv[a]), t_next[a]);
      }
      active = inside;  // a lane leaving the grid has met nothing
      pred = hn::IfThenElse(active, s, pred);
      pred_err = hn::IfThenElse(active, s_err, pred_err);
      s = t_min;
      s_err = e_min;
      axis =
          hn::IfThenElse(hn::RebindMask(di, is_x), i_zero,
                         hn::IfThenElse(hn::RebindMask(di, is_y), hn::Set(di, 1), hn::Set(di, 2)));
    }
    // Lanes still walking after the last step go to the scalar walk from the cell before.
    skip = hn::IfThenElse(active, back_off(pred, pred_err), skip);
    stop_side = hn::IfThenElseZero(hn::RebindMask(di, hn::Not(active)), stop_side);
    hn::StoreU(skip, df, out->from + i0);
    for (int a = 0; a < 3; ++a) hn::StoreU(stop_cell[a], di, out->cell[a] + i0);
    hn::StoreU(stop_axis, di, out->axis + i0);
    hn::StoreU(stop_side, di, out->side + i0);
  }
}

// NOLINTNEXTLINE(google-readability-namespace-comments)
}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {
HWY_EXPORT(IsoSkip);

void iso_skip(const IsoSkipGrid& grid, const IsoSkipRays& rays, IsoSkipStops* stops) {
  HWY_DYNAMIC_DISPATCH(IsoSkip)(grid, rays, stops);
}
}  // namespace vista
#endif
