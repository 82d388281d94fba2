// libFuzzer target for the YUV4MPEG2 reader: any bytes either parse or raise InputError, and
// memory stays bounded (a frame is allocated only when its bytes are there).
#include <cstddef>
#include <cstdint>
#include <span>

#include "core/error.h"
#include "io/y4m_video.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vista::parse_y4m(std::span(data, size), "fuzz.y4m");
  } catch (const vista::InputError&) {
  }
  return 0;
}
