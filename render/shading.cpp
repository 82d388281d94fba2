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

void ShadingTable::rebuild(const Lighting& lighting, const glm::dvec3& view_dir) {
  // A flat voxel has no normal; it is lit as if it faced the viewer, so it neither darkens
  // nor flickers.
  const ShadeTerms flat = shade(lighting, -view_dir, view_dir);
  entries_[kNoNormal] = {flat, flat};
  for (int code = 1; code < kNormalTableSize; ++code) {
    const glm::dvec3 n = decode_normal(uint16_t(code));
    entries_[code] = {shade(lighting, n, view_dir), shade(lighting, -n, view_dir)};
  }
}

}  // namespace vista
