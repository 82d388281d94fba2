// MetaImage header parsing, data decoding (raw or zlib) and PLUS per-frame fields.
#include "io/metaimage.h"

#include <zlib.h>

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>
#include <variant>

#include "core/error.h"
#include "io/text_fields.h"

namespace vista {
namespace {

bool truth(const std::string& v) {
  return v == "True" || v == "true" || v == "1" || v == "TRUE";
}

SampleType element_type(const std::string& v, const std::string& where) {
  if (v == "MET_UCHAR") return SampleType::u8;
  if (v == "MET_CHAR") return SampleType::i8;
  if (v == "MET_USHORT") return SampleType::u16;
  if (v == "MET_SHORT") return SampleType::i16;
  if (v == "MET_UINT" || v == "MET_ULONG") return SampleType::u32;
  if (v == "MET_INT" || v == "MET_LONG") return SampleType::i32;
  if (v == "MET_FLOAT") return SampleType::f32;
  if (v == "MET_DOUBLE") return SampleType::f64;
  throw InputError(where, "ElementType '" + v + "' is not supported");
}

// "%d", "%03d": the only conversions a slice-file pattern may hold (never a format string).
std::string format_slice_name(const std::string& pattern, int64_t n, const std::string& where) {
  const size_t pct = pattern.find('%');
  size_t k = pct + 1;
  bool zero = false;
  if (k < pattern.size() && pattern[k] == '0') zero = true, ++k;
  int width = 0;
  while (k < pattern.size() && std::isdigit(static_cast<unsigned char>(pattern[k])) && width < 10)
    width = width * 10 + (pattern[k++] - '0');
  if (k >= pattern.size() || pattern[k] != 'd' || pattern.find('%', k) != std::string::npos)
    throw InputError(where, "ElementDataFile pattern '" + pattern + "' must hold one %d");
  std::string num = std::to_string(n);
  if (int(num.size()) < width) num.insert(0, size_t(width) - num.size(), zero ? '0' : ' ');
  return pattern.substr(0, pct) + num + pattern.substr(k + 1);
}

// The data files a header names: one file, a numbered pattern ("CT.%03d 1 113 1"), or the
// LIST of names after the header.
std::vector<std::string> data_files(const MetaImageHeader& h, std::span<const uint8_t> bytes,
                                    const std::string& where) {
  std::istringstream words(h.data_file);
  std::vector<std::string> w;
  for (std::string t; words >> t;) w.push_back(t);
  if (w.empty()) throw InputError(where, "ElementDataFile is empty");
  std::vector<std::string> out;
  if (w[0] == "LIST") {
    const std::string rest(reinterpret_cast<const char*>(bytes.data() + h.data_offset),
                           bytes.size() - h.data_offset);
    std::istringstream lines(rest);
    for (std::string line; std::getline(lines, line);)
      if (!trim(line).empty()) out.push_back(trim(line));
  } else if (h.data_file.find('%') != std::string::npos) {
    if (w.size() < 3 || w.size() > 4)
      throw InputError(where, "ElementDataFile pattern needs 'pattern first last [step]'");
    const auto first = parse_numbers(w[1], where), last = parse_numbers(w[2], where);
    const auto step = w.size() == 4 ? parse_numbers(w[3], where) : std::vector<double>{1.0};
    if (!(step[0] != 0.0) || std::abs((last[0] - first[0]) / step[0]) > 1e6)
      throw InputError(where, "ElementDataFile pattern range is not sensible");
    for (double n = first[0]; step[0] > 0 ? n <= last[0] : n >= last[0]; n += step[0])
      out.push_back(format_slice_name(w[0], int64_t(n), where));
  } else {
    out.push_back(h.data_file);
  }
  if (out.empty()) throw InputError(where, "ElementDataFile names no files");
  return out;
}

}  // namespace

const std::string* MetaImageHeader::field(std::string_view key) const {
  for (const auto& [k, v] : fields)
    if (k == key) return &v;
  return nullptr;
}

MetaImageHeader parse_metaimage_header(std::span<const uint8_t> bytes, const std::string& where) {
  MetaImageHeader h;
  size_t pos = 0;
  int line_no = 0;
  bool have_data_file = false;
  // Headers are short; a "header" of megabytes without ElementDataFile is not a MetaImage.
  const size_t limit = std::min(bytes.size(), size_t(64) << 20);
  while (pos < limit && !have_data_file) {
    size_t end = pos;
    while (end < limit && bytes[end] != '\n') ++end;
    ++line_no;
    const std::string_view line(reinterpret_cast<const char*>(bytes.data() + pos), end - pos);
    const std::string at = where + ":" + std::to_string(line_no);
    pos = end < limit ? end + 1 : end;
    if (trim(line).empty()) continue;
    const size_t eq = line.find('=');
    if (eq == std::string_view::npos) throw InputError(at, "expected 'Key = Value'");
    const std::string key = trim(line.substr(0, eq)), value = trim(line.substr(eq + 1));
    for (char c : key)
      if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_'))
        throw InputError(at, "'" + key + "' is not a MetaImage key");
    h.fields.emplace_back(key, value);
    if (key == "NDims") {
      const auto v = parse_numbers(value, at);
      if (v.size() != 1 || v[0] < 1 || v[0] > 4 || v[0] != std::floor(v[0]))
        throw InputError(at, "NDims must be 1 to 4");
      h.ndims = int(v[0]);
    } else if (key == "DimSize") {
      for (double d : parse_numbers(value, at)) {
        if (!(d >= 1 && d <= 1e9) || d != std::floor(d))
          throw InputError(at, "DimSize values must be whole numbers from 1");
        h.dims.push_back(int64_t(d));
      }
    } else if (key == "ElementSpacing") {
      h.spacing = parse_numbers(value, at);
      for (double s : h.spacing)
        if (!(s > 0.0)) throw InputError(at, "ElementSpacing must be > 0");
    } else if (key == "Offset" || key == "Origin" || key == "Position") {
      h.offset = parse_numbers(value, at);
    } else if (key == "TransformMatrix" || key == "Rotation" || key == "Orientation") {
      h.transform = parse_numbers(value, at);
    } else if (key == "ElementType") {
      h.type = element_type(value, at);
    } else if (key == "ElementNumberOfChannels") {
      const auto v = parse_numbers(value, at);
      if (v.size() != 1 || v[0] < 1 || v[0] > 64) throw InputError(at, "bad channel count");
      h.channels = int(v[0]);
    } else if (key == "BinaryDataByteOrderMSB" || key == "ElementByteOrderMSB") {
      h.big_endian = truth(value);
    } else if (key == "CompressedData") {
      h.compressed = truth(value);
    } else if (key == "CompressedDataSize") {
      const auto v = parse_numbers(value, at);
      if (v.size() != 1 || v[0] < 0) throw InputError(at, "bad CompressedDataSize");
      h.compressed_size = uint64_t(v[0]);
    } else if (key == "ElementDataFile") {
      h.data_file = value;
      have_data_file = true;
    } else if (key.rfind("Seq_Frame", 0) == 0 && key.size() > 14 && key[13] == '_') {
      int frame = 0;
      const auto r = std::from_chars(key.data() + 9, key.data() + 13, frame);
      if (r.ec != std::errc() || r.ptr != key.data() + 13)
        throw InputError(at, "'" + key + "': frame number is not 4 digits");
      h.frames[frame][key.substr(14)] = value;
    }
  }
  if (!have_data_file) throw InputError(where, "no ElementDataFile line: not a MetaImage header");
  h.data_offset = pos;
  if (h.ndims == 0) throw InputError(where, "NDims is missing");
  if (h.dims.size() != size_t(h.ndims))
    throw InputError(where, "DimSize has " + std::to_string(h.dims.size()) + " values; NDims is " +
                                std::to_string(h.ndims));
  if (h.spacing.empty()) h.spacing.assign(size_t(h.ndims), 1.0);
  if (h.offset.empty()) h.offset.assign(size_t(h.ndims), 0.0);
  if (h.spacing.size() != size_t(h.ndims) || h.offset.size() != size_t(h.ndims))
    throw InputError(where, "ElementSpacing and Offset need NDims values each");
  if (!h.transform.empty() && h.transform.size() != size_t(h.ndims * h.ndims))
    throw InputError(where, "TransformMatrix needs NDims x NDims values");
  return h;
}

MetaImage parse_metaimage(std::span<const uint8_t> bytes, const std::filesystem::path& directory,
                          const std::string& where) {
  MetaImage m;
  m.header = parse_metaimage_header(bytes, where);
  const MetaImageHeader& h = m.header;
  if (h.ndims < 2 || h.ndims > 3)
    throw InputError(where,
                     "only 2D and 3D images are volumes (NDims " + std::to_string(h.ndims) + ")");
  if (h.channels != 1)
    throw InputError(where, "ElementNumberOfChannels " + std::to_string(h.channels) +
                                ": only single-channel images are volumes");
  const int64_t nz = h.ndims == 3 ? h.dims[2] : 1;
  const uint64_t count = uint64_t(h.dims[0]) * uint64_t(h.dims[1]) * uint64_t(nz);
  const uint64_t data_bytes = count * sample_bytes(h.type);
  if (h.dims[0] > (1 << 30) || h.dims[1] > (1 << 30) || nz > (1 << 30) ||
      data_bytes > kMaxVolumeBytes)
    throw InputError(where, "DimSize declares " + std::to_string(data_bytes >> 20) +
                                " MiB of data, more than this reader allows");

  std::vector<uint8_t> external;
  std::span<const uint8_t> data;
  if (h.data_file == "LOCAL") {
    data = bytes.subspan(h.data_offset);
  } else {
    for (const auto& file : data_files(h, bytes, where)) {
      const std::vector<uint8_t> part =
          read_whole_file(directory / file, kMaxVolumeBytes + 1024 - external.size());
      external.insert(external.end(), part.begin(), part.end());
    }
    data = external;
  }
  std::vector<uint8_t> inflated;
  if (h.compressed) {
    const size_t take = h.compressed_size
                            ? size_t(std::min<uint64_t>(h.compressed_size, data.size()))
                            : data.size();
    inflated = inflate_exact(data.first(take), size_t(data_bytes), where + ": data");
    data = inflated;
  }
  m.volume.voxels = decode_samples(data, h.type, h.big_endian, size_t(count), where + ": data");

  GridGeometry& g = m.volume.geometry;
  g.dims = {int(h.dims[0]), int(h.dims[1]), int(nz)};
  g.spacing = {h.spacing[0], h.spacing[1], h.ndims == 3 ? h.spacing[2] : 1.0};
  g.origin = {h.offset[0], h.offset[1], h.ndims == 3 ? h.offset[2] : 0.0};
  g.direction = glm::dmat3(1.0);
  if (!h.transform.empty()) {
    const int n = h.ndims;
    for (int axis = 0; axis < n; ++axis)
      for (int c = 0; c < n; ++c) g.direction[axis][c] = h.transform[size_t(axis * n + c)];
  }
  return m;
}

MetaImage read_metaimage(const std::filesystem::path& path) {
  const std::vector<uint8_t> bytes = read_whole_file(path, kMaxVolumeBytes + (64u << 20));
  return parse_metaimage(bytes, path.parent_path(), path.string());
}

void write_metaimage_data(const std::filesystem::path& path, std::string header,
                          std::span<const uint8_t> raw, bool compress) {
  std::vector<uint8_t> body(raw.begin(), raw.end());
  if (compress) {
    uLongf size = compressBound(uLong(raw.size()));
    body.resize(size);
    if (compress2(body.data(), &size, raw.data(), uLong(raw.size()), 6) != Z_OK)
      throw InputError(path.string(), "zlib compression failed");
    body.resize(size);
    header += "CompressedDataSize = " + std::to_string(size) + "\n";
  }
  header += "ElementDataFile = LOCAL\n";
  std::ofstream out(path, std::ios::binary);
  out.write(header.data(), std::streamsize(header.size()));
  out.write(reinterpret_cast<const char*>(body.data()), std::streamsize(body.size()));
  if (!out) throw InputError(path.string(), "cannot write");
}

void write_metaimage(const std::filesystem::path& path, const ScalarVolume& v, bool compress) {
  v.validate(path.string());
  const GridGeometry& g = v.geometry;
  std::ostringstream h;
  h.precision(17);
  h << "ObjectType = Image\nNDims = 3\nBinaryData = True\nBinaryDataByteOrderMSB = False\n";
  h << "CompressedData = " << (compress ? "True" : "False") << "\n";
  h << "TransformMatrix =";
  for (int axis = 0; axis < 3; ++axis)
    for (int c = 0; c < 3; ++c) h << " " << g.direction[axis][c];
  h << "\nOffset = " << g.origin.x << " " << g.origin.y << " " << g.origin.z << "\n";
  h << "AnatomicalOrientation = RAI\n";  // ITK's name for this LPS frame
  h << "ElementSpacing = " << g.spacing.x << " " << g.spacing.y << " " << g.spacing.z << "\n";
  h << "DimSize = " << g.dims.x << " " << g.dims.y << " " << g.dims.z << "\n";
  const char* type = v.type() == VoxelType::u8    ? "MET_UCHAR"
                     : v.type() == VoxelType::u16 ? "MET_USHORT"
                                                  : "MET_FLOAT";
  h << "ElementType = " << type << "\n";
  // Little-endian bytes, as the header says (this machine's order on x86 and Arm).
  std::vector<uint8_t> raw;
  std::visit(
      [&](const auto& vec) {
        const auto* p = reinterpret_cast<const uint8_t*>(vec.data());
        raw.assign(p, p + vec.size() * sizeof(vec[0]));
      },
      v.voxels);
  write_metaimage_data(path, h.str(), raw, compress);
}

glm::dmat4 parse_transform_field(const std::string& value, const std::string& where) {
  const std::vector<double> v = parse_numbers(value, where);
  if (v.size() != 16) throw InputError(where, "a transform needs 16 numbers");
  glm::dmat4 m(1.0);
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m[c][r] = v[size_t(r * 4 + c)];
  return m;
}

}  // namespace vista
