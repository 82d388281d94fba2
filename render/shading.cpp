// Lighting model shared by table lookups (anatomy) and direct evaluation (dose, structures).
#include "render/shading.h"

#include <algorithm>
#include <cmath>

#include "core/rt/worker_pool.h"
#include "render/shading_table_lanes.h"

namespace vista {

namespace {
// Whether a Blinn exponent is taken by squaring (in the scalar loop and the table's lanes
// alike) rather than by std::pow.
bool whole_exponent(double e) {
  return e >= 0.0 && e <= 256.0 && e == std::floor(e);
}

// x^e for the Blinn exponent: by squaring when e is a small whole number (the usual case,
// and what the per-frame shading table spends its time on), std::pow otherwise.
double specular_power(double x, double e) {
  if (whole_exponent(e)) {
    double r = 1.0, b = x;
    for (unsigned k = unsigned(e); k; k >>= 1, b *= b)
      if (k & 1u) r *= b;
    return r;
  }
  return std::pow(x, e);
}
}  // namespace

ShadeTerms shade(const Lighting& lighting, const glm::dvec3& n, const glm::dvec3& view_dir) {
  double diff = lighting.ambient, spec = 0.0;
  for (const auto& light : lighting.lights) {
    const glm::dvec3 l = -light.direction;  // towards the light
    const double ndl = glm::dot(n, l);
    if (ndl <= 0.0) continue;
    diff += lighting.diffuse * light.intensity * ndl;
    const glm::dvec3 h = glm::normalize(l - view_dir);
    const double ndh = std::max(0.0, glm::dot(n, h));
    spec += lighting.specular * light.intensity * specular_power(ndh, lighting.shininess);
  }
  return {float(diff), float(spec)};
}

namespace {
bool same_lighting(const Lighting& a, const Lighting& b) {
  if (a.lights.size() != b.lights.size() || a.ambient != b.ambient || a.diffuse != b.diffuse ||
      a.specular != b.specular || a.shininess != b.shininess)
    return false;
  for (size_t i = 0; i < a.lights.size(); ++i)
    if (a.lights[i].direction != b.lights[i].direction ||
        a.lights[i].intensity != b.lights[i].intensity)
      return false;
  return true;
}
}  // namespace

bool ShadingTable::prepare(const Lighting& lighting, const glm::dvec3& view_dir) {
  if (valid_ && view_dir == view_dir_ && same_lighting(lighting, lighting_)) return false;
  lighting_ = lighting;  // reuses the lights' storage once it is large enough
  view_dir_ = view_dir;
  valid_ = true;
  return true;
}

void ShadingTable::rebuild_part(int part, int parts) {
  const Slice mine = slice_of(kNormalTableSize, part, parts);
  const int first = mine.begin, last = mine.end;
  // What shade() recomputes per call is fixed for the whole table: each light's direction and
  // half vector. Both orientations of a code come from the same two dot products, negated
  // (exactly: negation commutes with the rounding of a dot product).
  struct LightTerms {
    glm::dvec3 l, h;
    double diffuse, specular;
  };
  LightTerms lights[kMaxTableLights];
  const size_t n_lights = std::min(lighting_.lights.size(), size_t(kMaxTableLights));
  for (size_t i = 0; i < n_lights; ++i) {
    const DirectionalLight& light = lighting_.lights[i];
    const glm::dvec3 l = -light.direction;
    lights[i] = {l, glm::normalize(l - view_dir_), lighting_.diffuse * light.intensity,
                 lighting_.specular * light.intensity};
  }
  const bool all_fit = n_lights == lighting_.lights.size();
  const double exponent = lighting_.shininess;
  if (all_fit && whole_exponent(exponent)) {
    // The usual case, in lanes (the same operations as below, to the bit).
    TableLight table_lights[kMaxTableLights];
    for (size_t i = 0; i < n_lights; ++i)
      table_lights[i] = {{lights[i].l.x, lights[i].l.y, lights[i].l.z},
                         {lights[i].h.x, lights[i].h.y, lights[i].h.z},
                         lights[i].diffuse,
                         lights[i].specular};
    shading_table_lanes(first, last, table_lights, n_lights, lighting_.ambient, unsigned(exponent),
                        reinterpret_cast<float*>(entries_.data() + first));
    if (first <= kNoNormal && kNoNormal < last) {
      const ShadeTerms flat = shade(lighting_, -view_dir_, view_dir_);
      entries_[kNoNormal] = {flat, flat};
    }
    return;
  }
  for (int code = first; code < last; ++code) {
    if (code == kNoNormal) {
      // A flat voxel has no normal; it is lit as if it faced the viewer, so it neither
      // darkens nor flickers.
      const ShadeTerms flat = shade(lighting_, -view_dir_, view_dir_);
      entries_[kNoNormal] = {flat, flat};
      continue;
    }
    const glm::dvec3 n = decode_normal(uint16_t(code));
    if (!all_fit) {
      entries_[size_t(code)] = {shade(lighting_, n, view_dir_), shade(lighting_, -n, view_dir_)};
      continue;
    }
    double diff[2] = {lighting_.ambient, lighting_.ambient}, spec[2] = {0.0, 0.0};
    for (size_t i = 0; i < n_lights; ++i) {
      const double ndl = glm::dot(n, lights[i].l), ndh = glm::dot(n, lights[i].h);
      for (int side = 0; side < 2; ++side) {
        const double d = side ? -ndl : ndl, e = side ? -ndh : ndh;
        if (d <= 0.0) continue;
        diff[side] += lights[i].diffuse * d;
        spec[side] += lights[i].specular * specular_power(std::max(0.0, e), lighting_.shininess);
      }
    }
    entries_[size_t(code)] = {{float(diff[0]), float(spec[0])}, {float(diff[1]), float(spec[1])}};
  }
}

void ShadingTable::rebuild(const Lighting& lighting, const glm::dvec3& view_dir) {
  if (prepare(lighting, view_dir)) rebuild_part(0, 1);
}

}  // namespace vista
