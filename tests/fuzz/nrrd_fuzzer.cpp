// libFuzzer target for the NRRD reader: any bytes either load or raise InputError.
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/error.h"
#include "io/nrrd.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vista::parse_nrrd(std::span(data, size), "/nonexistent-fuzz-dir", "fuzz.nrrd");
  } catch (const vista::InputError&) {
  }
  return 0;
}
