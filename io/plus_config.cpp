// PLUS configuration XML through tinyxml2; only the elements reconstruction needs are read,
// and every value is checked with the line it came from.
#include "io/plus_config.h"

#include <tinyxml2.h>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/text_fields.h"

namespace vista {
namespace {

class Reader {
 public:
  explicit Reader(std::string where) : where_(std::move(where)) {}

  std::string at(const tinyxml2::XMLElement* e, const char* attribute) const {
    return where_ + ":" + std::to_string(e->GetLineNum()) + ": " + e->Name() + " " + attribute;
  }
  const char* text(const tinyxml2::XMLElement* e, const char* a) const { return e->Attribute(a); }
  std::optional<std::vector<double>> numbers(const tinyxml2::XMLElement* e, const char* a,
                                             size_t count) const {
    const char* v = e->Attribute(a);
    if (!v) return std::nullopt;
    std::vector<double> n = parse_numbers(v, at(e, a));
    if (n.size() != count)
      throw InputError(
          at(e, a), "needs " + std::to_string(count) + " numbers, has " + std::to_string(n.size()));
    return n;
  }
  std::optional<double> number(const tinyxml2::XMLElement* e, const char* a) const {
    auto n = numbers(e, a, 1);
    return n ? std::optional<double>((*n)[0]) : std::nullopt;
  }
  std::optional<int> integer(const tinyxml2::XMLElement* e, const char* a) const {
    const auto n = number(e, a);
    if (!n) return std::nullopt;
    if (*n != double(int(*n))) throw InputError(at(e, a), "must be a whole number");
    return int(*n);
  }
  std::string choice(const tinyxml2::XMLElement* e, const char* a, std::string fallback,
                     std::initializer_list<std::string_view> allowed) const {
    const char* v = e->Attribute(a);
    if (!v) return fallback;
    const std::string s = trim(v);
    for (std::string_view o : allowed)
      if (s == o) return s;
    std::string list;
    for (std::string_view o : allowed) list += (list.empty() ? "" : ", ") + std::string(o);
    throw InputError(at(e, a), "'" + s + "' is not one of " + list);
  }

