// TOML scene parsing with toml++: typed field readers that report file, line and field.
#include "io/scene_file.h"

#include <toml++/toml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "core/error.h"
#include "io/data_directory.h"

namespace vista {
namespace {

class Reader {
 public:
  explicit Reader(std::filesystem::path file) : file_(std::move(file)) {}

  std::string where(const toml::node& n) const {
    const auto& b = n.source().begin;
    return file_.string() + ":" + std::to_string(b.line) + ":" + std::to_string(b.column);
  }
  [[noreturn]] void fail(const toml::node& n, const std::string& field,
                         const std::string& what) const {
    throw InputError(where(n), "field '" + field + "': " + what);
  }

  // Every key of the table must be one of `known`.
  void only(const toml::table& t, const std::string& ctx,
            std::initializer_list<const char*> known) {
    std::set<std::string> k(known.begin(), known.end());
    for (auto&& [key, node] : t)
      if (!k.count(std::string(key.str())))
        fail(node, join(ctx, key.str()), "unknown setting (misspelt?)");
  }

  static std::string join(const std::string& ctx, std::string_view key) {
    return ctx.empty() ? std::string(key) : ctx + "." + std::string(key);
  }

  double number(const toml::node& n, const std::string& f) const {
    if (auto v = n.value<double>()) {
      if (!std::isfinite(*v)) fail(n, f, "must be finite");
      return *v;
    }
    fail(n, f, "expected a number");
  }
  double number(const toml::table& t, const std::string& ctx, const char* key, double def) const {
    const toml::node* n = t.get(key);
    return n ? number(*n, join(ctx, key)) : def;
  }
  double positive(const toml::table& t, const std::string& ctx, const char* key, double def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    const double v = number(*n, join(ctx, key));
    if (!(v > 0.0)) fail(*n, join(ctx, key), "must be > 0");
    return v;
  }
  double unit_interval(const toml::table& t, const std::string& ctx, const char* key,
                       double def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    const double v = number(*n, join(ctx, key));
    if (v < 0.0 || v > 1.0) fail(*n, join(ctx, key), "must lie in [0, 1]");
    return v;
  }
  int integer(const toml::table& t, const std::string& ctx, const char* key, int def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (auto v = n->value_exact<int64_t>()) return int(*v);
    fail(*n, join(ctx, key), "expected an integer");
  }
  bool boolean(const toml::table& t, const std::string& ctx, const char* key, bool def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (auto v = n->value_exact<bool>()) return *v;
    fail(*n, join(ctx, key), "expected true or false");
  }
  std::string string(const toml::table& t, const std::string& ctx, const char* key,
                     const std::string& def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    if (auto v = n->value_exact<std::string>()) return *v;
    fail(*n, join(ctx, key), "expected a string");
  }
  std::vector<double> numbers(const toml::node& n, const std::string& f, size_t count) const {
    const toml::array* a = n.as_array();
    if (!a || (count && a->size() != count))
      fail(n, f, "expected an array of " + (count ? std::to_string(count) + " " : "") + "numbers");
    std::vector<double> out;
    for (const auto& e : *a) out.push_back(number(e, f));
    return out;
  }
  glm::dvec3 vec3(const toml::table& t, const std::string& ctx, const char* key,
                  glm::dvec3 def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    auto v = numbers(*n, join(ctx, key), 3);
    return {v[0], v[1], v[2]};
  }
  glm::dvec3 required_vec3(const toml::table& t, const std::string& ctx, const char* key) const {
    if (!t.get(key)) missing(t, ctx, key);
    return vec3(t, ctx, key, {});
  }
  glm::dvec3 direction(const toml::table& t, const std::string& ctx, const char* key,
                       glm::dvec3 def) const {
    glm::dvec3 v = vec3(t, ctx, key, def);
    if (!(glm::length(v) > 0.0)) fail(*t.get(key), join(ctx, key), "must not be the zero vector");
    return glm::normalize(v);
  }
  glm::vec3 color(const toml::table& t, const std::string& ctx, const char* key,
                  glm::vec3 def) const {
    const toml::node* n = t.get(key);
    if (!n) return def;
    auto v = numbers(*n, join(ctx, key), 3);
    for (double c : v)
      if (c < 0.0 || c > 1.0) fail(*n, join(ctx, key), "colour components must lie in [0, 1]");
    return {float(v[0]), float(v[1]), float(v[2])};
  }
  // A rigid 4x4 transform written row-major as printed (16 numbers).
  glm::dmat4 rigid_transform(const toml::node& n, const std::string& f) const {
    const auto m = numbers(n, f, 16);
    glm::dmat4 T(1.0);
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) T[col][row] = m[size_t(row * 4 + col)];
    if (T[0][3] != 0 || T[1][3] != 0 || T[2][3] != 0 || T[3][3] != 1)
      fail(n, f, "the last row must be 0 0 0 1");
    const glm::dmat3 R(T), RtR = glm::transpose(R) * R;
    double off = std::abs(glm::determinant(R) - 1.0);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) off = std::max(off, std::abs(RtR[a][b] - (a == b ? 1.0 : 0.0)));
    if (!(off < 1e-3)) fail(n, f, "the rotation part must be orthonormal (a rigid transform)");
    return T;
  }
  [[noreturn]] void missing(const toml::table& t, const std::string& ctx, const char* key) const {
    fail(t, join(ctx, key), "is required");
  }
  const toml::table* table(const toml::table& t, const std::string& ctx, const char* key) const {
    const toml::node* n = t.get(key);
    if (!n) return nullptr;
    if (!n->is_table()) fail(*n, join(ctx, key), "expected a table");
    return n->as_table();
  }
  // An array of tables ([[key]]), each passed to f with its context name.
  template <class F>
  void tables(const toml::table& t, const std::string& ctx, const char* key, F f) const {
    const toml::node* n = t.get(key);
    if (!n) return;
    const toml::array* a = n->as_array();
    if (!a) fail(*n, join(ctx, key), "expected an array of tables ([[" + join(ctx, key) + "]])");
    for (size_t i = 0; i < a->size(); ++i) {
      const std::string c = join(ctx, key) + "[" + std::to_string(i) + "]";
      if (!(*a)[i].is_table()) fail((*a)[i], c, "expected a table");
      f(*(*a)[i].as_table(), c);
    }
  }
  // "@data/..." names the shared data directory; other relative paths are relative to the
  // scene file.
  std::filesystem::path path(const toml::node& n, const std::string& field,
                             const std::string& p) const {
    if (p.rfind("@data/", 0) == 0) {
      auto data = find_data_directory(file_.parent_path().empty() ? "." : file_.parent_path());
      if (!data) fail(n, field, "the shared data directory was not found; set VISTA_DATA_DIR");
      return *data / p.substr(6);
    }
    std::filesystem::path q(p);
    return q.is_absolute() ? q : file_.parent_path() / q;
  }

