// Line rasterisation: coverage from the distance to the projected segment, depth from the
// closest approach of the 3D segment to each pixel's ray.
#include "render/lines.h"

#include <algorithm>
#include <cmath>

namespace vista {
namespace {

// Parameter u in [0,1] of the point on segment ab closest to the ray.
double closest_on_segment(const Ray& r, const glm::dvec3& a, const glm::dvec3& b) {
  const glm::dvec3 e = b - a, w = a - r.origin;
  const double ee = glm::dot(e, e), ed = glm::dot(e, r.direction);
  const double denom = ee - ed * ed;      // direction is unit
  if (!(denom > 1e-12 * ee)) return 0.0;  // segment parallel to the ray
  const double u = (ed * glm::dot(w, r.direction) - glm::dot(w, e)) / denom;
  return std::clamp(u, 0.0, 1.0);
}

// Inserts the line at depth t into the pixel's colour: what the ray composited in front of t
// stays in front, the rest is seen through the line.
void composite_line(const PixelResult& p, glm::vec4& out, double t, const glm::vec3& line,
                    float a) {
  glm::vec3 c_front(0.0f);
  float a_front = 0.0f;
  for (int k = 0; k < p.knot_count && p.knots[k].t <= t; ++k) {
    c_front = p.knots[k].color;
    a_front = p.knots[k].alpha;
  }
  const float vis = 1.0f - a_front;
  const glm::vec3 c = c_front + vis * a * line + (1.0f - a) * (glm::vec3(out) - c_front);
  out = glm::vec4(c, a_front + vis * a + (1.0f - a) * (out.a - a_front));
}

}  // namespace

void draw_lines(const std::vector<LineSegment>& lines, const Camera& camera,
                const SampleLattice& visibility, int spacing, ColorImage& image,
                LineDepth& line_depth) {
  const size_t pixels = size_t(image.width) * image.height;
  if (line_depth.depth.size() != pixels) {
    line_depth.depth.assign(pixels, INFINITY);
    line_depth.written.clear();
    line_depth.written.reserve(pixels);  // a pixel is written at most once a call
  }
  const bool persp = camera.projection == Camera::Projection::perspective;
  const double near = 1e-3;
  for (const LineSegment& seg : lines) {
    glm::dvec3 a = seg.a, b = seg.b;
    if (persp) {
      // Clip to the part in front of the eye.
      const double za = glm::dot(a - camera.eye, camera.forward);
      const double zb = glm::dot(b - camera.eye, camera.forward);
      if (za < near && zb < near) continue;
      if (za < near) a = a + (b - a) * ((near - za) / (zb - za));
      if (zb < near) b = b + (a - b) * ((near - zb) / (za - zb));
    }
    glm::dvec2 pa, pb;
    if (!camera.project(a, &pa) || !camera.project(b, &pb)) continue;
    const double half = 0.5 * seg.width_px;
    const int x0 = std::max(0, int(std::floor(std::min(pa.x, pb.x) - half - 1)));
    const int x1 = std::min(image.width - 1, int(std::ceil(std::max(pa.x, pb.x) + half + 1)));
    const int y0 = std::max(0, int(std::floor(std::min(pa.y, pb.y) - half - 1)));
    const int y1 = std::min(image.height - 1, int(std::ceil(std::max(pa.y, pb.y) + half + 1)));
    const glm::dvec2 e = pb - pa;
    const double ee = glm::dot(e, e);
    const double reach = half + 1.0;  // coverage is zero beyond half + 0.5 from the segment
    const double len = std::sqrt(ee);
    for (int y = y0; y <= y1; ++y) {
      // Only the pixels of this row within reach of the infinite line through the segment:
      // a long diagonal would otherwise cost its whole bounding box.
      int xa = x0, xb = x1;
      if (len > 0.0 && std::abs(e.y) > 1e-9 * len) {
        const double yc = y + 0.5;
        const double xc = pa.x + e.x * (yc - pa.y) / e.y;  // the line's x in this row
        const double w = reach * len / std::abs(e.y);
        xa = std::max(x0, int(std::floor(xc - w)));
        xb = std::min(x1, int(std::ceil(xc + w)));
      }
      for (int x = xa; x <= xb; ++x) {
        const glm::dvec2 c(x + 0.5, y + 0.5);
        const double u2 = ee > 0.0 ? std::clamp(glm::dot(c - pa, e) / ee, 0.0, 1.0) : 0.0;
        const double dist = glm::length(c - (pa + e * u2));
        const float cov = float(std::clamp(half + 0.5 - dist, 0.0, 1.0));
        if (cov <= 0.0f) continue;
        const Ray r = camera.ray(c.x, c.y);
        const glm::dvec3 p3 = a + (b - a) * closest_on_segment(r, a, b);
        const double t = glm::dot(p3 - r.origin, r.direction);
        const size_t at = size_t(y) * image.width + x;
        float& ld = line_depth.depth[at];
        if (t > ld) continue;  // a nearer line already covers this pixel
        const float alpha = cov * seg.opacity;
        composite_line(visibility.nearest(x, y, spacing), image.at(x, y), t, seg.color, alpha);
        if (alpha >= 0.5f) {
          if (std::isinf(ld)) line_depth.written.push_back(uint32_t(at));
          ld = float(t);
        }
      }
    }
  }
  for (uint32_t at : line_depth.written) line_depth.depth[at] = INFINITY;
  line_depth.written.clear();
}

void grid_box_outline(const GridGeometry& g, glm::vec3 color, float width_px,
                      std::span<LineSegment, 12> out) {
  const glm::dvec3 hi = glm::dvec3(g.dims - 1);
  size_t n = 0;
  // Each edge runs along one axis from a corner whose coordinate on that axis is 0.
  for (int axis = 0; axis < 3; ++axis)
    for (int c = 0; c < 4; ++c) {
      glm::dvec3 a(0.0);
      const int u = (axis + 1) % 3, v = (axis + 2) % 3;
      a[u] = (c & 1) ? hi[u] : 0.0;
      a[v] = (c & 2) ? hi[v] : 0.0;
      glm::dvec3 b = a;
      b[axis] = hi[axis];
      out[n++] = {g.patient_from_index(a), g.patient_from_index(b), color, width_px, 1.0f};
    }
}

void image_outline(const glm::dmat4& T_patient_pixel, glm::ivec2 size, glm::vec3 color,
                   float width_px, std::span<LineSegment, 4> out) {
  const double w = size.x - 1.0, h = size.y - 1.0;
  const glm::dvec2 corners[4] = {{0, 0}, {w, 0}, {w, h}, {0, h}};
  for (size_t k = 0; k < 4; ++k) {
    const glm::dvec2 a = corners[k], b = corners[(k + 1) % 4];
    out[k] = {glm::dvec3(T_patient_pixel * glm::dvec4(a, 0.0, 1.0)),
              glm::dvec3(T_patient_pixel * glm::dvec4(b, 0.0, 1.0)), color, width_px, 1.0f};
  }
}

}  // namespace vista
