// Ray/polygon intersection with bounding-box culling, and plane-box clipping for cut planes.
#include "render/polygon.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.h"

namespace vista {

void Polygon::finalize(const char* where) {
  if (vertices.size() < 3) throw InputError(where, "a polygon needs at least 3 vertices");
  for (const auto& v : vertices)
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z))
      throw InputError(where, "polygon vertex is not finite");
  if (!try_finalize()) throw InputError(where, "polygon vertices are collinear");
}

void Polygon::hide() {
  box_lo = glm::dvec3(INFINITY);
  box_hi = glm::dvec3(-INFINITY);
}

bool Polygon::try_finalize() {
  hide();
  if (vertices.size() < 3) return false;
  glm::dvec3 lo(INFINITY), hi(-INFINITY);
  glm::dvec3 centroid(0.0);
  for (const auto& v : vertices) {
    if (!std::isfinite(v.x) || !std::isfinite(v.y) || !std::isfinite(v.z)) return false;
    lo = glm::min(lo, v);
    hi = glm::max(hi, v);
    centroid += v;
  }
  centroid /= double(vertices.size());
  // Newell's method: robust for non-convex and nearly collinear vertex lists.
  glm::dvec3 n(0.0);
  for (size_t i = 0; i < vertices.size(); ++i) {
    const auto& a = vertices[i];
    const auto& b = vertices[(i + 1) % vertices.size()];
    n +=
        glm::dvec3((a.y - b.y) * (a.z + b.z), (a.z - b.z) * (a.x + b.x), (a.x - b.x) * (a.y + b.y));
  }
  const double extent = glm::length(hi - lo);
  if (!(glm::length(n) > 1e-12 * extent * extent)) return false;
  plane = {centroid, glm::normalize(n)};
  const glm::dvec3 an = glm::abs(plane.normal);
  drop_axis = (an.x >= an.y && an.x >= an.z) ? 0 : (an.y >= an.z ? 1 : 2);
  // Pad the box by a hair so rays hitting an axis-aligned polygon are not culled by rounding.
  const glm::dvec3 pad(1e-9 * (1.0 + extent));
  box_lo = lo - pad;
  box_hi = hi + pad;
  return true;
}

double Polygon::intersect(const Ray& ray) const {
  // Slab test against the bounding box.
  double t0 = 0.0, t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (ray.direction[a] == 0.0) {
      if (ray.origin[a] < box_lo[a] || ray.origin[a] > box_hi[a]) return -1.0;
      continue;
    }
    const double inv = 1.0 / ray.direction[a];
    double ta = (box_lo[a] - ray.origin[a]) * inv, tb = (box_hi[a] - ray.origin[a]) * inv;
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
    if (t0 > t1) return -1.0;
  }
  const double denom = glm::dot(ray.direction, plane.normal);
  if (denom == 0.0) return -1.0;  // ray parallel to the plane: it sees the polygon edge-on
  const double t = glm::dot(plane.point - ray.origin, plane.normal) / denom;
  if (!(t >= 0.0)) return -1.0;
  const glm::dvec3 p = ray.origin + ray.direction * t;
  // Even-odd point-in-polygon test in the plane's dominant 2D projection.
  const int ax = drop_axis == 0 ? 1 : 0, ay = drop_axis == 2 ? 1 : 2;
  bool inside = false;
  for (size_t i = 0, j = vertices.size() - 1; i < vertices.size(); j = i++) {
    const double xi = vertices[i][ax], yi = vertices[i][ay];
    const double xj = vertices[j][ax], yj = vertices[j][ay];
    if ((yi > p[ay]) != (yj > p[ay]) && p[ax] < (xj - xi) * (p[ay] - yi) / (yj - yi) + xi)
      inside = !inside;
  }
  return inside ? t : -1.0;
}

int clip_plane_to_box(const Plane& plane, const glm::dmat4& T_patient_index, const glm::ivec3& dims,
                      std::array<glm::dvec3, kMaxBoxSection>& out) {
  glm::dvec3 corner[8];
  for (int c = 0; c < 8; ++c)
    corner[c] =
        glm::dvec3(T_patient_index * glm::dvec4((c & 1) ? dims.x - 1 : 0, (c & 2) ? dims.y - 1 : 0,
                                                (c & 4) ? dims.z - 1 : 0, 1.0));
  std::array<glm::dvec3, 20> pts;  // 12 edge crossings, corners on the plane counted per edge
  int n = 0;
  for (int a = 0; a < 8; ++a) {
    for (int bit = 1; bit < 8; bit <<= 1) {
      if (a & bit) continue;
      const int b = a | bit;  // the 12 edges join corners differing in one bit
      const double da = plane.signed_distance(corner[a]), db = plane.signed_distance(corner[b]);
      if (da == 0.0 && n < int(pts.size())) pts[size_t(n++)] = corner[a];
      if (((da < 0.0 && db > 0.0) || (da > 0.0 && db < 0.0)) && n < int(pts.size()))
        pts[size_t(n++)] = corner[a] + (corner[b] - corner[a]) * (da / (da - db));
    }
  }
  if (plane.signed_distance(corner[7]) == 0.0 && n < int(pts.size())) pts[size_t(n++)] = corner[7];
  if (n < 3) return 0;
  glm::dvec3 centre(0.0);
  for (int i = 0; i < n; ++i) centre += pts[size_t(i)];
  centre /= double(n);
  // Order by angle around the centre in the plane.
  glm::dvec3 u = glm::cross(
      plane.normal, std::abs(plane.normal.x) < 0.9 ? glm::dvec3(1, 0, 0) : glm::dvec3(0, 1, 0));
  u = glm::normalize(u);
  const glm::dvec3 v = glm::cross(plane.normal, u);
  std::sort(pts.begin(), pts.begin() + n, [&](const glm::dvec3& a, const glm::dvec3& b) {
    return std::atan2(glm::dot(a - centre, v), glm::dot(a - centre, u)) <
           std::atan2(glm::dot(b - centre, v), glm::dot(b - centre, u));
  });
  // Drop duplicates (a plane through a corner meets several edges there).
  int m = 0;
  const double tol = 1e-9 * (1.0 + glm::length(corner[7] - corner[0]));
  for (int i = 0; i < n; ++i)
    if ((m == 0 || glm::length(pts[size_t(i)] - out[size_t(m - 1)]) > tol) && m < kMaxBoxSection)
      out[size_t(m++)] = pts[size_t(i)];
  if (m > 1 && glm::length(out[0] - out[size_t(m - 1)]) <= tol) --m;
  return m < 3 ? 0 : m;
}

std::vector<glm::dvec3> clip_plane_to_box(const Plane& plane, const glm::dmat4& T_patient_index,
                                          const glm::ivec3& dims) {
  std::array<glm::dvec3, kMaxBoxSection> v;
  const int n = clip_plane_to_box(plane, T_patient_index, dims, v);
  return std::vector<glm::dvec3>(v.begin(), v.begin() + n);
}

}  // namespace vista
