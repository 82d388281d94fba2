// libFuzzer target for the MetaImage reader: any bytes either load or raise InputError, and
// memory stays bounded (the reader refuses declared sizes it cannot back with data).
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/error.h"
#include "io/metaimage.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    // No directory: a detached data file name cannot reach the file system.
    vista::parse_metaimage(std::span(data, size), "/nonexistent-fuzz-dir", "fuzz.mha");
  } catch (const vista::InputError&) {
  }
  return 0;
}
