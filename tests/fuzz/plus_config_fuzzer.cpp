// libFuzzer target for the PLUS configuration reader: any bytes either load or raise InputError.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "io/plus_config.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vista::parse_plus_config(std::string_view(reinterpret_cast<const char*>(data), size),
                             "fuzz.xml");
  } catch (const vista::InputError&) {
  }
  return 0;
}
