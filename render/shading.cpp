// Lighting model shared by table lookups (anatomy) and direct evaluation (dose, structures).
#include "render/shading.h"

#include <algorithm>
#include <cmath>

namespace vista {

ShadeTerms shade(const Lighting& lighting, const glm::dvec3& n, const glm::dvec3& view_dir) {
  double diff = lighting.ambient, spec = 0.0;
  for (const auto& light : lighting.lights) {
    const glm::dvec3 l = -light.direction;  // towards the light
    const double ndl = glm::dot(n, l);
    if (ndl <= 0.0) continue;
    diff += lighting.diffuse * light.intensity * ndl;
    const glm::dvec3 h = glm::normalize(l - view_dir);
    const double ndh = std::max(0.0, glm::dot(n, h));
    spec += lighting.specular * light.intensity * std::pow(ndh, lighting.shininess);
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
  const int first = int(int64_t(kNormalTableSize) * part / parts);
  const int last = int(int64_t(kNormalTableSize) * (part + 1) / parts);
  for (int code = first; code < last; ++code) {
    if (code == kNoNormal) {
      // A flat voxel has no normal; it is lit as if it faced the viewer, so it neither
      // darkens nor flickers.
      const ShadeTerms flat = shade(lighting_, -view_dir_, view_dir_);
      entries_[kNoNormal] = {flat, flat};
      continue;
    }
    const glm::dvec3 n = decode_normal(uint16_t(code));
    entries_[size_t(code)] = {shade(lighting_, n, view_dir_), shade(lighting_, -n, view_dir_)};
  }
}

void ShadingTable::rebuild(const Lighting& lighting, const glm::dvec3& view_dir) {
  if (prepare(lighting, view_dir)) rebuild_part(0, 1);
}

}  // namespace vista
