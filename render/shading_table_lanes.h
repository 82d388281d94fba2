// The shading table's rebuild in SIMD lanes: every normal code's diffuse and specular terms for
// both orientations, rounded as the scalar loop rounds them, a vector of codes at a time.
#pragma once

#include <cstddef>

namespace vista {

// A light's terms, fixed for the whole table: the direction towards it, the half vector, and
// the diffuse and specular weights (intensity included).
struct TableLight {
  double l[3], h[3];
  double diffuse, specular;
};

// For codes [first, last) of the octahedral normal codes (kNormalCodeBits per axis), four
// floats a code into out[4 (code - first) ...]: diffuse and specular along the decoded normal,
// then against it, with a Blinn exponent that is a whole number. Bit for bit what
// ShadingTable's scalar loop computes (the same operations in the same order, none fused),
// kNoNormal's entry included as if it were a normal (the caller overwrites it).
void shading_table_lanes(int first, int last, const TableLight* lights, size_t n_lights,
                         double ambient, unsigned exponent, float* out);

}  // namespace vista
