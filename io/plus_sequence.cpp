// PLUS sequence files on top of the MetaImage reader: the Seq_FrameNNNN_ fields become frames.
#include "io/plus_sequence.h"

#include <cstdio>
#include <sstream>

#include "core/error.h"
#include "io/metaimage.h"
#include "io/text_fields.h"

namespace vista {
namespace {

constexpr std::string_view kTransformSuffix = "Transform";
constexpr std::string_view kStatusSuffix = "TransformStatus";

bool ends_with(std::string_view s, std::string_view suffix) {
  return s.size() >= suffix.size() && s.substr(s.size() - suffix.size()) == suffix;
}

}  // namespace

PlusSequence read_plus_sequence(const std::filesystem::path& path) {
  const std::string where = path.string();
  const MetaImage m = read_metaimage(path);
  const MetaImageHeader& h = m.header;
  if (m.volume.type() != VoxelType::u8 || h.channels != 1) {
    throw InputError(where, "only 8-bit single-channel sequences are supported");
  }
  PlusSequence s;
  s.width = m.volume.geometry.dims.x;
  s.height = m.volume.geometry.dims.y;
  const int count = m.volume.geometry.dims.z;
  if (const std::string* o = h.field("UltrasoundImageOrientation")) s.image_orientation = *o;
  s.pixels = std::get<std::vector<uint8_t>>(m.volume.voxels);
  s.frames.resize(size_t(count));
  for (int k = 0; k < count; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "Seq_Frame%04d", k);
    const auto it = h.frames.find(k);
    if (it == h.frames.end())
      throw InputError(where, std::string(name) + ": no fields for this frame");
    PlusFrame& f = s.frames[size_t(k)];
    const auto& fields = it->second;
    const auto ts = fields.find("Timestamp");
    if (ts == fields.end()) throw InputError(where, std::string(name) + "_Timestamp missing");
    f.timestamp_s = parse_number(ts->second, where + ": " + name + "_Timestamp");
    if (k > 0 && f.timestamp_s < s.frames[size_t(k) - 1].timestamp_s) {
      throw InputError(where, std::string(name) + "_Timestamp goes backwards");
    }
    if (const auto st = fields.find("ImageStatus"); st != fields.end())
      f.image_valid = trim(st->second) == "OK";
    for (const auto& [key, value] : fields) {
      if (!ends_with(key, kTransformSuffix)) continue;
      const std::string tool = key.substr(0, key.size() - kTransformSuffix.size());
      PlusTransform t;
      t.matrix = parse_transform_field(value, where + ": " + name + "_" + key);
      const auto st = fields.find(tool + std::string(kStatusSuffix));
      t.valid = st == fields.end() || trim(st->second) == "OK";
      f.transforms[tool] = t;
    }
  }
  return s;
}

void write_plus_sequence(const std::filesystem::path& path, const PlusSequence& s) {
  if (s.width <= 0 || s.height <= 0 ||
      s.pixels.size() != s.frames.size() * size_t(s.width) * size_t(s.height)) {
    throw InputError(path.string(), "sequence pixels do not match its frames and size");
  }
  std::ostringstream h;
  h.precision(17);
  h << "ObjectType = Image\nNDims = 3\nAnatomicalOrientation = RAI\nBinaryData = True\n"
       "BinaryDataByteOrderMSB = False\nCompressedData = True\n";
  h << "DimSize = " << s.width << " " << s.height << " " << s.frames.size() << "\n";
  h << "Kinds = domain domain list\nElementSpacing = 1 1 1\nElementType = MET_UCHAR\n"
       "Offset = 0 0 0\nTransformMatrix = 1 0 0 0 1 0 0 0 1\n";
  if (!s.image_orientation.empty())
    h << "UltrasoundImageOrientation = " << s.image_orientation << "\n";
  for (size_t k = 0; k < s.frames.size(); ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "Seq_Frame%04zu_", k);
    const PlusFrame& f = s.frames[k];
    for (const auto& [tool, t] : f.transforms) {
      h << name << tool << "Transform =";
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c) h << " " << t.matrix[c][r];
      h << "\n" << name << tool << "TransformStatus = " << (t.valid ? "OK" : "INVALID") << "\n";
    }
    h << name << "Timestamp = " << f.timestamp_s << "\n";
    h << name << "ImageStatus = " << (f.image_valid ? "OK" : "INVALID") << "\n";
  }
  write_metaimage_data(path, h.str(), s.pixels, true);
}

}  // namespace vista
