// Quantitative answers on the image: what lies at a picked pixel or a patient-space point.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "render/ray_caster.h"

namespace vista {

struct PointQuery {
  glm::dvec3 point{0.0};
  std::optional<float> dose;            // absent outside the dose grid
  std::optional<float> anatomy;         // absent outside the anatomy grid
  std::vector<std::string> structures;  // structures whose nearest voxel contains the point
};

PointQuery query_point(const RenderScene& scene, const glm::dvec3& p);

// The 3D point seen at pixel (x, y): where the ray's accumulated opacity reached one half.
// Empty when the ray met nothing that opaque.
std::optional<PointQuery> pick_pixel(const RayCaster& caster, double x, double y);

}  // namespace vista