 private:
  std::filesystem::path file_;
};

SurfaceDescription read_surface(Reader& r, const toml::table& t, const std::string& c) {
  r.only(t, c, {"value", "color", "opacity"});
  if (!t.get("value")) r.missing(t, c, "value");
  SurfaceDescription s;
  s.style.value = float(r.number(t, c, "value", 0.0));
  s.style.color = r.color(t, c, "color", glm::vec3(1.0f));
  s.style.opacity = float(r.unit_interval(t, c, "opacity", 1.0));
  s.where = r.where(t);
  return s;
}

AnatomyDescription read_anatomy(Reader& r, const toml::table& t) {
  const std::string c = "anatomy";
  r.only(t, c,
         {"source", "path", "pattern", "first", "count", "width", "height", "type", "endian",
          "spacing", "origin", "direction", "surface", "series", "uneven_spacing", "structures",
          "beams", "hu_offset", "upsample"});
  AnatomyDescription a;
  a.where = r.where(t);
  const std::string src = r.string(t, c, "source", "phantom");
  if (src == "phantom") {
    a.source = AnatomyDescription::Source::phantom;
    a.hu_offset = 1024.0;
  } else if (src == "raw_slices") {
    a.source = AnatomyDescription::Source::raw_slices;
    auto& s = a.slices;
    if (!t.get("path")) r.missing(t, c, "path");
    s.directory = r.path(*t.get("path"), "anatomy.path", r.string(t, c, "path", ""));
    s.pattern = r.string(t, c, "pattern", "{}");
    s.first = r.integer(t, c, "first", 1);
    s.count = r.integer(t, c, "count", 0);
    s.width = r.integer(t, c, "width", 0);
    s.height = r.integer(t, c, "height", 0);
    const std::string type = r.string(t, c, "type", "u16");
    if (type == "u8")
      s.type = VoxelType::u8;
    else if (type == "u16")
      s.type = VoxelType::u16;
    else if (type == "f32")
      s.type = VoxelType::f32;
    else
      r.fail(*t.get("type"), "anatomy.type", "expected \"u8\", \"u16\" or \"f32\"");
    const std::string endian = r.string(t, c, "endian", "little");
    if (endian != "little" && endian != "big")
      r.fail(*t.get("endian"), "anatomy.endian", "expected \"little\" or \"big\"");
    s.big_endian = endian == "big";
    s.geometry.spacing = r.vec3(t, c, "spacing", glm::dvec3(1.0));
    for (int i = 0; i < 3; ++i)
      if (!(s.geometry.spacing[i] > 0.0))
        r.fail(*t.get("spacing"), "anatomy.spacing", "must be > 0");
    if (const toml::node* dn = t.get("direction")) {
      const toml::array* cols = dn->as_array();
      if (!cols || cols->size() != 3)
        r.fail(*dn, "anatomy.direction",
               "expected the i, j and k axis directions [[..], [..], [..]]");
      for (int axis = 0; axis < 3; ++axis) {
        auto v = r.numbers((*cols)[size_t(axis)], "anatomy.direction", 3);
        s.geometry.direction[axis] = glm::dvec3(v[0], v[1], v[2]);
      }
      try {
        s.geometry.dims = glm::ivec3(2);
        s.geometry.validate("");
      } catch (const InputError& e) {
        r.fail(*dn, "anatomy.direction", e.message());
      }
    }
    if (t.get("origin")) {
      s.geometry.origin = r.vec3(t, c, "origin", {});
      a.centre_on_origin = false;
    }
  } else if (src == "dicom") {
    a.source = AnatomyDescription::Source::dicom;
    if (!t.get("path")) r.missing(t, c, "path");
    a.dicom.path = r.path(*t.get("path"), "anatomy.path", r.string(t, c, "path", ""));
    a.dicom.series_uid = r.string(t, c, "series", "");
    const std::string uneven = r.string(t, c, "uneven_spacing", "refuse");
    if (uneven != "refuse" && uneven != "resample")
      r.fail(*t.get("uneven_spacing"), "anatomy.uneven_spacing",
             "expected \"refuse\" or \"resample\"");
    a.dicom.resample_uneven = uneven == "resample";
    a.dicom.structures = r.boolean(t, c, "structures", true);
    a.dicom.beams = r.boolean(t, c, "beams", true);
    a.centre_on_origin = false;
  } else if (src == "volume_file") {
    a.source = AnatomyDescription::Source::volume_file;
    if (!t.get("path")) r.missing(t, c, "path");
    a.volume_file = r.path(*t.get("path"), "anatomy.path", r.string(t, c, "path", ""));
    a.centre_on_origin = false;
  } else {
    r.fail(*t.get("source"), "anatomy.source",
           "expected \"phantom\", \"raw_slices\", \"dicom\" or \"volume_file\"");
  }
  a.hu_offset = r.number(t, c, "hu_offset", a.hu_offset);
  a.upsample = r.integer(t, c, "upsample", 1);
  if (a.upsample < 1 || a.upsample > 4)
    r.fail(*t.get("upsample"), "anatomy.upsample", "must be a whole number from 1 to 4");
  r.tables(t, c, "surface", [&](const toml::table& s, const std::string& sc) {
    a.surfaces.push_back(read_surface(r, s, sc));
  });
  return a;
}

