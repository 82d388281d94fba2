// Reads numbered raw slice files into one typed volume, converting byte order.
#include "io/raw_slices.h"

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <type_traits>
#include <vector>

#include "core/error.h"

namespace vista {

ScalarVolume read_raw_slices(const RawSliceStack& s) {
  const std::string where = s.directory.string();
  if (s.width < 2 || s.height < 2 || s.count < 2)
    throw InputError(where, "slice stacks need width, height and count of at least 2");
  const auto marker = s.pattern.find("{}");
  if (marker == std::string::npos)
    throw InputError(where, "slice pattern '" + s.pattern + "' has no {} for the slice number");
  const size_t bytes_per_voxel = s.type == VoxelType::u8 ? 1 : (s.type == VoxelType::u16 ? 2 : 4);
  const size_t slice_voxels = size_t(s.width) * s.height;
  const size_t slice_bytes = slice_voxels * bytes_per_voxel;

  ScalarVolume vol;
  vol.geometry = s.geometry;
  vol.geometry.dims = {s.width, s.height, s.count};
  // Every file is found and sized before the volume is allocated: a stack that cannot be read
  // costs no memory.
  std::vector<std::filesystem::path> paths;
  for (int n = 0; n < s.count; ++n) {
    std::string name = s.pattern;
    name.replace(marker, 2, std::to_string(s.first + n));
    paths.push_back(s.directory / name);
    std::error_code error;
    const auto size = std::filesystem::file_size(paths.back(), error);
    if (error) throw InputError(paths.back().string(), "cannot open slice file");
    if (size != slice_bytes)
      throw InputError(
          paths.back().string(),
          "slice has " + std::to_string(size) + " bytes; expected " + std::to_string(slice_bytes));
  }
  const bool swap = s.big_endian != (std::endian::native == std::endian::big);
  const size_t total = slice_voxels * s.count;
  // Read straight into the voxels and byte-swapped in place: one copy of the volume, not two.
  auto read = [&](auto tag) {
    using T = decltype(tag);
    using Word = std::conditional_t<sizeof(T) == 1, uint8_t,
                                    std::conditional_t<sizeof(T) == 2, uint16_t, uint32_t>>;
    std::vector<T> v(total);
    char* bytes = reinterpret_cast<char*>(v.data());
    for (int n = 0; n < s.count; ++n) {
      const std::string path = paths[size_t(n)].string();
      std::ifstream in(paths[size_t(n)], std::ios::binary);
      if (!in) throw InputError(path, "cannot open slice file");
      in.read(bytes + slice_bytes * size_t(n), std::streamsize(slice_bytes));
      if (!in) throw InputError(path, "read failed");
    }
    if (swap && sizeof(T) > 1)
      for (size_t i = 0; i < total; ++i) {
        Word w;
        std::memcpy(&w, &v[i], sizeof(T));
        if constexpr (sizeof(T) == 2) w = __builtin_bswap16(w);
        if constexpr (sizeof(T) == 4) w = __builtin_bswap32(w);
        std::memcpy(&v[i], &w, sizeof(T));
      }
    vol.voxels = std::move(v);
  };
  switch (s.type) {
    case VoxelType::u8:
      read(uint8_t{});
      break;
    case VoxelType::u16:
      read(uint16_t{});
      break;
    case VoxelType::f32:
      read(float{});
      break;
  }
  vol.validate(where);
  return vol;
}

}  // namespace vista