 private:
  std::string where_;
};

PlusVolumeReconstruction read_reconstruction(const Reader& r, const tinyxml2::XMLElement* e) {
  PlusVolumeReconstruction v;
  if (const char* s = r.text(e, "ImageCoordinateFrame")) v.image_frame = s;
  if (const char* s = r.text(e, "ReferenceCoordinateFrame")) v.reference_frame = s;
  const auto spacing = r.numbers(e, "OutputSpacing", 3);
  if (!spacing) throw InputError(r.at(e, "OutputSpacing"), "is required");
  v.output_spacing = {(*spacing)[0], (*spacing)[1], (*spacing)[2]};
  for (int a = 0; a < 3; ++a)
    if (!(v.output_spacing[a] > 0)) throw InputError(r.at(e, "OutputSpacing"), "must be positive");
  if (const auto o = r.numbers(e, "OutputOrigin", 3))
    v.output_origin = glm::dvec3((*o)[0], (*o)[1], (*o)[2]);
  if (const auto x = r.numbers(e, "OutputExtent", 6)) {
    std::array<int, 6> ext;
    for (int i = 0; i < 6; ++i) ext[size_t(i)] = int((*x)[size_t(i)]);
    for (int a = 0; a < 3; ++a)
      if (ext[size_t(2 * a + 1)] <= ext[size_t(2 * a)])
        throw InputError(r.at(e, "OutputExtent"), "each maximum must exceed its minimum");
    v.output_extent = ext;
  }
  if (const auto o = r.numbers(e, "ClipRectangleOrigin", 2))
    v.clip_origin = {int((*o)[0]), int((*o)[1])};
  if (const auto s = r.numbers(e, "ClipRectangleSize", 2))
    v.clip_size = {int((*s)[0]), int((*s)[1])};
  if (v.clip_size.x < 0 || v.clip_size.y < 0)
    throw InputError(r.at(e, "ClipRectangleSize"), "must not be negative");
  auto fan_angles = r.numbers(e, "FanAnglesDeg", 2);
  if (!fan_angles) fan_angles = r.numbers(e, "FanAngles", 2);  // PLUS's older name
  if (fan_angles) {
    v.fan_angles_deg = {(*fan_angles)[0], (*fan_angles)[1]};
    v.fan = v.fan_angles_deg.x != 0.0 || v.fan_angles_deg.y != 0.0;
    for (int a = 0; a < 2; ++a)
      if (!(std::abs(v.fan_angles_deg[a]) < 90.0))
        throw InputError(r.at(e, "FanAnglesDeg"), "angles must lie strictly between -90 and 90");
  }
  auto fan_origin = r.numbers(e, "FanOriginPixel", 2);
  if (!fan_origin) fan_origin = r.numbers(e, "FanOrigin", 2);
  if (fan_origin) v.fan_origin_px = {(*fan_origin)[0], (*fan_origin)[1]};
  if (const auto s = r.number(e, "FanRadiusStartPixel")) v.fan_radius_start_px = *s;
  auto stop = r.number(e, "FanRadiusStopPixel");
  if (!stop) stop = r.number(e, "FanDepth");
  if (stop) v.fan_radius_stop_px = *stop;
  if (v.fan_radius_stop_px <= v.fan_radius_start_px)
    throw InputError(r.at(e, "FanRadiusStopPixel"), "must exceed FanRadiusStartPixel");
  v.interpolation = r.choice(e, "Interpolation", "LINEAR", {"LINEAR", "NEAREST_NEIGHBOR"});
  v.compounding = r.choice(e, "CompoundingMode", "MEAN", {"MEAN", "MAXIMUM", "LATEST"});
  v.fill_holes = r.choice(e, "FillHoles", "OFF", {"ON", "OFF"}) == "ON";
  if (const auto t = r.integer(e, "NumberOfThreads")) v.threads = *t;
  if (const auto s = r.integer(e, "SkipInterval")) v.skip_interval = std::max(1, *s);
  if (const tinyxml2::XMLElement* h = e->FirstChildElement("HoleFilling")) {
    for (const tinyxml2::XMLElement* k = h->FirstChildElement("HoleFillingElement"); k;
         k = k->NextSiblingElement("HoleFillingElement")) {
      PlusHoleFillingElement f;
      f.type = r.choice(k, "Type", "",
                        {"GAUSSIAN", "GAUSSIAN_ACCUMULATION", "DISTANCE_WEIGHT_INVERSE",
                         "NEAREST_NEIGHBOR", "STICK"});
      if (f.type.empty()) throw InputError(r.at(k, "Type"), "is required");
      if (const auto s = r.integer(k, "Size")) f.size = *s;
      if (const auto s = r.number(k, "Stdev")) f.stdev = *s;
      if (const auto s = r.number(k, "MinimumKnownVoxelsRatio")) f.minimum_known_ratio = *s;
      if (const auto s = r.integer(k, "StickLengthLimit")) f.stick_length_limit = *s;
      if (const auto s = r.integer(k, "NumberOfSticksToUse")) f.sticks_to_use = *s;
      if (f.size < 1 || f.size > 15 || f.size % 2 == 0)
        throw InputError(r.at(k, "Size"), "must be odd, 1 to 15");
      if (f.type == "STICK" && f.stick_length_limit < 1)
        throw InputError(r.at(k, "StickLengthLimit"), "a STICK kernel needs a positive limit");
      v.hole_filling.push_back(f);
    }
  }
  if (v.fill_holes && v.hole_filling.empty())
    throw InputError(r.at(e, "FillHoles"), "is ON but no HoleFillingElement is given");
  return v;
}

}  // namespace

const glm::dmat4* PlusConfig::transform(std::string_view from, std::string_view to) const {
  for (const PlusTransformDefinition& t : transforms)
    if (t.from == from && t.to == to) return &t.matrix;
  return nullptr;
}

PlusConfig parse_plus_config(std::string_view xml, const std::string& where) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(xml.data(), xml.size()) != tinyxml2::XML_SUCCESS)
    throw InputError(where + ":" + std::to_string(doc.ErrorLineNum()),
                     std::string("not well-formed XML: ") + doc.ErrorName());
  const tinyxml2::XMLElement* root = doc.RootElement();
  if (!root || std::string_view(root->Name()) != "PlusConfiguration")
    throw InputError(where, "the root element must be PlusConfiguration");
  const Reader r(where);
  PlusConfig c;
  for (const tinyxml2::XMLElement* defs = root->FirstChildElement("CoordinateDefinitions"); defs;
       defs = defs->NextSiblingElement("CoordinateDefinitions"))
    for (const tinyxml2::XMLElement* t = defs->FirstChildElement("Transform"); t;
         t = t->NextSiblingElement("Transform")) {
      PlusTransformDefinition d;
      const char* from = t->Attribute("From");
      const char* to = t->Attribute("To");
      if (!from || !to || !*from || !*to)
        throw InputError(r.at(t, "From/To"), "a Transform needs both From and To");
      d.from = from;
      d.to = to;
      const auto m = r.numbers(t, "Matrix", 16);
      if (!m) throw InputError(r.at(t, "Matrix"), "is required");
      for (int row = 0; row < 4; ++row)
        for (int col = 0; col < 4; ++col) d.matrix[col][row] = (*m)[size_t(row * 4 + col)];
      if (d.matrix[0][3] != 0 || d.matrix[1][3] != 0 || d.matrix[2][3] != 0 || d.matrix[3][3] != 1)
        throw InputError(r.at(t, "Matrix"), "the last row must be 0 0 0 1");
      if (c.transform(d.from, d.to))
        throw InputError(r.at(t, "From/To"), d.from + "To" + d.to + " is defined twice");
      c.transforms.push_back(d);
    }
  if (const tinyxml2::XMLElement* v = root->FirstChildElement("VolumeReconstruction"))
    c.reconstruction = read_reconstruction(r, v);
  return c;
}

PlusConfig read_plus_config(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open the PLUS configuration");
  std::ostringstream s;
  s << in.rdbuf();
  return parse_plus_config(s.str(), path.string());
}

}  // namespace vista
