// MetaImage (.mha with the data attached, .mhd with a separate data file), including the
// per-frame Seq_Frame fields of PLUS toolkit sequence files.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/scalar_volume.h"
#include "io/sample_decoding.h"

namespace vista {

struct MetaImageHeader {
  std::vector<std::pair<std::string, std::string>> fields;  // every "key = value", in order
  int ndims = 0;
  std::vector<int64_t> dims;
  std::vector<double> spacing, offset;
  std::vector<double> transform;  // ndims x ndims, row r is the patient direction of axis r
  SampleType type = SampleType::u8;
  int channels = 1;
  bool big_endian = false, compressed = false;
  uint64_t compressed_size = 0;  // 0: not given
  std::string data_file;         // "LOCAL" or a file name beside the header
  size_t data_offset = 0;        // where the data starts in the header's bytes, for LOCAL
  // Seq_FrameNNNN_Name = value, by frame number then Name.
  std::map<int, std::map<std::string, std::string>> frames;

  const std::string* field(std::string_view key) const;
};

// Parses the text header at the start of `bytes` (up to and including ElementDataFile).
// InputError names `where`, the line and the field that is wrong. Pure: no file access.
MetaImageHeader parse_metaimage_header(std::span<const uint8_t> bytes, const std::string& where);

struct MetaImage {
  MetaImageHeader header;
  ScalarVolume volume;  // 2D images have one slice; geometry from Offset, spacing, transform
};

// The whole image from its bytes; a detached data file is read from `directory`.
MetaImage parse_metaimage(std::span<const uint8_t> bytes, const std::filesystem::path& directory,
                          const std::string& where);
MetaImage read_metaimage(const std::filesystem::path& path);

// Writes a volume as a MetaImage with its data attached (.mha): Offset, ElementSpacing and
// TransformMatrix from the geometry (LPS), the voxels as stored (u8, u16 or f32), zlib-
// compressed when asked. InputError names the path on failure.
void write_metaimage(const std::filesystem::path& path, const ScalarVolume& volume,
                     bool compress = true);

// Writes `header` (complete "key = value" lines saying CompressedData as `compress`), then the
// compressed size when compressing, ElementDataFile = LOCAL and the data. For writers whose
// header is not a plain volume's (PLUS sequences).
void write_metaimage_data(const std::filesystem::path& path, std::string header,
                          std::span<const uint8_t> raw, bool compress);

// A PLUS transform field ("1 0 0 0 ..."), 16 numbers row-major, as a GLM (column-major) matrix.
glm::dmat4 parse_transform_field(const std::string& value, const std::string& where);

}  // namespace vista
