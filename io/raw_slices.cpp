// Reads numbered raw slice files into one typed volume, converting byte order.
#include "io/raw_slices.h"

#include <bit>
#include <cstring>
#include <fstream>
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
  std::vector<uint8_t> raw(slice_bytes * s.count);
  for (int n = 0; n < s.count; ++n) {
    std::string name = s.pattern;
    name.replace(marker, 2, std::to_string(s.first + n));
    const auto path = s.directory / name;
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    if (!in) throw InputError(path.string(), "cannot open slice file");
    const auto size = size_t(in.tellg());
    if (size != slice_bytes)
      throw InputError(path.string(), "slice has " + std::to_string(size) + " bytes; expected " +
                                          std::to_string(slice_bytes));
    in.seekg(0);
    in.read(reinterpret_cast<char*>(raw.data() + slice_bytes * n), std::streamsize(slice_bytes));
    if (!in) throw InputError(path.string(), "read failed");
  }
  const bool swap = s.big_endian != (std::endian::native == std::endian::big);
  const size_t total = slice_voxels * s.count;
  auto decode = [&](auto tag) {
    using T = decltype(tag);
    std::vector<T> v(total);
    for (size_t i = 0; i < total; ++i) {
      uint8_t b[sizeof(T)];
      std::memcpy(b, raw.data() + i * sizeof(T), sizeof(T));
      if (swap)
        for (size_t k = 0; k < sizeof(T) / 2; ++k) std::swap(b[k], b[sizeof(T) - 1 - k]);
      std::memcpy(&v[i], b, sizeof(T));
    }
    vol.voxels = std::move(v);
  };
  switch (s.type) {
    case VoxelType::u8:
      decode(uint8_t{});
      break;
    case VoxelType::u16:
      decode(uint16_t{});
      break;
    case VoxelType::f32:
      decode(float{});
      break;
  }
  vol.validate(where);
  return vol;
}

}  // namespace vista