StructureDescription read_structure(Reader& r, const toml::table& t, const std::string& c) {
  r.only(t, c, {"name", "color", "opacity", "visible", "shape", "centre", "radius", "radii"});
  StructureDescription s;
  s.where = r.where(t);
  if (!t.get("name")) r.missing(t, c, "name");
  s.style.name = r.string(t, c, "name", "");
  s.style.color = r.color(t, c, "color", glm::vec3(1.0f, 0.3f, 0.3f));
  s.style.opacity = float(r.unit_interval(t, c, "opacity", 0.6));
  s.style.visible = r.boolean(t, c, "visible", true);
  const std::string shape = r.string(t, c, "shape", "none");
  if (shape == "none") return s;
  if (shape == "sphere")
    s.shape = StructureDescription::Shape::sphere;
  else if (shape == "ellipsoid")
    s.shape = StructureDescription::Shape::ellipsoid;
  else if (shape == "box")
    s.shape = StructureDescription::Shape::box;
  else
    r.fail(*t.get("shape"), c + ".shape", "expected \"sphere\", \"ellipsoid\" or \"box\"");
  s.centre = r.required_vec3(t, c, "centre");
  if (s.shape == StructureDescription::Shape::sphere) {
    if (!t.get("radius")) r.missing(t, c, "radius");
    s.radii = glm::dvec3(r.positive(t, c, "radius", 1.0));
  } else {
    s.radii = r.required_vec3(t, c, "radii");
    if (!(s.radii.x > 0 && s.radii.y > 0 && s.radii.z > 0))
      r.fail(*t.get("radii"), c + ".radii", "must be > 0");
  }
  return s;
}

DoseDescription read_dose(Reader& r, const toml::table& t) {
  const std::string c = "dose";
  r.only(t, c,
         {"source", "spacing", "prescription", "body_threshold", "unit", "surface", "relative",
          "address", "voxel", "machine", "heterogeneity", "scatter", "inverse_square", "wait"});
  DoseDescription d;
  d.where = r.where(t);
  const std::string src = r.string(t, c, "source", "analytic");
  if (src == "dicom")
    d.source = DoseDescription::Source::dicom;
  else if (src == "engine")
    d.source = DoseDescription::Source::engine;
  else if (src == "link")
    d.source = DoseDescription::Source::link;
  else if (src != "analytic")
    r.fail(*t.get("source"), "dose.source",
           "expected \"analytic\", \"dicom\", \"engine\" or \"link\"");
  d.address = r.string(t, c, "address", d.address);
  d.voxel = r.string(t, c, "voxel", d.voxel);
  if (d.voxel != "u8" && d.voxel != "u16" && d.voxel != "f32")
    r.fail(*t.get("voxel"), "dose.voxel", "expected \"u8\", \"u16\" or \"f32\"");
  if (t.get("machine"))
    d.machine = r.path(*t.get("machine"), "dose.machine", r.string(t, c, "machine", "")).string();
  d.heterogeneity = r.boolean(t, c, "heterogeneity", true);
  d.scatter = r.boolean(t, c, "scatter", true);
  d.inverse_square = r.boolean(t, c, "inverse_square", true);
  d.wait_s = r.positive(t, c, "wait", 60.0);
  d.relative_to_max = r.boolean(t, c, "relative", false);
  d.spacing_mm = r.positive(t, c, "spacing", 3.0);
  d.prescription_gy = r.positive(t, c, "prescription", 60.0);
  d.body_threshold = r.number(t, c, "body_threshold", 0.0);
  d.unit = r.string(t, c, "unit", "Gy");
  r.tables(t, c, "surface", [&](const toml::table& s, const std::string& sc) {
    if (d.surfaces.size() == size_t(kMaxDoseSurfaces))
      r.fail(s, sc, "at most 3 dose isosurfaces are supported");
    d.surfaces.push_back(read_surface(r, s, sc));
  });
  return d;
}

BeamDescription read_beam(Reader& r, const toml::table& t, const std::string& c) {
  r.only(t, c,
         {"name", "isocentre", "gantry", "collimator", "couch", "sad", "jaws", "weight", "color",
          "outline"});
  BeamDescription b;
  b.beam.name = r.string(t, c, "name", c);
  b.beam.isocentre = r.required_vec3(t, c, "isocentre");
  b.beam.gantry_deg = r.number(t, c, "gantry", 0.0);
  b.beam.collimator_deg = r.number(t, c, "collimator", 0.0);
  b.beam.couch_deg = r.number(t, c, "couch", 0.0);
  b.beam.sad_mm = r.positive(t, c, "sad", 1000.0);
  if (const toml::node* j = t.get("jaws")) {
    auto v = r.numbers(*j, c + ".jaws", 4);
    if (!(v[0] < v[1] && v[2] < v[3]))
      r.fail(*j, c + ".jaws", "expected [x1, x2, y1, y2] with x1 < x2 and y1 < y2");
    b.beam.x1_mm = v[0];
    b.beam.x2_mm = v[1];
    b.beam.y1_mm = v[2];
    b.beam.y2_mm = v[3];
  }
  b.beam.weight = r.positive(t, c, "weight", 1.0);
  b.color = r.color(t, c, "color", b.color);
  b.outline = r.boolean(t, c, "outline", true);
  return b;
}

CutPlaneDescription read_cut_plane(Reader& r, const toml::table& t) {
  const std::string c = "cut_plane";
  r.only(t, c,
         {"point", "normal", "window", "level", "opacity", "cut_away", "contours", "contour_colors",
          "contour_width_px"});
  CutPlaneDescription p;
  p.plane.point = r.required_vec3(t, c, "point");
  p.plane.normal = r.direction(t, c, "normal", {0.0, 0.0, 1.0});
  p.style.window = float(r.positive(t, c, "window", 400.0));
  p.style.level = float(r.number(t, c, "level", 40.0));
  p.opacity = float(r.unit_interval(t, c, "opacity", 1.0));
  p.style.cut_away_viewer_side = r.boolean(t, c, "cut_away", false);
  p.style.contour_width_px = float(r.positive(t, c, "contour_width_px", 1.5));
  if (const toml::node* n = t.get("contours")) {
    for (double v : r.numbers(*n, c + ".contours", 0)) p.style.contour_levels.push_back(float(v));
    if (p.style.contour_levels.size() > size_t(kMaxContourLevels))
      r.fail(*n, c + ".contours", "at most 7 isocontour levels are supported");
  }
  // A palette of distinct colours for levels given without colours.
  static const glm::vec3 palette[kMaxContourLevels] = {
      {1.0f, 0.15f, 0.15f}, {1.0f, 0.6f, 0.0f}, {1.0f, 1.0f, 0.0f}, {0.2f, 1.0f, 0.2f},
      {0.0f, 0.9f, 1.0f},   {0.3f, 0.4f, 1.0f}, {1.0f, 0.3f, 1.0f}};
  if (const toml::node* n = t.get("contour_colors")) {
    const toml::array* a = n->as_array();
    if (!a || a->size() != p.style.contour_levels.size())
      r.fail(*n, c + ".contour_colors", "expected one [r, g, b] per contour level");
    for (size_t i = 0; i < a->size(); ++i) {
      auto v = r.numbers((*a)[i], c + ".contour_colors", 3);
      p.style.contour_colors.push_back({float(v[0]), float(v[1]), float(v[2])});
    }
  } else {
    for (size_t i = 0; i < p.style.contour_levels.size(); ++i)
      p.style.contour_colors.push_back(palette[i]);
  }
  return p;
}

