// Minimum and maximum of a run of floats: the brick min/max rebuild and the per-cell threshold
// test. Measured (bench/render_bench BM_MinMaxRun, BM_CornerRange): for runs of 8 or 9 the
// Highway versions are slower than the scalar loops (dispatch and the cross-lane reduction
// cost more than they save), so the renderer calls the scalar ones; the SIMD versions stay,
// tested equal, for the ray-packet inner loops that will pay for them.
#pragma once

#include <cstddef>

namespace vista {

// Vectorised with Highway (SSE/AVX/NEON: whatever the build targets). n >= 1.
void minmax_run(const float* v, size_t n, float* lo, float* hi);
// The plain loop it must agree with exactly; inline, so the hot paths pay no call.
inline void minmax_run_scalar(const float* v, size_t n, float* lo, float* hi) {
  float mn = v[0], mx = v[0];
  for (size_t i = 1; i < n; ++i) {
    mn = v[i] < mn ? v[i] : mn;
    mx = v[i] > mx ? v[i] : mx;
  }
  *lo = mn;
  *hi = mx;
}

// The same for the eight corners of a cell, in the ray caster's per-cell threshold test.
void corner_range(const float c[8], float* lo, float* hi);
inline void corner_range_scalar(const float c[8], float* lo, float* hi) {
  minmax_run_scalar(c, 8, lo, hi);
}

// Name of the instruction set dispatch uses on this CPU, for benchmark reports.
const char* simd_target();

}  // namespace vista
