// OpenIGTLink TRANSFORM content (a tracked tool's pose as PlusServer sends it, e.g. device
// "ProbeToTracker"): twelve big-endian float32, the 3x3 block column by column, then the
// translation. Pure and allocation-free.
#pragma once

#include <cmath>
#include <cstdint>
#include <glm/mat4x4.hpp>
#include <span>

#include "io/niu/igtl_codec.h"

namespace vista::igtl {

inline constexpr size_t kTransformContentSize = 48;

void encode_transform(const glm::dmat4& m, std::span<uint8_t, kTransformContentSize> out);
// bad_content unless the content is exactly 48 bytes of finite numbers. The matrix is taken as
// sent (a tracker's rotation up to round-off; callers orthonormalise where they interpolate).
Status decode_transform(std::span<const uint8_t> content, glm::dmat4* m);

// An OpenIGTLink timestamp (seconds in the upper 32 bits, 2^-32 s in the lower) in seconds.
inline double timestamp_seconds(uint64_t t) {
  return double(t >> 32) + double(t & 0xffffffffu) * (1.0 / 4294967296.0);
}
// The same in integer nanoseconds (the fraction rounded down), exact where a double is not.
inline int64_t timestamp_ns(uint64_t t) {
  return int64_t(t >> 32) * 1'000'000'000 + int64_t(((t & 0xffffffffu) * 1'000'000'000) >> 32);
}
// Seconds (0 to 2^32) as an OpenIGTLink timestamp, the fraction rounded down.
inline uint64_t timestamp_from_seconds(double s) {
  const double whole = std::floor(s);
  return (uint64_t(whole) << 32) | uint64_t((s - whole) * 4294967296.0);
}

}  // namespace vista::igtl