void read_camera(Reader& r, const toml::table& t, CameraDescription& cam) {
  const std::string c = "camera";
  r.only(t, c,
         {"projection", "eye", "target", "up", "fov_deg", "height_mm", "ipd_mm", "convergence_mm"});
  const std::string proj = r.string(t, c, "projection", "perspective");
  if (proj == "perspective")
    cam.projection = Camera::Projection::perspective;
  else if (proj == "orthographic")
    cam.projection = Camera::Projection::orthographic;
  else
    r.fail(*t.get("projection"), "camera.projection",
           "expected \"perspective\" or \"orthographic\"");
  cam.eye = r.vec3(t, c, "eye", cam.eye);
  cam.target = r.vec3(t, c, "target", cam.target);
  cam.up = r.direction(t, c, "up", cam.up);
  cam.fov_deg = r.positive(t, c, "fov_deg", cam.fov_deg);
  if (cam.fov_deg >= 179.0) r.fail(*t.get("fov_deg"), "camera.fov_deg", "must be < 179");
  cam.height_mm = r.positive(t, c, "height_mm", cam.height_mm);
  if (glm::length(cam.target - cam.eye) == 0.0)
    r.fail(t, "camera.target", "must differ from camera.eye");
  if (t.get("ipd_mm")) {
    const toml::node* n = t.get("ipd_mm");
    cam.ipd_mm = r.number(*n, "camera.ipd_mm");
    if (*cam.ipd_mm < 0.0) r.fail(*n, "camera.ipd_mm", "must be >= 0");
    cam.convergence_mm = r.positive(t, c, "convergence_mm", glm::length(cam.target - cam.eye));
  }
}

constexpr const char* kAxisNames[] = {"x",      "y",    "z",     "rx",    "ry",   "rz",
                                      "slider", "dial", "wheel", "hat_x", "hat_y"};
constexpr const char* kTargetNames[] = {"none",
                                        "beam.gantry",
                                        "beam.collimator",
                                        "beam.field_x",
                                        "beam.field_y",
                                        "beam.field",
                                        "beam.isocentre_x",
                                        "beam.isocentre_y",
                                        "beam.isocentre_z",
                                        "beam.weight",
                                        "cut_plane.offset",
                                        "camera.yaw",
                                        "camera.pitch",
                                        "camera.zoom",
                                        "dose.isovalue",
                                        "cut_plane.contours"};
constexpr const char* kActionNames[] = {"none",      "next_beam",  "previous_beam",
                                        "next_mode", "reset_view", "toggle_cut_plane"};
static_assert(std::size(kTargetNames) == size_t(SteerTarget::contour_scale) + 1);
static_assert(std::size(kActionNames) == size_t(SteerAction::toggle_cut_plane) + 1);

// The index of `value` among `names`, or a failure listing them.
template <size_t N>
int one_of(Reader& r, const toml::table& t, const std::string& ctx, const char* key,
           const char* const (&names)[N], const std::string& def) {
  const std::string v = r.string(t, ctx, key, def);
  for (size_t i = 0; i < N; ++i)
    if (v == names[i]) return int(i);
  std::string list;
  for (size_t i = 0; i < N; ++i) list += std::string(i ? ", " : "") + "\"" + names[i] + "\"";
  r.fail(t.get(key) ? *t.get(key) : static_cast<const toml::node&>(t), Reader::join(ctx, key),
         "expected one of " + list);
}

InputDeviceDescription read_input_device(Reader& r, const toml::table& t, const std::string& c) {
  r.only(t, c, {"source", "path", "script", "device"});
  InputDeviceDescription d;
  d.where = r.where(t);
  static const char* const kSources[] = {"none",      "script", "replay",
                                         "simulated", "hidraw", "libusb"};
  d.source = InputDeviceDescription::Source(one_of(r, t, c, "source", kSources, "none"));
  using S = InputDeviceDescription::Source;
  if (const toml::node* n = t.get("path")) {
    const std::string p = r.string(t, c, "path", "");
    d.path =
        (d.source == S::script || d.source == S::replay) ? r.path(*n, c + ".path", p).string() : p;
  }
  d.script = r.string(t, c, "script", "");
  d.device = r.integer(t, c, "device", 0);
  if (d.device < 0) r.fail(*t.get("device"), c + ".device", "must be >= 0");
  if (d.source == S::script && d.path.empty() && d.script.empty())
    r.fail(t, c, "a script source needs 'path' or an inline 'script'");
  if ((d.source == S::replay || d.source == S::hidraw || d.source == S::libusb) && d.path.empty())
    r.missing(t, c, "path");
  return d;
}

// A [transfer_function] table: points [[value, r, g, b, extinction], ...] and step_mm.
void read_transfer_function(Reader& r, const toml::table& tf, const std::string& c,
                            std::vector<TransferPoint>* points, std::string* where,
                            float* step_mm) {
  r.only(tf, c, {"points", "step_mm"});
  *where = r.where(tf);
  *step_mm = float(r.positive(tf, c, "step_mm", *step_mm));
  const toml::node* pts = tf.get("points");
  if (!pts || !pts->as_array())
    r.fail(tf, c + ".points", "expected [[value, r, g, b, extinction], ...]");
  for (const auto& e : *pts->as_array()) {
    auto v = r.numbers(e, c + ".points", 5);
    points->push_back({float(v[0]), {float(v[1]), float(v[2]), float(v[3])}, float(v[4])});
  }
}

