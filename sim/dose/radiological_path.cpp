// Lockstep ray tracing of radiological path: one SIMD lane per ray, eight gathers per sample.
#include "sim/dose/radiological_path.h"

#include <algorithm>
#include <cstdint>

#undef HWY_TARGET_INCLUDE
#define HWY_TARGET_INCLUDE "sim/dose/radiological_path.cpp"
#include <hwy/foreach_target.h>  // IWYU pragma: keep
#include <hwy/highway.h>

HWY_BEFORE_NAMESPACE();
namespace vista {
namespace HWY_NAMESPACE {
namespace hn = hwy::HWY_NAMESPACE;

// One ray without vectors (the bundle's remainder), the same arithmetic as a lane.
void TraceOne(const float* rho, const glm::ivec3& dims, const float o[3], const float s[3], int k0,
              int k1, float half_step, float* sums, size_t stride) {
  const int32_t sy = dims.x, sz = dims.x * dims.y;
  float sum = 0.0f, prev = 0.0f;
  for (int k = k0; k <= k1; ++k) {
    float u[3], f[3];
    int32_t c[3];
    bool inside = true;
    for (int a = 0; a < 3; ++a) {
      u[a] = o[a] + s[a] * float(k);
      const float top = float(dims[a] - 1);
      inside = inside && u[a] >= 0.0f && u[a] <= top;
      const float cl = std::clamp(u[a], 0.0f, top);
      c[a] = std::min(int32_t(cl), dims[a] - 2);
      f[a] = cl - float(c[a]);
    }
    float r = 0.0f;
    if (inside) {
      const float* q = rho + c[0] + sy * c[1] + sz * c[2];
      const float c00 = q[0] + (q[1] - q[0]) * f[0], c10 = q[sy] + (q[sy + 1] - q[sy]) * f[0];
      const float c01 = q[sz] + (q[sz + 1] - q[sz]) * f[0],
                  c11 = q[sz + sy] + (q[sz + sy + 1] - q[sz + sy]) * f[0];
      const float c0 = c00 + (c10 - c00) * f[1], c1 = c01 + (c11 - c01) * f[1];
      r = c0 + (c1 - c0) * f[2];
    }
    if (k > 0) sum += (prev + r) * half_step;
    prev = r;
    sums[size_t(k - k0) * stride] = sum;
  }
}

void TraceBundle(const float* rho, const glm::ivec3& dims, const RayBundle& b, int k0, int k1,
                 float step_mm, float* sums) {
  const hn::ScalableTag<float> d;
  const hn::RebindToSigned<decltype(d)> di;
  const size_t N = hn::Lanes(d);
  const float half_step = 0.5f * step_mm;
  const auto zero = hn::Zero(d), hs = hn::Set(d, half_step);
  const auto top_x = hn::Set(d, float(dims.x - 1)), top_y = hn::Set(d, float(dims.y - 1)),
             top_z = hn::Set(d, float(dims.z - 1));
  const auto cell_x = hn::Set(di, dims.x - 2), cell_y = hn::Set(di, dims.y - 2),
             cell_z = hn::Set(di, dims.z - 2);
  const int32_t sy = dims.x, sz = dims.x * dims.y;
  const auto vsy = hn::Set(di, sy), vsz = hn::Set(di, sz), one = hn::Set(di, 1);
  size_t r = 0;
  for (; r + N <= b.rays; r += N) {
    const auto ox = hn::LoadU(d, b.origin[0] + r), oy = hn::LoadU(d, b.origin[1] + r),
               oz = hn::LoadU(d, b.origin[2] + r);
    const auto sx = hn::LoadU(d, b.step[0] + r), syv = hn::LoadU(d, b.step[1] + r),
               szv = hn::LoadU(d, b.step[2] + r);
    auto sum = zero, prev = zero;
    for (int k = k0; k <= k1; ++k) {
      const auto kk = hn::Set(d, float(k));
      const auto ux = hn::MulAdd(sx, kk, ox), uy = hn::MulAdd(syv, kk, oy),
                 uz = hn::MulAdd(szv, kk, oz);
      const auto inside = hn::And(hn::And(hn::And(hn::Ge(ux, zero), hn::Le(ux, top_x)),
                                          hn::And(hn::Ge(uy, zero), hn::Le(uy, top_y))),
                                  hn::And(hn::Ge(uz, zero), hn::Le(uz, top_z)));
      // Clamped before indexing so that no lane gathers outside the grid.
      const auto cx = hn::Min(hn::Max(ux, zero), top_x), cy = hn::Min(hn::Max(uy, zero), top_y),
                 cz = hn::Min(hn::Max(uz, zero), top_z);
      const auto ix = hn::Min(hn::ConvertTo(di, cx), cell_x),
                 iy = hn::Min(hn::ConvertTo(di, cy), cell_y),
                 iz = hn::Min(hn::ConvertTo(di, cz), cell_z);
      const auto fx = hn::Sub(cx, hn::ConvertTo(d, ix)), fy = hn::Sub(cy, hn::ConvertTo(d, iy)),
                 fz = hn::Sub(cz, hn::ConvertTo(d, iz));
      const auto base = hn::Add(ix, hn::Add(hn::Mul(iy, vsy), hn::Mul(iz, vsz)));
      const auto by = hn::Add(base, vsy), bz = hn::Add(base, vsz), byz = hn::Add(by, vsz);
      auto lerp = [&](auto a, auto c, auto t) { return hn::MulAdd(hn::Sub(c, a), t, a); };
      const auto c00 =
          lerp(hn::GatherIndex(d, rho, base), hn::GatherIndex(d, rho, hn::Add(base, one)), fx);
      const auto c10 =
          lerp(hn::GatherIndex(d, rho, by), hn::GatherIndex(d, rho, hn::Add(by, one)), fx);
      const auto c01 =
          lerp(hn::GatherIndex(d, rho, bz), hn::GatherIndex(d, rho, hn::Add(bz, one)), fx);
      const auto c11 =
          lerp(hn::GatherIndex(d, rho, byz), hn::GatherIndex(d, rho, hn::Add(byz, one)), fx);
      const auto value =
          hn::IfThenElseZero(inside, lerp(lerp(c00, c10, fy), lerp(c01, c11, fy), fz));
      if (k > 0) sum = hn::MulAdd(hn::Add(prev, value), hs, sum);
      prev = value;
      hn::StoreU(sum, d, sums + size_t(k - k0) * b.rays + r);
    }
  }
  for (; r < b.rays; ++r) {
    const float o[3] = {b.origin[0][r], b.origin[1][r], b.origin[2][r]};
    const float s[3] = {b.step[0][r], b.step[1][r], b.step[2][r]};
    TraceOne(rho, dims, o, s, k0, k1, half_step, sums + r, b.rays);
  }
}

}  // namespace HWY_NAMESPACE
}  // namespace vista
HWY_AFTER_NAMESPACE();

#if HWY_ONCE
namespace vista {

HWY_EXPORT(TraceBundle);

void trace_radiological_paths(const float* density, const glm::ivec3& dims, const RayBundle& bundle,
                              int k0, int k1, float step_mm, float* sums) {
  if (k1 < k0 || bundle.rays == 0) return;
  HWY_DYNAMIC_DISPATCH(TraceBundle)(density, dims, bundle, k0, k1, step_mm, sums);
}

}  // namespace vista
#endif
