// NRRD header parsing (fields, space directions, origin) and raw/gzip data decoding.
#include "io/nrrd.h"

#include <cmath>
#include <sstream>

#include "core/error.h"
#include "io/text_fields.h"

namespace vista {
namespace {

// NRRD fields may say "nan" (an unknown spacing); callers check finiteness where it matters.
double number(std::string_view tok, const std::string& where) {
  return parse_number(tok, where, false);
}

std::vector<std::string> words(const std::string& v) {
  std::vector<std::string> out;
  std::istringstream in(v);
  std::string w;
  while (in >> w) out.push_back(w);
  return out;
}

// "(1,0,0)" -> vector; "none" is not a vector.
glm::dvec3 vector3(const std::string& w, const std::string& where) {
  if (w.size() < 2 || w.front() != '(' || w.back() != ')')
    throw InputError(where, "'" + w + "' is not a vector like (x,y,z)");
  std::vector<double> v;
  std::string_view body(w.data() + 1, w.size() - 2);
  size_t start = 0;
  while (start <= body.size()) {
    const size_t comma = body.find(',', start);
    const std::string tok = trim(body.substr(
        start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    v.push_back(number(tok, where));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  if (v.size() != 3) throw InputError(where, "'" + w + "' needs 3 components");
  for (double x : v)
    if (!std::isfinite(x)) throw InputError(where, "'" + w + "' is not finite");
  return {v[0], v[1], v[2]};
}

SampleType sample_type(const std::string& t, const std::string& where) {
  if (t == "signed char" || t == "int8" || t == "int8_t") return SampleType::i8;
  if (t == "uchar" || t == "unsigned char" || t == "uint8" || t == "uint8_t") return SampleType::u8;
  if (t == "short" || t == "short int" || t == "signed short" || t == "signed short int" ||
      t == "int16" || t == "int16_t")
    return SampleType::i16;
  if (t == "ushort" || t == "unsigned short" || t == "unsigned short int" || t == "uint16" ||
      t == "uint16_t")
    return SampleType::u16;
  if (t == "int" || t == "signed int" || t == "int32" || t == "int32_t") return SampleType::i32;
  if (t == "uint" || t == "unsigned int" || t == "uint32" || t == "uint32_t")
    return SampleType::u32;
  if (t == "float") return SampleType::f32;
  if (t == "double") return SampleType::f64;
  throw InputError(where, "type '" + t + "' is not supported");
}

// Multiplies x and y (and so flips them) to turn the header's space into LPS.
glm::dvec3 to_lps(const std::string& space, const std::string& where) {
  if (space.empty() || space == "left-posterior-superior" || space == "LPS" ||
      space == "scanner-xyz" || space == "3D-right-handed")
    return {1, 1, 1};
  if (space == "right-anterior-superior" || space == "RAS") return {-1, -1, 1};
  if (space == "left-anterior-superior" || space == "LAS") return {1, -1, 1};
  throw InputError(where, "space '" + space + "' is not supported");
}

}  // namespace

NrrdHeader parse_nrrd_header(std::span<const uint8_t> bytes, const std::string& where) {
  NrrdHeader h;
  const std::string_view text(reinterpret_cast<const char*>(bytes.data()),
                              std::min(bytes.size(), size_t(1) << 20));
  if (text.size() < 8 || text.substr(0, 4) != "NRRD" || !std::isdigit((unsigned char)text[7]))
    throw InputError(where, "not a NRRD file (no NRRD000N magic line)");
  h.version = text[7] - '0';
  size_t pos = text.find('\n');
  if (pos == std::string_view::npos) throw InputError(where, "header ends after the magic line");
  ++pos;
  int line_no = 1;
  std::string space_directions, space_origin, space_at;
  bool ended = false;
  while (pos < text.size()) {
    size_t end = text.find('\n', pos);
    if (end == std::string_view::npos) end = text.size();
    const std::string line = trim(text.substr(pos, end - pos));
    ++line_no;
    const std::string at = where + ":" + std::to_string(line_no);
    pos = end < text.size() ? end + 1 : end;
    if (line.empty()) {
      ended = true;
      break;
    }
    if (line[0] == '#') continue;
    const size_t kv = line.find(":=");
    const size_t colon = line.find(": ");
    if (kv != std::string::npos && (colon == std::string::npos || kv < colon)) {
      h.fields.emplace_back(line.substr(0, kv), line.substr(kv + 2));
      continue;
    }
    if (colon == std::string::npos) throw InputError(at, "expected 'field: value'");
    const std::string key = line.substr(0, colon), value = trim(line.substr(colon + 2));
    h.fields.emplace_back(key, value);
    if (key == "dimension") {
      const double d = number(value, at);
      if (d < 1 || d > 16 || d != std::floor(d)) throw InputError(at, "dimension must be 1 to 16");
      h.dimension = int(d);
    } else if (key == "type") {
      h.type = sample_type(value, at);
    } else if (key == "sizes") {
      for (const std::string& w : words(value)) {
        const double d = number(w, at);
        if (!(d >= 1 && d <= 1e9) || d != std::floor(d))
          throw InputError(at, "sizes must be whole numbers from 1");
        h.sizes.push_back(int64_t(d));
      }
    } else if (key == "endian") {
      if (value != "little" && value != "big") throw InputError(at, "endian must be little or big");
      h.big_endian = value == "big";
    } else if (key == "encoding") {
      if (value == "raw")
        h.encoding = "raw";
      else if (value == "gzip" || value == "gz")
        h.encoding = "gzip";
      else
        throw InputError(at, "encoding '" + value + "' is not supported (raw or gzip)");
    } else if (key == "space") {
      h.space = value;
      to_lps(value, at);
    } else if (key == "space dimension") {
      if (number(value, at) != 3) throw InputError(at, "only 3D space is supported");
    } else if (key == "space directions") {
      space_directions = value;
      space_at = at;
    } else if (key == "space origin") {
      space_origin = value;
      if (space_at.empty()) space_at = at;
    } else if (key == "spacings") {
      for (const std::string& w : words(value)) h.spacings.push_back(number(w, at));
    } else if (key == "data file" || key == "datafile") {
      h.data_file = value;
    } else if (key == "byte skip" || key == "line skip") {
      if (number(value, at) != 0) throw InputError(at, key + " is not supported");
    }
  }
  if (!ended && h.data_file.empty())
    throw InputError(where, "header has no blank line before the data");
  h.data_offset = pos;
  if (h.dimension == 0) throw InputError(where, "the dimension field is missing");
  if (h.sizes.size() != size_t(h.dimension))
    throw InputError(where, "sizes has " + std::to_string(h.sizes.size()) +
                                " values; dimension is " + std::to_string(h.dimension));
  const glm::dvec3 flip = to_lps(h.space, where);
  if (!space_directions.empty()) {
    const auto ws = words(space_directions);
    if (ws.size() != size_t(h.dimension))
      throw InputError(space_at, "space directions needs one entry per axis");
    int axis = 0;
    for (const std::string& w : ws) {
      if (w == "none")
        throw InputError(space_at, "non-spatial axes (vector data) are not supported");
      if (axis < 3) h.directions[axis] = vector3(w, space_at) * flip;
      ++axis;
    }
    h.has_directions = true;
  }
  if (!space_origin.empty()) h.origin = vector3(space_origin, space_at) * flip;
  return h;
}

Nrrd parse_nrrd(std::span<const uint8_t> bytes, const std::filesystem::path& directory,
                const std::string& where) {
  Nrrd n;
  n.header = parse_nrrd_header(bytes, where);
  const NrrdHeader& h = n.header;
  if (h.dimension < 2 || h.dimension > 3)
    throw InputError(where, "only 2D and 3D scalar volumes are supported (dimension " +
                                std::to_string(h.dimension) + ")");
  const int64_t nz = h.dimension == 3 ? h.sizes[2] : 1;
  if (h.sizes[0] > (1 << 30) || h.sizes[1] > (1 << 30) || nz > (1 << 30))
    throw InputError(where, "sizes are out of range");
  const uint64_t count = uint64_t(h.sizes[0]) * uint64_t(h.sizes[1]) * uint64_t(nz);
  const uint64_t data_bytes = count * sample_bytes(h.type);
  if (data_bytes > kMaxVolumeBytes)
    throw InputError(where, "sizes declare " + std::to_string(data_bytes >> 20) +
                                " MiB, more than this reader allows");
  std::vector<uint8_t> external, inflated;
  std::span<const uint8_t> data = bytes.subspan(std::min(h.data_offset, bytes.size()));
  if (!h.data_file.empty()) {
    if (h.data_file.find('%') != std::string::npos || h.data_file.rfind("LIST", 0) == 0)
      throw InputError(where, "data file '" + h.data_file + "': only one data file is supported");
    external = read_whole_file(directory / h.data_file, kMaxVolumeBytes + 1024);
    data = external;
  }
  if (h.encoding == "gzip") {
    inflated = inflate_exact(data, size_t(data_bytes), where + ": data");
    data = inflated;
  }
  n.volume.voxels = decode_samples(data, h.type, h.big_endian, size_t(count), where + ": data");
  GridGeometry& g = n.volume.geometry;
  g.dims = {int(h.sizes[0]), int(h.sizes[1]), int(nz)};
  g.origin = h.origin;
  if (h.has_directions) {
    for (int a = 0; a < 3; ++a) {
      const double len = glm::length(h.directions[a]);
      if (!(len > 0.0))
        throw InputError(where, "space directions: axis " + std::to_string(a) + " has length 0");
      g.spacing[a] = len;
      g.direction[a] = h.directions[a] / len;
    }
  } else {
    for (size_t a = 0; a < 3 && a < h.spacings.size(); ++a)
      if (std::isfinite(h.spacings[a]) && h.spacings[a] > 0.0) g.spacing[int(a)] = h.spacings[a];
  }
  return n;
}

Nrrd read_nrrd(const std::filesystem::path& path) {
  const std::vector<uint8_t> bytes = read_whole_file(path, kMaxVolumeBytes + (1u << 20));
  return parse_nrrd(bytes, path.parent_path(), path.string());
}

}  // namespace vista