UltrasoundDescription read_ultrasound(Reader& r, const toml::table& t) {
  const std::string c = "ultrasound";
  r.only(t, c,
         {"source",
          "path",
          "server",
          "image",
          "pose",
          "config",
          "probe_tool",
          "reference_tool",
          "tracker",
          "probe_sensor",
          "reference_sensor",
          "origin",
          "size_mm",
          "spacing_mm",
          "interpolation",
          "compounding",
          "fill",
          "temporal_offset_ms",
          "T_patient_reference",
          "publish_hz",
          "surface",
          "transfer_function",
          "on_cut_plane",
          "outlines"});
  UltrasoundDescription u;
  u.where = r.where(t);
  static const char* const kSources[] = {"sequence", "v4l2", "plus"};
  u.source = UltrasoundDescription::Source(one_of(r, t, c, "source", kSources, "sequence"));
  const bool sequence = u.source == UltrasoundDescription::Source::sequence;
  const bool plus = u.source == UltrasoundDescription::Source::plus;
  if (plus) {
    if (t.get("path"))
      r.fail(*t.get("path"), c + ".path", "a plus source takes a server, not a path");
    if (!t.get("server")) r.missing(t, c, "server");
    u.server = r.string(t, c, "server", "");
    u.image_device = r.string(t, c, "image", u.image_device);
    static const char* const kPose[] = {"embedded", "transforms"};
    u.embedded_pose = one_of(r, t, c, "pose", kPose, "embedded") == 0;
  } else {
    for (const char* k : {"server", "image", "pose"})
      if (t.get(k)) r.fail(*t.get(k), c + "." + k, "only a plus source takes it");
    if (!t.get("path")) r.missing(t, c, "path");
    const std::string p = r.string(t, c, "path", "");
    u.path = sequence ? r.path(*t.get("path"), c + ".path", p).string() : p;
  }
  if (!t.get("config")) r.missing(t, c, "config");
  u.config = r.path(*t.get("config"), c + ".config", r.string(t, c, "config", "")).string();
  u.probe_tool = r.string(t, c, "probe_tool", u.probe_tool);
  u.reference_tool = r.string(t, c, "reference_tool", u.reference_tool);
  if (const toml::table* j = r.table(t, c, "tracker"))
    u.tracker = read_input_device(r, *j, c + ".tracker");
  u.probe_sensor = r.integer(t, c, "probe_sensor", 0);
  u.reference_sensor = r.integer(t, c, "reference_sensor", -1);
  if (u.probe_sensor < 0 || u.probe_sensor > 7)
    r.fail(*t.get("probe_sensor"), c + ".probe_sensor", "must lie in [0, 7]");
  if (u.reference_sensor < -1 || u.reference_sensor > 7 || u.reference_sensor == u.probe_sensor)
    r.fail(*t.get("reference_sensor"), c + ".reference_sensor",
           "must lie in [0, 7] and differ from probe_sensor, or be -1");
  if (t.get("origin")) u.origin = r.vec3(t, c, "origin", {});
  if (t.get("size_mm")) {
    u.size_mm = r.vec3(t, c, "size_mm", {});
    for (int a = 0; a < 3; ++a)
      if (!((*u.size_mm)[a] > 0)) r.fail(*t.get("size_mm"), c + ".size_mm", "must be > 0");
  }
  if (u.origin.has_value() != u.size_mm.has_value()) r.fail(t, c, "origin and size_mm go together");
  if (!sequence && !u.origin)
    r.fail(t, c, "a live (v4l2 or plus) source needs the grid: origin and size_mm");
  if (u.source == UltrasoundDescription::Source::v4l2 &&
      u.tracker.source == InputDeviceDescription::Source::none)
    r.fail(t, c, "a live (v4l2) source needs a [ultrasound.tracker] for the probe's pose");
  if (t.get("spacing_mm")) u.spacing_mm = r.positive(t, c, "spacing_mm", 0.5);
  if (u.spacing_mm && (*u.spacing_mm < 0.05 || *u.spacing_mm > 20.0))
    r.fail(*t.get("spacing_mm"), c + ".spacing_mm", "must lie in [0.05, 20]");
  // Unset: the configuration says.
  static const char* const kInterp[] = {"nearest", "linear"};
  if (t.get("interpolation"))
    u.interpolation = kInterp[one_of(r, t, c, "interpolation", kInterp, "")];
  static const char* const kComp[] = {"mean", "maximum", "latest"};
  if (t.get("compounding")) u.compounding = kComp[one_of(r, t, c, "compounding", kComp, "")];
  static const char* const kFill[] = {
      "config",           "none", "nearest", "gaussian", "gaussian_accumulation",
      "inverse_distance", "stick"};
  if (t.get("fill")) u.fill = kFill[one_of(r, t, c, "fill", kFill, "")];
  u.temporal_offset_ms = r.number(t, c, "temporal_offset_ms", 0.0);
  if (std::abs(u.temporal_offset_ms) > 1000.0)
    r.fail(*t.get("temporal_offset_ms"), c + ".temporal_offset_ms", "must lie in [-1000, 1000]");
  if (const toml::node* n = t.get("T_patient_reference"))
    u.T_patient_reference = r.rigid_transform(*n, c + ".T_patient_reference");
  u.publish_hz = r.positive(t, c, "publish_hz", u.publish_hz);
  if (u.publish_hz > 120.0) r.fail(*t.get("publish_hz"), c + ".publish_hz", "must be <= 120");
  r.tables(t, c, "surface", [&](const toml::table& st, const std::string& sc) {
    u.surfaces.push_back(read_surface(r, st, sc));
  });
  if (u.surfaces.size() > size_t(kMaxUltrasoundSurfaces))
    r.fail(*t.get("surface"), c + ".surface",
           "at most " + std::to_string(kMaxUltrasoundSurfaces) + " ultrasound isosurfaces");
  if (const toml::table* tf = r.table(t, c, "transfer_function"))
    read_transfer_function(r, *tf, c + ".transfer_function", &u.transfer_points, &u.transfer_where,
                           &u.transfer_step_mm);
  u.on_cut_plane = r.boolean(t, c, "on_cut_plane", true);
  u.outlines = r.boolean(t, c, "outlines", true);
  return u;
}

