// Big-endian stores and loads for the OpenIGTLink codecs (network byte order, any alignment).
#pragma once

#include <cstdint>
#include <cstring>

namespace vista::igtl {

template <typename T>
inline void put_be(uint8_t* p, T v) {
  for (size_t k = 0; k < sizeof(T); ++k) p[k] = uint8_t(uint64_t(v) >> (8 * (sizeof(T) - 1 - k)));
}
template <typename T>
inline T get_be(const uint8_t* p) {
  uint64_t v = 0;
  for (size_t k = 0; k < sizeof(T); ++k) v = (v << 8) | p[k];
  return T(v);
}
inline void put_be_float(uint8_t* p, float f) {
  uint32_t u;
  std::memcpy(&u, &f, 4);
  put_be<uint32_t>(p, u);
}
inline float get_be_float(const uint8_t* p) {
  const uint32_t u = get_be<uint32_t>(p);
  float f;
  std::memcpy(&f, &u, 4);
  return f;
}
inline void put_be_double(uint8_t* p, double d) {
  uint64_t u;
  std::memcpy(&u, &d, 8);
  put_be<uint64_t>(p, u);
}
inline double get_be_double(const uint8_t* p) {
  const uint64_t u = get_be<uint64_t>(p);
  double d;
  std::memcpy(&d, &u, 8);
  return d;
}

}  // namespace vista::igtl
