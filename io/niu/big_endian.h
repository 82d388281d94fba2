// Big-endian stores and loads for the OpenIGTLink codecs (network byte order, any alignment).
#pragma once

#include <bit>
#include <cstdint>
#include <type_traits>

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
// IEEE floats travel as the integer of their bits.
template <typename F>
inline void put_be_real(uint8_t* p, F f) {
  using U = std::conditional_t<sizeof(F) == 4, uint32_t, uint64_t>;
  put_be<U>(p, std::bit_cast<U>(f));
}
template <typename F>
inline F get_be_real(const uint8_t* p) {
  using U = std::conditional_t<sizeof(F) == 4, uint32_t, uint64_t>;
  return std::bit_cast<F>(get_be<U>(p));
}
inline void put_be_float(uint8_t* p, float f) {
  put_be_real(p, f);
}
inline float get_be_float(const uint8_t* p) {
  return get_be_real<float>(p);
}
inline void put_be_double(uint8_t* p, double d) {
  put_be_real(p, d);
}
inline double get_be_double(const uint8_t* p) {
  return get_be_real<double>(p);
}

}  // namespace vista::igtl