SessionDescription read_session(Reader& r, const toml::table& t) {
  const std::string c = "session";
  r.only(t, c,
         {"joystick", "six_dof", "head_tracker", "view", "stereo", "width", "height", "seconds",
          "ipd_mm", "prediction_ms", "partial_dose", "screen", "hmd", "video", "camera_tracker"});
  SessionDescription s;
  s.where = r.where(t);
  if (const toml::table* j = r.table(t, c, "joystick"))
    s.joystick = read_input_device(r, *j, c + ".joystick");
  if (const toml::table* j = r.table(t, c, "six_dof"))
    s.six_dof = read_input_device(r, *j, c + ".six_dof");
  if (const toml::table* j = r.table(t, c, "head_tracker"))
    s.head_tracker = read_input_device(r, *j, c + ".head_tracker");
  if (const toml::table* j = r.table(t, c, "camera_tracker"))
    s.camera_tracker = read_input_device(r, *j, c + ".camera_tracker");
  static const char* const kViews[] = {"orbit", "screen", "hmd", "video"};
  static const char* const kStereo[] = {"mono", "side_by_side", "top_bottom", "frame_sequential",
                                        "anaglyph"};
  s.view = SessionDescription::View(one_of(r, t, c, "view", kViews, "orbit"));
  s.stereo = SessionDescription::Stereo(one_of(r, t, c, "stereo", kStereo, "mono"));
  s.width = r.integer(t, c, "width", s.width);
  s.height = r.integer(t, c, "height", s.height);
  for (const char* k : {"width", "height"})
    if (const toml::node* n = t.get(k)) {
      const int v = r.integer(t, c, k, 0);
      if (v < 16 || v > 8192) r.fail(*n, c + "." + k, "must lie in [16, 8192]");
    }
  s.seconds = r.number(t, c, "seconds", 0.0);
  if (s.seconds < 0.0) r.fail(*t.get("seconds"), c + ".seconds", "must be >= 0");
  s.ipd_mm = r.number(t, c, "ipd_mm", s.ipd_mm);
  if (s.ipd_mm < 0.0 || s.ipd_mm > 100.0)
    r.fail(*t.get("ipd_mm"), c + ".ipd_mm", "must lie in [0, 100]");
  s.prediction_ms = r.number(t, c, "prediction_ms", s.prediction_ms);
  s.partial_dose = r.boolean(t, c, "partial_dose", false);
  if (s.view == SessionDescription::View::hmd && s.stereo != SessionDescription::Stereo::mono &&
      s.stereo != SessionDescription::Stereo::side_by_side)
    r.fail(*t.get("stereo"), c + ".stereo", "an HMD shows its eyes side by side");
  if (s.view == SessionDescription::View::hmd) s.stereo = SessionDescription::Stereo::side_by_side;
  if (const toml::table* v = r.table(t, c, "video")) {
    const std::string cv = c + ".video";
    r.only(
        *v, cv,
        {"source", "path", "tool", "sensor", "intrinsics", "T_sensor_camera", "T_patient_tracker"});
    auto& vd = s.video;
    vd.where = r.where(*v);
    static const char* const kVideo[] = {"none", "sequence", "v4l2"};
    vd.source = SessionDescription::Video::Source(one_of(r, *v, cv, "source", kVideo, "none"));
    if (!v->get("path")) r.missing(*v, cv, "path");
    const std::string p = r.string(*v, cv, "path", "");
    vd.path = vd.source == SessionDescription::Video::Source::sequence
                  ? r.path(*v->get("path"), cv + ".path", p).string()
                  : p;
    vd.tool = r.string(*v, cv, "tool", vd.tool);
    vd.sensor = r.integer(*v, cv, "sensor", 0);
    if (vd.sensor < 0 || vd.sensor > 7)
      r.fail(*v->get("sensor"), cv + ".sensor", "must lie in [0, 7]");
    const toml::node* in = v->get("intrinsics");
    if (!in) r.missing(*v, cv, "intrinsics");
    const auto k = r.numbers(*in, cv + ".intrinsics", 4);
    if (!(k[0] > 0 && k[1] > 0)) r.fail(*in, cv + ".intrinsics", "fx and fy must be > 0");
    for (int i = 0; i < 4; ++i) vd.intrinsics[size_t(i)] = k[size_t(i)];
    for (const char* key : {"T_sensor_camera", "T_patient_tracker"}) {
      const toml::node* n = v->get(key);
      if (!n) continue;
      (std::string(key) == "T_sensor_camera" ? vd.T_sensor_camera : vd.T_patient_tracker) =
          r.rigid_transform(*n, cv + "." + key);
    }
  }
  if (s.view == SessionDescription::View::video) {
    if (s.video.source == SessionDescription::Video::Source::none)
      r.fail(*t.get("view"), c + ".view", "video see-through needs a [session.video] source");
    if (s.stereo != SessionDescription::Stereo::mono)
      r.fail(*t.get("view"), c + ".view", "video see-through shows one camera: stereo = \"mono\"");
    if (s.video.source == SessionDescription::Video::Source::v4l2 &&
        s.camera_tracker.source == InputDeviceDescription::Source::none)
      r.fail(*t.get("view"), c + ".view",
             "a V4L2 camera needs a [session.camera_tracker] for its pose");
  }
  if (const toml::table* sc = r.table(t, c, "screen")) {
    const std::string cs = c + ".screen";
    r.only(*sc, cs, {"lower_left", "lower_right", "upper_left", "nominal_eye"});
    s.screen_lower_left = r.vec3(*sc, cs, "lower_left", s.screen_lower_left);
    s.screen_lower_right = r.vec3(*sc, cs, "lower_right", s.screen_lower_right);
    s.screen_upper_left = r.vec3(*sc, cs, "upper_left", s.screen_upper_left);
    s.nominal_eye = r.vec3(*sc, cs, "nominal_eye", s.nominal_eye);
    const glm::dvec3 right = s.screen_lower_right - s.screen_lower_left;
    const glm::dvec3 up = s.screen_upper_left - s.screen_lower_left;
    if (!(glm::length(right) > 1.0 && glm::length(up) > 1.0) ||
        std::abs(glm::dot(glm::normalize(right), glm::normalize(up))) > 1e-6)
      r.fail(*sc, cs, "the corners must span a rectangle (right angle at lower_left)");
    const glm::dvec3 n = glm::normalize(glm::cross(right, up));
    if (!(glm::dot(s.nominal_eye - s.screen_lower_left, n) > 1.0))
      r.fail(*sc, cs + ".nominal_eye", "must lie in front of the screen");
  }
  if (const toml::table* h = r.table(t, c, "hmd")) {
    const std::string ch = c + ".hmd";
    r.only(*h, ch, {"fov_deg", "k", "scale"});
    if (const toml::node* n = h->get("fov_deg")) {
      auto v = r.numbers(*n, ch + ".fov_deg", 4);
      for (double a : v)
        if (!(a > 1.0 && a < 89.0))
          r.fail(*n, ch + ".fov_deg", "each half-angle must lie in (1, 89)");
      for (int i = 0; i < 4; ++i) s.hmd_fov_deg[size_t(i)] = v[size_t(i)];
    }
    if (const toml::node* n = h->get("k")) {
      auto v = r.numbers(*n, ch + ".k", 4);
      if (!(v[0] > 0.0)) r.fail(*n, ch + ".k", "k0 must be > 0");
      for (int i = 0; i < 4; ++i) s.hmd_k[size_t(i)] = v[size_t(i)];
    }
    s.hmd_scale = r.positive(*h, ch, "scale", s.hmd_scale);
  }
  return s;
}

