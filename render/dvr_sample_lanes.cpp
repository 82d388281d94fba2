// Highway with runtime dispatch: DVR samples' blends, transfer lookups and shading in lanes.
#include "render/dvr_sample_lanes.h"

#include "render/volume.h"

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "render/dvr_sample_lanes.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

void SampleDvrSteps(const DvrSampleSource& src, const DvrStepRun& r, const DvrQueuedStep* steps,
                    int n, DvrSampleBatch* out) {
  const hn::ScalableTag<double> d;
  const hn::Rebind<float, decltype(d)> df;
  const hn::Rebind<int32_t, decltype(d)> di;
  const hn::Rebind<uint32_t, decltype(d)> du;
  // 16-bit voxels whose byte offsets fit 32 bits are gathered in lanes.
  const bool gather16 =
      src.grid->holds_u16() && src.grid->bricked_voxel_count() * 2 < (size_t(1) << 31);
  const int32_t* vox16 = static_cast<const int32_t*>(src.grid->bricked_voxels());
  const int bricks_x = src.grid->bricks().bricks.x, bricks_y = src.grid->bricks().bricks.y;
  constexpr int kMaxLanes = HWY_MAX_BYTES / sizeof(double);
  const int lanes = int(hn::Lanes(d));
  const TransferFunction::LutView lut = src.transfer->lut();
  const auto zero = hn::Zero(d), one = hn::Set(d, 1.0), half = hn::Set(d, 0.5);
  const auto h = hn::Set(d, r.h), t_in = hn::Set(d, r.t_in), t_out = hn::Set(d, r.t_out);
  for (int base = 0; base < n; base += lanes) {
    // Lanes past the last sample repeat it, so every lane reads memory that exists.
    HWY_ALIGN double k_lanes[kMaxLanes];
    HWY_ALIGN int32_t cell[3][kMaxLanes];
    for (int i = 0; i < lanes; ++i) {
      const DvrQueuedStep& q = steps[std::min(base + i, n - 1)];
      k_lanes[i] = q.k;
      for (int a = 0; a < 3; ++a) cell[a][i] = q.cell[a];
    }
    const auto k = hn::Load(d, k_lanes);
    // DvrSteps::mid, then the point and its local coordinates in the cell, clamped into
    // [0, 1], as the walk and dvr_sample compute them.
    const auto begin = hn::Add(t_in, hn::Mul(k, h));
    const auto end = hn::Min(hn::Add(t_in, hn::Mul(hn::Add(k, one), h)), t_out);
    const auto mid = hn::Mul(half, hn::Add(begin, end));
    hn::Vec<decltype(d)> u[3];
    for (int a = 0; a < 3; ++a) {
      const auto p = hn::Add(hn::Set(d, r.o[a]), hn::Mul(hn::Set(d, r.d[a]), mid));
      u[a] = hn::Min(hn::Max(hn::Sub(p, hn::PromoteTo(d, hn::Load(di, cell[a]))), zero), one);
    }
    hn::Vec<decltype(d)> c[8];
    if (gather16) {
      // A cell's corner and the next along x are adjacent 16-bit voxels of its brick's block:
      // one 32-bit gather each pair, the same whole numbers as cell_corners reads.
      HWY_ALIGN int32_t at[kMaxLanes];
      for (int i = 0; i < lanes; ++i) {
        const int x = cell[0][i], y = cell[1][i], z = cell[2][i];
        const int brick = (x >> 3) + bricks_x * ((y >> 3) + bricks_y * (z >> 3));
        // RenderVolume::cell_base, in 32 bits (its size_t arithmetic measured 3 % slower here).
        at[i] = 2 * (brick * RenderVolume::kApron2 * RenderVolume::kApron + (x & 7) +
                     RenderVolume::kApron * (y & 7) + RenderVolume::kApron2 * (z & 7));
      }
      const auto offsets = hn::Load(di, at);
      for (int q = 0; q < 8; q += 2) {
        const auto pair = hn::GatherOffset(
            di, vox16, hn::Add(offsets, hn::Set(di, 2 * RenderVolume::kBrickCorner[q])));
        c[q] = hn::PromoteTo(d, hn::ConvertTo(df, hn::And(pair, hn::Set(di, 0xFFFF))));
        c[q + 1] = hn::PromoteTo(
            d, hn::ConvertTo(df, hn::BitCast(di, hn::ShiftRight<16>(hn::BitCast(du, pair)))));
      }
    } else {
      HWY_ALIGN float corner[8][kMaxLanes];
      for (int i = 0; i < lanes; ++i) {
        float cc[8];
        src.grid->cell_corners(cell[0][i], cell[1][i], cell[2][i], cc);
        for (int q = 0; q < 8; ++q) corner[q][i] = cc[q];
      }
      for (int q = 0; q < 8; ++q) c[q] = hn::PromoteTo(d, hn::Load(df, corner[q]));
    }
    auto lerp = [](auto a, auto b, auto t) { return hn::Add(a, hn::Mul(hn::Sub(b, a), t)); };
    // trilinear()
    const auto x0 = lerp(c[0], c[1], u[0]), x1 = lerp(c[2], c[3], u[0]);
    const auto x2 = lerp(c[4], c[5], u[0]), x3 = lerp(c[6], c[7], u[0]);
    const auto value = hn::DemoteTo(df, lerp(lerp(x0, x1, u[1]), lerp(x2, x3, u[1]), u[2]));
    // TransferFunction::lookup
    auto x = hn::Mul(hn::Sub(value, hn::Set(df, lut.lo)), hn::Set(df, lut.inv_step));
    x = hn::Min(hn::Max(x, hn::Zero(df)), hn::Set(df, float(lut.size - 1)));
    const auto i0 = hn::ConvertTo(di, x);
    const auto i1 = hn::Min(hn::Add(i0, hn::Set(di, 1)), hn::Set(di, lut.size - 1));
    const auto f = hn::Sub(x, hn::ConvertTo(df, i0));
    // The two entries of each lane, read one lane at a time (cheaper than gathers here).
    HWY_ALIGN int32_t entry_lanes[2][kMaxLanes];
    hn::Store(i0, di, entry_lanes[0]);
    hn::Store(i1, di, entry_lanes[1]);
    HWY_ALIGN float entry_terms[2][4][kMaxLanes];
    for (int i = 0; i < lanes; ++i)
      for (int e = 0; e < 2; ++e) {
        const float* t = lut.entries + size_t(entry_lanes[e][i]) * 4;
        for (int term = 0; term < 4; ++term) entry_terms[e][term][i] = t[term];
      }
    hn::Vec<decltype(df)> a[4], b[4];
    for (int term = 0; term < 4; ++term) {
      a[term] = hn::Load(df, entry_terms[0][term]);
      b[term] = hn::Load(df, entry_terms[1][term]);
    }
    auto red = lerp(a[0], b[0], f), green = lerp(a[1], b[1], f), blue = lerp(a[2], b[2], f);
    const auto extinction = lerp(a[3], b[3], f);
    const auto lit = hn::Gt(extinction, hn::Zero(df));
    if (src.normals && !hn::AllFalse(df, lit)) {
      // trilinear_gradient(), then its side against the ray (glm::dot's order of sums).
      const auto k1 = hn::Sub(c[1], c[0]), k2 = hn::Sub(c[2], c[0]), k3 = hn::Sub(c[4], c[0]);
      const auto k4 = hn::Add(hn::Sub(hn::Sub(c[3], c[2]), c[1]), c[0]);
      const auto k5 = hn::Add(hn::Sub(hn::Sub(c[5], c[4]), c[1]), c[0]);
      const auto k6 = hn::Add(hn::Sub(hn::Sub(c[6], c[4]), c[2]), c[0]);
      const auto k7 = hn::Sub(
          hn::Add(hn::Add(hn::Add(hn::Sub(hn::Sub(hn::Sub(c[7], c[6]), c[5]), c[3]), c[4]), c[2]),
                  c[1]),
          c[0]);
      auto axis = [&](auto ka, auto kb, auto kc, auto ub, auto uc) {
        return hn::Add(hn::Add(hn::Add(ka, hn::Mul(kb, ub)), hn::Mul(kc, uc)),
                       hn::Mul(hn::Mul(k7, ub), uc));
      };
      const auto gx = axis(k1, k4, k5, u[1], u[2]);
      const auto gy = axis(k2, k4, k6, u[0], u[2]);
      const auto gz = axis(k3, k5, k6, u[0], u[1]);
      const auto along_d =
          hn::Add(hn::Add(hn::Mul(gx, hn::Set(d, r.d[0])), hn::Mul(gy, hn::Set(d, r.d[1]))),
                  hn::Mul(gz, hn::Set(d, r.d[2])));
      // Rising: the opposite side's terms, two floats on in the entry.
      const auto side =
          hn::DemoteTo(di, hn::IfThenElseZero(hn::Gt(along_d, zero), hn::Set(d, 2.0)));
      // Each corner's terms on the lane's side, read one lane at a time (on this machine a
      // gather of them costs more than the loads).
      HWY_ALIGN int32_t side_lanes[kMaxLanes];
      hn::Store(side, di, side_lanes);
      HWY_ALIGN float corner_terms[2][8][kMaxLanes];
      const float* terms = src.table->terms();
      for (int i = 0; i < lanes; ++i) {
        uint16_t codes[8];
        src.normals->cell_codes({cell[0][i], cell[1][i], cell[2][i]}, codes);
        for (int q = 0; q < 8; ++q) {
          const float* t = terms + size_t(codes[q]) * 4 + size_t(side_lanes[i]);
          corner_terms[0][q][i] = t[0];
          corner_terms[1][q][i] = t[1];
        }
      }
      // table_shading(): the corners' terms weighted by the trilinear weights, in float.
      auto diffuse = hn::Zero(df), specular = hn::Zero(df);
      const hn::Vec<decltype(d)> w_axis[3][2] = {
          {hn::Sub(one, u[0]), u[0]}, {hn::Sub(one, u[1]), u[1]}, {hn::Sub(one, u[2]), u[2]}};
      for (int q = 0; q < 8; ++q) {
        const auto w = hn::DemoteTo(df, hn::Mul(hn::Mul(w_axis[0][q & 1], w_axis[1][(q >> 1) & 1]),
                                                w_axis[2][(q >> 2) & 1]));
        diffuse = hn::Add(diffuse, hn::Mul(w, hn::Load(df, corner_terms[0][q])));
        specular = hn::Add(specular, hn::Mul(w, hn::Load(df, corner_terms[1][q])));
      }
      // lit()
      red = hn::IfThenElse(lit, hn::Add(hn::Mul(red, diffuse), specular), red);
      green = hn::IfThenElse(lit, hn::Add(hn::Mul(green, diffuse), specular), green);
      blue = hn::IfThenElse(lit, hn::Add(hn::Mul(blue, diffuse), specular), blue);
    }
    HWY_ALIGN float lanes_out[4][kMaxLanes];
    hn::Store(red, df, lanes_out[0]);
    hn::Store(green, df, lanes_out[1]);
    hn::Store(blue, df, lanes_out[2]);
    hn::Store(extinction, df, lanes_out[3]);
    for (int i = 0; i < lanes && base + i < n; ++i) {
      out->r[base + i] = lanes_out[0][i];
      out->g[base + i] = lanes_out[1][i];
      out->b[base + i] = lanes_out[2][i];
      out->extinction[base + i] = lanes_out[3][i];
    }
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(SampleDvrSteps);

void sample_dvr_steps(const DvrSampleSource& source, const DvrStepRun& run,
                      const DvrQueuedStep* steps, int n, DvrSampleBatch* out) {
  HWY_DYNAMIC_DISPATCH(SampleDvrSteps)(source, run, steps, n, out);
}

}  // namespace vista
#endif
