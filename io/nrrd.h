// NRRD volumes (.nrrd with attached data, .nhdr with a detached file): raw or gzip encoding,
// space directions and origin.
#pragma once

#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "core/scalar_volume.h"
#include "io/sample_decoding.h"

namespace vista {

struct NrrdHeader {
  int version = 0;
  std::vector<std::pair<std::string, std::string>> fields;  // every "key: value", in order
  int dimension = 0;
  std::vector<int64_t> sizes;
  SampleType type = SampleType::u8;
  bool big_endian = false;
  std::string encoding = "raw";  // raw or gzip
  std::string space;             // as written; converted to LPS
  bool has_directions = false;
  glm::dmat3 directions{1.0};    // columns: patient (LPS) step of each axis, mm
  glm::dvec3 origin{0.0};        // LPS
  std::vector<double> spacings;  // when there are no space directions
  std::string data_file;         // detached data ("" when attached)
  size_t data_offset = 0;
};

// Pure: parses the header at the start of `bytes`; InputError names `where:line` and field.
NrrdHeader parse_nrrd_header(std::span<const uint8_t> bytes, const std::string& where);

struct Nrrd {
  NrrdHeader header;
  ScalarVolume volume;
};

Nrrd parse_nrrd(std::span<const uint8_t> bytes, const std::filesystem::path& directory,
                const std::string& where);
Nrrd read_nrrd(const std::filesystem::path& path);

}  // namespace vista