ControlsDescription read_controls(Reader& r, const toml::table& t) {
  const std::string c = "controls";
  r.only(t, c,
         {"dead_zone", "axis", "button", "six_dof", "six_dof_mm_per_s", "six_dof_deg_per_s",
          "edit_rate_hz", "edits_in_flight", "defaults"});
  ControlsDescription d =
      r.boolean(t, c, "defaults", true) ? default_controls() : ControlsDescription{};
  d.where = r.where(t);
  d.dead_zone = r.unit_interval(t, c, "dead_zone", d.dead_zone);
  if (d.dead_zone > 0.9) r.fail(*t.get("dead_zone"), c + ".dead_zone", "must be <= 0.9");
  // Bindings given here replace the defaults' for the same axis or button.
  r.tables(t, c, "axis", [&](const toml::table& a, const std::string& ca) {
    r.only(a, ca, {"axis", "target", "rate"});
    if (!a.get("axis")) r.missing(a, ca, "axis");
    AxisBinding b;
    b.axis = one_of(r, a, ca, "axis", kAxisNames, "x");
    b.target = SteerTarget(one_of(r, a, ca, "target", kTargetNames, "none"));
    b.rate = r.number(a, ca, "rate", 0.0);
    std::erase_if(d.axes, [&](const AxisBinding& o) { return o.axis == b.axis; });
    d.axes.push_back(b);
  });
  r.tables(t, c, "button", [&](const toml::table& a, const std::string& ca) {
    r.only(a, ca, {"button", "action"});
    if (!a.get("button")) r.missing(a, ca, "button");
    ButtonBinding b;
    b.button = r.integer(a, ca, "button", 1);
    if (b.button < 1 || b.button > 64)
      r.fail(*a.get("button"), ca + ".button", "must lie in [1, 64]");
    b.action = SteerAction(one_of(r, a, ca, "action", kActionNames, "none"));
    std::erase_if(d.buttons, [&](const ButtonBinding& o) { return o.button == b.button; });
    d.buttons.push_back(b);
  });
  static const char* const kSixDof[] = {"camera", "cut_plane", "none"};
  d.six_dof = ControlsDescription::SixDof(one_of(r, t, c, "six_dof", kSixDof, "camera"));
  d.six_dof_mm_per_s = r.positive(t, c, "six_dof_mm_per_s", d.six_dof_mm_per_s);
  d.six_dof_deg_per_s = r.positive(t, c, "six_dof_deg_per_s", d.six_dof_deg_per_s);
  d.edit_rate_hz = r.positive(t, c, "edit_rate_hz", d.edit_rate_hz);
  d.edits_in_flight = r.integer(t, c, "edits_in_flight", d.edits_in_flight);
  if (d.edits_in_flight < 1 || d.edits_in_flight > 32)
    r.fail(*t.get("edits_in_flight"), c + ".edits_in_flight", "must lie in [1, 32]");
  return d;
}
}  // namespace

