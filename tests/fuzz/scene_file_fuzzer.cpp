// libFuzzer target for the scene parser: any bytes either parse or raise InputError.
// Build: cmake -DVISTA_FUZZ=ON -DCMAKE_CXX_COMPILER=clang++ ..., run: ./scene_file_fuzzer
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "core/error.h"
#include "io/scene_file.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  try {
    vista::parse_scene(std::string_view(reinterpret_cast<const char*>(data), size), "fuzz.toml");
  } catch (const vista::InputError&) {
  }
  return 0;
}
