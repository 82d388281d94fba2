// Planar polygons composited with the volume: cut planes and reference geometry.
#pragma once

#include <array>
#include <glm/glm.hpp>
#include <vector>

#include "render/camera.h"

namespace vista {

struct Plane {
  glm::dvec3 point{0.0};
  glm::dvec3 normal{0.0, 0.0, 1.0};  // unit
  double signed_distance(const glm::dvec3& p) const { return glm::dot(p - point, normal); }
};

struct Polygon {
  std::vector<glm::dvec3> vertices;  // planar, in order around the boundary
  glm::vec3 color{1.0f};
  float opacity = 1.0f;
  bool is_cut_plane = false;  // textured with anatomy and dose isocontours
  // Derived by finalize():
  Plane plane;
  glm::dvec3 box_lo{0.0}, box_hi{0.0};
  int drop_axis = 2;  // axis ignored for the 2D point-in-polygon test

  // Computes the plane and bounding box; throws InputError for fewer than 3 vertices,
  // non-finite or collinear vertices.
  void finalize(const char* where);
  // The same without throwing (for the render thread, which must not allocate): false, and
  // the polygon hidden, when the vertices cannot make one.
  bool try_finalize();
  // No ray meets it until it is finalized again.
  void hide();
  // Distance along the ray to the polygon, or a negative value when it misses. The bounding
  // box is tested first, so most rays never reach the plane test.
  double intersect(const Ray& ray) const;
};

// The plane clipped to the parallelepiped spanned by a grid's voxel centres (empty when they
// do not meet). Vertices are ordered around the convex outline.
std::vector<glm::dvec3> clip_plane_to_box(const Plane& plane, const glm::dmat4& T_patient_index,
                                          const glm::ivec3& dims);
// The same into fixed storage, without allocating: returns the vertex count (0, or 3 to 6).
inline constexpr int kMaxBoxSection = 6;
int clip_plane_to_box(const Plane& plane, const glm::dmat4& T_patient_index, const glm::ivec3& dims,
                      std::array<glm::dvec3, kMaxBoxSection>& out);

}  // namespace vista