SceneDescription parse_scene(std::string_view text, const std::filesystem::path& path) {
  toml::table root;
  try {
    root = toml::parse(text, path.string());
  } catch (const toml::parse_error& e) {
    const auto& b = e.source().begin;
    throw InputError(path.string() + ":" + std::to_string(b.line) + ":" + std::to_string(b.column),
                     std::string(e.description()));
  }
  Reader r(path);
  r.only(root, "", {"title",  "mode",      "background",        "opacity_cutoff",
                    "legend", "anatomy",   "structure",         "dose",
                    "beam",   "cut_plane", "transfer_function", "mip",
                    "camera", "light",     "lighting",          "polygon",
                    "line",   "session",   "controls",          "ultrasound"});
  SceneDescription s;
  s.file = path;
  s.title = r.string(root, "", "title", path.stem().string());
  const std::string mode = r.string(root, "", "mode", "isosurface");
  if (mode == "isosurface")
    s.mode = RenderMode::isosurface;
  else if (mode == "dvr")
    s.mode = RenderMode::dvr;
  else if (mode == "dvr_shaded")
    s.mode = RenderMode::dvr_shaded;
  else if (mode == "mip")
    s.mode = RenderMode::mip;
  else
    r.fail(*root.get("mode"), "mode",
           "expected \"isosurface\", \"dvr\", \"dvr_shaded\" or \"mip\"");
  s.background = r.color(root, "", "background", s.background);
  s.opacity_cutoff = float(r.unit_interval(root, "", "opacity_cutoff", 0.98));
  s.legend = r.boolean(root, "", "legend", true);

  if (const toml::table* a = r.table(root, "", "anatomy")) {
    s.anatomy = read_anatomy(r, *a);
    if (s.anatomy->surfaces.size() > size_t(kMaxAnatomySurfaces))
      r.fail(*a, "anatomy.surface", "at most 8 anatomy isosurfaces are supported");
  }
  r.tables(root, "", "structure", [&](const toml::table& t, const std::string& c) {
    s.structures.push_back(read_structure(r, t, c));
  });
  if (const toml::table* d = r.table(root, "", "dose")) s.dose = read_dose(r, *d);
  if (const toml::table* u = r.table(root, "", "ultrasound")) s.ultrasound = read_ultrasound(r, *u);
  r.tables(root, "", "beam", [&](const toml::table& t, const std::string& c) {
    s.beams.push_back(read_beam(r, t, c));
  });
  if (s.dose && s.dose->source == DoseDescription::Source::analytic && s.beams.empty())
    r.fail(*root.get("dose"), "dose", "analytic dose needs [[beam]]s");
  if (const toml::table* p = r.table(root, "", "cut_plane")) s.cut_plane = read_cut_plane(r, *p);
  if (const toml::table* tf = r.table(root, "", "transfer_function"))
    read_transfer_function(r, *tf, "transfer_function", &s.transfer_points, &s.transfer_where,
                           &s.dvr_step_mm);
  if (const toml::table* m = r.table(root, "", "mip")) {
    r.only(*m, "mip", {"window", "level"});
    s.mip_window = float(r.positive(*m, "mip", "window", 2000.0));
    s.mip_level = float(r.number(*m, "mip", "level", 1000.0));
  }
  if (const toml::table* c = r.table(root, "", "camera")) read_camera(r, *c, s.camera);
  r.tables(root, "", "light", [&](const toml::table& t, const std::string& c) {
    r.only(t, c, {"direction", "intensity", "frame"});
    LightDescription l;
    l.direction = r.direction(t, c, "direction", l.direction);
    l.intensity = r.number(t, c, "intensity", 1.0);
    const std::string frame = r.string(t, c, "frame", "camera");
    if (frame != "camera" && frame != "patient")
      r.fail(*t.get("frame"), c + ".frame", "expected \"camera\" or \"patient\"");
    l.camera_frame = frame == "camera";
    s.lights.push_back(l);
  });
  if (const toml::table* l = r.table(root, "", "lighting")) {
    r.only(*l, "lighting", {"ambient", "diffuse", "specular", "shininess"});
    s.lighting.ambient = r.unit_interval(*l, "lighting", "ambient", s.lighting.ambient);
    s.lighting.diffuse = r.unit_interval(*l, "lighting", "diffuse", s.lighting.diffuse);
    s.lighting.specular = r.unit_interval(*l, "lighting", "specular", s.lighting.specular);
    s.lighting.shininess = r.positive(*l, "lighting", "shininess", s.lighting.shininess);
  }
  r.tables(root, "", "polygon", [&](const toml::table& t, const std::string& c) {
    r.only(t, c, {"vertices", "color", "opacity"});
    Polygon p;
    const toml::node* v = t.get("vertices");
    if (!v || !v->as_array()) r.fail(t, c + ".vertices", "expected [[x, y, z], ...]");
    for (const auto& e : *v->as_array()) {
      auto xyz = r.numbers(e, c + ".vertices", 3);
      p.vertices.push_back({xyz[0], xyz[1], xyz[2]});
    }
    p.color = r.color(t, c, "color", glm::vec3(0.8f));
    p.opacity = float(r.unit_interval(t, c, "opacity", 1.0));
    try {
      p.finalize("polygon");
    } catch (const InputError& e) {
      r.fail(*v, c + ".vertices", e.message());
    }
    if (s.polygons.size() + 1 >= size_t(kMaxPolygons)) r.fail(t, c, "too many polygons");
    s.polygons.push_back(std::move(p));
  });
  r.tables(root, "", "line", [&](const toml::table& t, const std::string& c) {
    r.only(t, c, {"from", "to", "color", "width_px", "opacity"});
    LineSegment l;
    l.a = r.required_vec3(t, c, "from");
    l.b = r.required_vec3(t, c, "to");
    l.color = r.color(t, c, "color", glm::vec3(1.0f));
    l.width_px = float(r.positive(t, c, "width_px", 1.5));
    l.opacity = float(r.unit_interval(t, c, "opacity", 1.0));
    s.lines.push_back(l);
  });
  if (const toml::table* t = r.table(root, "", "session")) s.session = read_session(r, *t);
  if (const toml::table* t = r.table(root, "", "controls")) s.controls = read_controls(r, *t);
  if (s.lights.empty()) s.lights.push_back({glm::normalize(glm::dvec3(0.3, -0.4, 1.0)), 1.0, true});
  return s;
}

const char* steer_target_name(SteerTarget t) {
  return size_t(t) < std::size(kTargetNames) ? kTargetNames[size_t(t)] : "?";
}
const char* steer_action_name(SteerAction a) {
  return size_t(a) < std::size(kActionNames) ? kActionNames[size_t(a)] : "?";
}

ControlsDescription default_controls() {
  ControlsDescription d;
  d.axes = {{0, SteerTarget::beam_gantry, 40.0},         // stick left/right: gantry, deg/s
            {1, SteerTarget::beam_field, -60.0},         // stick forward: wider field, mm/s
            {5, SteerTarget::beam_collimator, 30.0},     // twist: collimator, deg/s
            {9, SteerTarget::camera_yaw, 45.0},          // hat left/right: orbit
            {10, SteerTarget::cut_plane_offset, 30.0}};  // hat up/down: cut plane, mm/s
  d.buttons = {{1, SteerAction::next_beam},
               {2, SteerAction::previous_beam},
               {3, SteerAction::next_mode},
               {4, SteerAction::reset_view},
               {5, SteerAction::toggle_cut_plane}};
  return d;
}

SceneDescription read_scene_file(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path.string(), "cannot open scene file");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_scene(ss.str(), path);
}

}  // namespace vista
