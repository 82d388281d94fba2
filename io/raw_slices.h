// Headerless slice stacks (one file per slice), such as the Stanford CThead archive.
#pragma once

#include <filesystem>
#include <string>

#include "core/scalar_volume.h"

namespace vista {

struct RawSliceStack {
  std::filesystem::path directory;
  std::string pattern = "{}";  // file name; "{}" is replaced by the slice number
  int first = 1, count = 0;
  int width = 0, height = 0;
  VoxelType type = VoxelType::u16;
  bool big_endian = false;
  GridGeometry geometry;  // dims are filled from width, height and count
};

// Reads every slice; throws InputError naming the file when one is missing or has the wrong
// size. Slice n becomes z index (n - first).
ScalarVolume read_raw_slices(const RawSliceStack& stack);

}  // namespace vista
