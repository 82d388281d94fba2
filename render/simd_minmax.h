// Minimum and maximum of a run of floats: the inner loop of the brick min/max rebuild.
#pragma once

#include <cstddef>

namespace vista {

// Vectorised with Highway (SSE/AVX/NEON: whatever the build targets). n >= 1.
void minmax_run(const float* v, size_t n, float* lo, float* hi);
// The plain loop it must agree with exactly; kept as the reference the tests compare against.
void minmax_run_scalar(const float* v, size_t n, float* lo, float* hi);

// The same for the eight corners of a cell, in the ray caster's per-cell threshold test.
void corner_range(const float c[8], float* lo, float* hi);
void corner_range_scalar(const float c[8], float* lo, float* hi);

// Name of the instruction set dispatch uses on this CPU, for benchmark reports.
const char* simd_target();

}  // namespace vista
