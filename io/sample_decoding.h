// Shared by the MetaImage and NRRD readers: typed samples from bytes, and bounded inflation.
#pragma once

#include <cstdint>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/scalar_volume.h"

namespace vista {

// Largest volume any loader will allocate, so a header claiming absurd sizes is refused
// before memory is touched.
inline constexpr uint64_t kMaxVolumeBytes = uint64_t(8) << 30;

enum class SampleType { i8, u8, i16, u16, i32, u32, f32, f64 };
size_t sample_bytes(SampleType t);

// Samples as a volume's voxels: u8 and u16 are kept, every other type becomes float. NaN or
// infinite floats are refused (InputError with `where` and the sample's index).
decltype(ScalarVolume::voxels) decode_samples(std::span<const uint8_t> bytes, SampleType type,
                                              bool big_endian, size_t count,
                                              const std::string& where);

// zlib or gzip data (detected) inflated to exactly `expected` bytes. Refuses before
// allocating when `expected` exceeds what deflate could produce from the input (about 1032:1),
// so a tiny file claiming a huge image cannot exhaust memory.
std::vector<uint8_t> inflate_exact(std::span<const uint8_t> compressed, size_t expected,
                                   const std::string& where);

// A whole file's bytes; InputError naming it when it cannot be read or exceeds `limit`.
std::vector<uint8_t> read_whole_file(const std::filesystem::path& path, uint64_t limit);

}  // namespace vista
