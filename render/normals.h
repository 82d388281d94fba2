// Precomputed, quantised anatomy gradient directions (octahedral code, 16 bits per voxel).
#pragma once

#include <cstdint>
#include <glm/glm.hpp>
#include <vector>

#include "render/volume.h"

namespace vista {

// Code 0 is reserved for "no gradient" (flat regions); the direction it would name is one
// of the four octahedron corners that all stand for -z, so no direction is lost.
inline constexpr uint16_t kNoNormal = 0;
inline constexpr int kNormalCodeBits = 8;  // per octahedral axis
inline constexpr int kNormalTableSize = 1 << (2 * kNormalCodeBits);

// bits_per_axis below kNormalCodeBits quantises more coarsely (the accuracy knob the
// benchmarks measure); codes stay in the same table.
uint16_t encode_normal(const glm::dvec3& unit_direction, int bits_per_axis = kNormalCodeBits);
glm::dvec3 decode_normal(uint16_t code);

// Gradient directions of the anatomy at every voxel (central differences, one-sided at the
// faces), in patient space, pointing towards increasing value.
struct NormalVolume {
  std::vector<uint16_t> codes;
  static NormalVolume compute(const RenderVolume& volume, int bits_per_axis = kNormalCodeBits);
};

}  // namespace vista
