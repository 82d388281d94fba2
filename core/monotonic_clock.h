// The project's time base: int64 nanoseconds on the monotonic clock (DESIGN.md, conventions).
#pragma once

#include <chrono>
#include <cstdint>

namespace vista {

inline int64_t monotonic_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

}  // namespace vista
