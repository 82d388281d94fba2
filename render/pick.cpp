// Point queries against the scene's dose, anatomy and structure volumes.
#include "render/pick.h"

#include <cmath>

namespace vista {

PointQuery query_point(const RenderScene& scene, const glm::dvec3& p) {
  PointQuery q;
  q.point = p;
  float v;
  if (scene.dose && scene.dose->sample(p, &v)) q.dose = v;
  if (scene.anatomy && scene.anatomy->sample(p, &v)) q.anatomy = v;
  if (scene.labels && scene.anatomy) {
    const glm::dvec3 ijk = scene.anatomy->geometry().index_from_patient(p);
    const glm::ivec3 n = scene.anatomy->geometry().dims;
    const glm::ivec3 i(std::lround(ijk.x), std::lround(ijk.y), std::lround(ijk.z));
    if (i.x >= 0 && i.y >= 0 && i.z >= 0 && i.x < n.x && i.y < n.y && i.z < n.z) {
      const uint32_t bits = scene.labels->bits[size_t(scene.anatomy->offset(i.x, i.y, i.z))];
      for (size_t k = 0; k < scene.structures.size(); ++k)
        if (bits & (1u << k)) q.structures.push_back(scene.structures[k].name);
    }
  }
  return q;
}

std::optional<PointQuery> pick_pixel(const RayCaster& caster, double x, double y) {
  const Ray r = caster.camera().ray(x + 0.5, y + 0.5);
  const PixelResult px = caster.cast(r);
  if (!std::isfinite(px.depth)) return std::nullopt;
  return query_point(caster.scene(), r.origin + r.direction * double(px.depth));
}

}  // namespace vista
