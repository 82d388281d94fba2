// Dose slab IMAGE content and the revision status text.
#include "io/niu/dose_slab.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>

#include "io/niu/big_endian.h"
#include "io/niu/igtl_image.h"

namespace vista::igtl {

const char* voxel_name(DoseVoxel v) {
  return v == DoseVoxel::u8 ? "u8" : v == DoseVoxel::u16 ? "u16" : "f32";
}

std::optional<DoseVoxel> parse_voxel(std::string_view n) {
  if (n == "u8" || n == "8") return DoseVoxel::u8;
  if (n == "u16" || n == "16") return DoseVoxel::u16;
  if (n == "f32" || n == "float") return DoseVoxel::f32;
  return std::nullopt;
}

float voxel_scale(DoseVoxel v, float max_dose) {
  if (v == DoseVoxel::f32 || !(max_dose > 0) || !std::isfinite(max_dose)) return 1.0f;
  return max_dose / (v == DoseVoxel::u8 ? 255.0f : 65535.0f);
}

size_t dose_slab_content_size(const GridGeometry& g, int slices, DoseVoxel v) {
  return kImageHeaderSize + size_t(g.dims.x) * size_t(g.dims.y) * size_t(slices) * voxel_bytes(v);
}

void encode_dose_slab(const GridGeometry& g, const float* dose, int k0, int slices, DoseVoxel voxel,
                      float scale, std::span<uint8_t> out) {
  ImageHeader h;
  h.scalar_type = uint8_t(voxel);
  h.endian = 2;
  h.coordinate = 2;
  h.size = {uint16_t(g.dims.x), uint16_t(g.dims.y), uint16_t(g.dims.z)};
  set_image_to_frame(&h, g.T_patient_index());
  h.subvolume_offset = {0, 0, uint16_t(k0)};
  h.subvolume_size = {uint16_t(g.dims.x), uint16_t(g.dims.y), uint16_t(slices)};
  encode_image_header(h, out.first<kImageHeaderSize>());
  const size_t n = size_t(g.dims.x) * size_t(g.dims.y) * size_t(slices);
  const float* src = dose + size_t(k0) * size_t(g.dims.x) * size_t(g.dims.y);
  uint8_t* p = out.data() + kImageHeaderSize;
  if (voxel == DoseVoxel::f32) {
    std::memcpy(p, src, n * 4);  // little-endian host, as the header says
    return;
  }
  const float inv = 1.0f / scale, top = voxel == DoseVoxel::u8 ? 255.0f : 65535.0f;
  for (size_t i = 0; i < n; ++i) {
    const float q = std::clamp(std::nearbyint(src[i] * inv), 0.0f, top);
    if (voxel == DoseVoxel::u8) {
      p[i] = uint8_t(q);
    } else {
      const uint16_t u = uint16_t(q);
      std::memcpy(p + 2 * i, &u, 2);
    }
  }
}

Status decode_dose_slab(std::span<const uint8_t> content, DoseSlab* slab) {
  Status s = decode_image_header(content, &slab->image);
  if (s != Status::ok) return s;
  if (slab->image.components != 1) return Status::bad_image_header;
  if (content.size() - kImageHeaderSize != slab->image.data_bytes()) return Status::bad_content;
  slab->voxels = content.subspan(kImageHeaderSize);
  return Status::ok;
}

bool slab_grid(const ImageHeader& h, GridGeometry* g) {
  glm::dmat4 m = image_to_frame(h);
  if (h.coordinate == 1)
    m = glm::dmat4(glm::dvec4(-1, 0, 0, 0), glm::dvec4(0, -1, 0, 0), glm::dvec4(0, 0, 1, 0),
                   glm::dvec4(0, 0, 0, 1)) *
        m;  // RAS -> LPS negates x and y
  g->dims = {h.size[0], h.size[1], h.size[2]};
  for (int a = 0; a < 3; ++a) {
    const glm::dvec3 axis(m[a]);
    const double len = glm::length(axis);
    if (!(len > 0) || !std::isfinite(len)) return false;
    g->spacing[a] = len;
    g->direction[a] = axis / len;
  }
  g->origin = glm::dvec3(m[3]);
  return std::isfinite(g->origin.x) && std::isfinite(g->origin.y) && std::isfinite(g->origin.z);
}

namespace {
template <typename T>
T load(const uint8_t* p, bool big) {
  if (big) {
    if constexpr (sizeof(T) == 1) return T(*p);
    using U = std::conditional_t<sizeof(T) == 2, uint16_t,
                                 std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
    const U u = get_be<U>(p);
    T v;
    std::memcpy(&v, &u, sizeof(T));
    return v;
  }
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

template <typename T>
size_t copy_typed(const DoseSlab& s, float scale, float* grid) {
  const auto& h = s.image;
  const bool big = h.endian == 1;
  const size_t nx = h.size[0], ny = h.size[1];
  const uint8_t* p = s.voxels.data();
  size_t bad = 0;
  for (size_t k = 0; k < h.subvolume_size[2]; ++k)
    for (size_t j = 0; j < h.subvolume_size[1]; ++j) {
      float* row = grid + (h.subvolume_offset[0] + (h.subvolume_offset[1] + j) * nx +
                           (h.subvolume_offset[2] + k) * nx * ny);
      for (size_t i = 0; i < h.subvolume_size[0]; ++i, p += sizeof(T)) {
        float v = float(load<T>(p, big));
        if constexpr (std::is_floating_point_v<T>) {
          if (!std::isfinite(v)) v = 0.0f, ++bad;
        } else {
          v *= scale;
        }
        row[i] = v;
      }
    }
  return bad;
}
}  // namespace

size_t copy_slab_voxels(const DoseSlab& s, float scale, float* grid) {
  switch (s.image.scalar_type) {
    case 2:
      return copy_typed<int8_t>(s, scale, grid);
    case 3:
      return copy_typed<uint8_t>(s, scale, grid);
    case 4:
      return copy_typed<int16_t>(s, scale, grid);
    case 5:
      return copy_typed<uint16_t>(s, scale, grid);
    case 6:
      return copy_typed<int32_t>(s, scale, grid);
    case 7:
      return copy_typed<uint32_t>(s, scale, grid);
    case 10:
      return copy_typed<float>(s, scale, grid);
    default:
      return copy_typed<double>(s, scale, grid);
  }
}

std::string format_revision(const RevisionInfo& r) {
  char text[256];
  std::snprintf(text, sizeof text,
                "revision=%u voxel=%s scale=%.9g slices=%d edits=%u compute_ms=%.3f "
                "computed_ns=%lld pass=%s",
                r.revision, voxel_name(r.voxel), double(r.scale), r.slices, r.edits, r.compute_ms,
                static_cast<long long>(r.computed_ns), r.coarse ? "coarse" : "full");
  return text;
}

namespace {
template <typename T>
bool number(std::string_view v, T* out) {
  const auto [end, ec] = std::from_chars(v.data(), v.data() + v.size(), *out);
  return ec == std::errc() && end == v.data() + v.size();
}
}  // namespace

bool parse_revision(std::string_view text, RevisionInfo* r) {
  while (!text.empty()) {
    const size_t space = text.find(' ');
    const std::string_view word = text.substr(0, space);
    text = space == std::string_view::npos ? std::string_view() : text.substr(space + 1);
    const size_t eq = word.find('=');
    if (eq == std::string_view::npos) continue;
    const std::string_view key = word.substr(0, eq), value = word.substr(eq + 1);
    bool ok = true;
    if (key == "revision") {
      ok = number(value, &r->revision);
    } else if (key == "voxel") {
      const auto v = parse_voxel(value);
      ok = v.has_value();
      if (ok) r->voxel = *v;
    } else if (key == "scale") {
      ok = number(value, &r->scale) && std::isfinite(r->scale) && r->scale > 0;
    } else if (key == "slices") {
      ok = number(value, &r->slices) && r->slices >= 0;
    } else if (key == "edits") {
      ok = number(value, &r->edits);
    } else if (key == "compute_ms") {
      ok = number(value, &r->compute_ms);
    } else if (key == "computed_ns") {
      ok = number(value, &r->computed_ns);
    } else if (key == "pass") {
      ok = value == "coarse" || value == "full";
      r->coarse = value == "coarse";
    }
    if (!ok) return false;
  }
  return true;
}

}  // namespace vista::igtl
